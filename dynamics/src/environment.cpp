#include <lookahead/dynamics/environment.hpp>

#include <cmath>
#include <sstream>

#include <lookahead/dynamics/error.hpp>

namespace lookahead {

ActionSpace ActionSpace::discrete(int n) {
  if (n <= 0) throw make_error("ActionSpace::discrete: n = ", n, " must be > 0");
  ActionSpace s;
  s.kind = Kind::Discrete;
  s.n = n;
  return s;
}

ActionSpace ActionSpace::box(Vec low, Vec high) {
  if (low.size() == 0 || low.size() != high.size())
    throw make_error("ActionSpace::box: low has ", low.size(), " entries and high ", high.size());
  for (Eigen::Index i = 0; i < low.size(); ++i)
    if (!(low(i) <= high(i)))
      throw make_error("ActionSpace::box: low[", i, "] = ", low(i), " is not <= high[", i,
                       "] = ", high(i));
  ActionSpace s;
  s.kind = Kind::Box;
  s.low = std::move(low);
  s.high = std::move(high);
  return s;
}

std::string ActionSpace::describe() const {
  std::ostringstream os;
  if (is_discrete()) {
    os << "Discrete(" << n << ")";
    return os.str();
  }
  auto list = [&os](const Vec& v) {
    os << "[";
    for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? ", " : "") << v(i);
    os << "]";
  };
  os << "Box(";
  list(low);
  os << ", ";
  list(high);
  os << ")";
  return os.str();
}

void ActionSpace::validate(const Vec& action, const std::string& who) const {
  if (action.size() != dim())
    throw make_error(who, ": action has ", action.size(), " entries, expected ", dim(), " for ",
                     describe());
  for (Eigen::Index i = 0; i < action.size(); ++i)
    if (!std::isfinite(action(i)))
      throw make_error(who, ": action[", i, "] = ", action(i), " is not finite");
  if (is_discrete()) {
    const double a = action(0);
    if (a != std::floor(a) || a < 0 || a >= n)
      throw make_error(who, ": action ", a, " is not an integer in [0, ", n, ")");
  }
}

TimeLimit::TimeLimit(std::unique_ptr<Environment> inner, int max_steps)
    : inner_(std::move(inner)), max_steps_(max_steps) {
  if (!inner_) throw Error("TimeLimit: the wrapped environment is null");
  if (max_steps_ <= 0) throw make_error("TimeLimit: max_steps = ", max_steps_, " must be > 0");
}

Vec TimeLimit::reset(std::uint64_t seed) {
  elapsed_ = 0;
  return inner_->reset(seed);
}

Step TimeLimit::step(const Vec& action) {
  Step s = inner_->step(action);
  ++elapsed_;
  if (elapsed_ >= max_steps_) s.truncated = true;
  return s;
}

std::unique_ptr<Environment> TimeLimit::clone() const {
  auto copy = std::make_unique<TimeLimit>(inner_->clone(), max_steps_);
  copy->elapsed_ = elapsed_;
  return copy;
}

OneHotObservation::OneHotObservation(std::unique_ptr<Environment> inner, int num_values)
    : inner_(std::move(inner)), num_values_(num_values) {
  if (!inner_) throw Error("OneHotObservation: the wrapped environment is null");
  if (inner_->observation_dim() != 1)
    throw make_error("OneHotObservation: ", inner_->name(), " observations have ",
                     inner_->observation_dim(), " elements; one index is needed");
  if (num_values_ < 1)
    throw make_error("OneHotObservation: num_values = ", num_values_, " must be >= 1");
}

Vec OneHotObservation::encode(const Vec& inner_observation) const {
  if (inner_observation.size() != 1)
    throw make_error("OneHotObservation: observation of size ", inner_observation.size(),
                     ", expected 1");
  const double x = inner_observation(0);
  if (!(x >= 0.0 && x < num_values_) || x != std::floor(x))
    throw make_error("OneHotObservation: observation ", x, " is not an index in [0, ", num_values_,
                     ")");
  Vec one_hot = Vec::Zero(num_values_);
  one_hot(static_cast<Eigen::Index>(x)) = 1.0;
  return one_hot;
}

Vec OneHotObservation::reset(std::uint64_t seed) {
  return encode(inner_->reset(seed));
}

Step OneHotObservation::step(const Vec& action) {
  Step s = inner_->step(action);
  s.observation = encode(s.observation);
  return s;
}

Vec OneHotObservation::observation() const {
  return encode(inner_->observation());
}

std::unique_ptr<Environment> OneHotObservation::clone() const {
  return std::make_unique<OneHotObservation>(inner_->clone(), num_values_);
}

}  // namespace lookahead
