// MuZero checkpoints: damaged, mismatched or other-version files are clear
// errors (a run from before a changed default is refused with what loads
// it), a version-2 file loads exactly, a loaded checkpoint saves to the same
// bytes, and a non-finite loss stops training with a status and leaves the
// last good checkpoint.
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include <lookahead/dynamics/csv.hpp>
#include <lookahead/dynamics/error.hpp>
#include <lookahead/dynamics/hash.hpp>
#include <lookahead/rl/muzero/trainer.hpp>

#include "trainer_test_support.hpp"

using namespace lookahead;
using namespace lookahead::muzero;
using namespace lookahead::muzero::test;
namespace fs = std::filesystem;

namespace {

// CartPole whose rewards become 1e300 from the `poison_from`-th reset on
// (counted across clones), so the training loss overflows.
class PoisonedCartPole final : public Environment {
 public:
  PoisonedCartPole(std::unique_ptr<Environment> inner, std::shared_ptr<int> resets, int from)
      : inner_(std::move(inner)), resets_(std::move(resets)), from_(from) {}
  Vec reset(std::uint64_t seed) override {
    poisoned_ = ++*resets_ >= from_;
    return inner_->reset(seed);
  }
  Step step(const Vec& action) override {
    Step s = inner_->step(action);
    if (poisoned_) s.reward = 1e300;
    return s;
  }
  ActionSpace action_space() const override { return inner_->action_space(); }
  int observation_dim() const override { return inner_->observation_dim(); }
  Vec observation() const override { return inner_->observation(); }
  Vec state() const override { return inner_->state(); }
  void set_state(const Vec& state) override { inner_->set_state(state); }
  std::unique_ptr<Environment> clone() const override {
    auto c = std::make_unique<PoisonedCartPole>(inner_->clone(), resets_, from_);
    c->poisoned_ = poisoned_;
    return c;
  }
  std::string name() const override { return inner_->name(); }
  int elapsed_steps() const override { return inner_->elapsed_steps(); }

 private:
  std::unique_ptr<Environment> inner_;
  std::shared_ptr<int> resets_;
  int from_;
  bool poisoned_ = false;
};

// A run from before a default changed (`before`: it recorded no `key`) is
// refused by a trainer with the new default, the message naming the key and
// `hint`, the configuration that loads it; with `before` it loads.
void refused_until_the_old_default(const Environment& env, const TrainerOptions& now_options,
                                   TrainerOptions before, const std::string& name,
                                   const std::string& key, const std::string& hint) {
  const fs::path old_dir = temp_dir(name);
  before.checkpoint_dir = old_dir.string();
  {
    Trainer t(env, before);
    t.run();
  }
  Trainer now(env, now_options);
  const std::string why = error_of([&] { now.load_checkpoint(old_dir.string()); });
  BOOST_TEST(why.find("'" + key + "' is missing there") != std::string::npos, why);
  BOOST_TEST(why.find(hint) != std::string::npos, why);
  before.checkpoint_dir.clear();
  Trainer again(env, before);
  BOOST_CHECK_NO_THROW(again.load_checkpoint(old_dir.string()));
  fs::remove_all(old_dir);
}

}  // namespace

BOOST_AUTO_TEST_CASE(damaged_and_mismatched_checkpoints_are_errors) {
  const auto env = cartpole();
  const fs::path dir = temp_dir("damaged");
  TrainerOptions o = tiny_options();
  o.max_env_steps = 100;
  o.checkpoint_dir = dir.string();
  {
    Trainer t(*env, o);
    t.run();
  }
  const fs::path file = dir / "checkpoint.bin";
  const std::string good = read_text_file(file.string());
  Trainer fresh(*env, o);
  BOOST_CHECK_NO_THROW(fresh.load_checkpoint(dir.string()));

  // A flipped byte in the middle.
  std::string flipped = good;
  flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5a);
  write_file_atomic(file.string(), flipped);
  Trainer t1(*env, o);
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("checksum") !=
             std::string::npos);
  // Truncated.
  write_file_atomic(file.string(), good.substr(0, good.size() - 100));
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("truncated") !=
             std::string::npos);
  // Another format version (checked before the checksum).
  std::string old_version = good;
  const std::uint32_t one = 1;
  std::memcpy(old_version.data() + 8, &one, sizeof one);
  write_file_atomic(file.string(), old_version);
  const std::string version_error = error_of([&] { t1.load_checkpoint(dir.string()); });
  BOOST_TEST(version_error.find("unsupported checkpoint version 1") != std::string::npos,
             version_error);
  // Not a checkpoint.
  write_file_atomic(file.string(), std::string(200, 'x'));
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("magic") !=
             std::string::npos);
  // Another configuration: the field that differs is named.
  write_file_atomic(file.string(), good);
  TrainerOptions other = o;
  other.replay.td_steps = 7;
  Trainer t2(*env, other);
  const std::string mismatch = error_of([&] { t2.load_checkpoint(dir.string()); });
  BOOST_TEST(mismatch.find("replay.td_steps") != std::string::npos, mismatch);
  TrainerOptions seed = o;
  seed.seed = 4;
  Trainer t3(*env, seed);
  BOOST_TEST(error_of([&] { t3.load_checkpoint(dir.string()); }).find("'seed'") !=
             std::string::npos);
  // A run without the min-max floor (as every run before it was the default):
  // refused with what loads it.
  TrainerOptions plain = o;
  plain.agent.puct.min_max_range = plain.agent.gumbel.min_max_range = 0.0;
  Trainer t4(*env, plain);
  BOOST_TEST(error_of([&] { t4.load_checkpoint(dir.string()); }).find("not set here") !=
             std::string::npos);
  refused_until_the_old_default(*env, o, plain, "plain_min_max", "agent.min_max_range",
                                "[agent] min_max_range = 0 in its configuration loads it");
  // Likewise a run from before the kept network was the default.
  TrainerOptions last = o;
  last.keep_best = false;
  refused_until_the_old_default(*env, o, last, "last_network", "eval.keep_best",
                                "[eval] keep_best = false in its configuration loads it");
  // A failed load leaves the trainer as it was; a good file still loads after all that.
  BOOST_TEST(t1.summary().episodes == 0);
  BOOST_CHECK_NO_THROW(t1.load_checkpoint(dir.string()));
  BOOST_TEST(t1.summary().env_steps >= 100);
  // Missing.
  BOOST_TEST(error_of([&] {
               t1.load_checkpoint((dir / "nowhere").string());
             }).find("no checkpoint") != std::string::npos);
  BOOST_TEST(!Trainer::has_checkpoint((dir / "nowhere").string()));
  // A loop of links and a device: Errors naming the file, never an exception
  // of the file system or a read without end.
  fs::remove(file);
  fs::create_symlink("loop", file);
  fs::create_symlink("checkpoint.bin", dir / "loop");
  BOOST_TEST(Trainer::has_checkpoint(dir.string()));
  const std::string loop = error_of([&] { t1.load_checkpoint(dir.string()); });
  BOOST_TEST(loop.find("symbolic links") != std::string::npos, loop);
  BOOST_TEST(loop.find("checkpoint.bin") != std::string::npos, loop);
  const std::string save = error_of([&] { t1.save_checkpoint(dir.string()); });
  BOOST_TEST(save.find("loop of symbolic links") != std::string::npos, save);
  fs::remove(file);
  fs::create_symlink("/dev/zero", file);
  BOOST_TEST(error_of([&] { t1.load_checkpoint(dir.string()); }).find("not a regular file") !=
             std::string::npos);
  fs::remove_all(dir);
}

namespace {

// A body (everything before the checksum) framed as a checkpoint of `version`.
std::string framed(std::string body, std::uint32_t version) {
  std::memcpy(body.data() + 8, &version, sizeof version);
  const std::uint64_t total = body.size() + 8;
  std::memcpy(body.data() + 12, &total, sizeof total);
  const std::uint64_t sum = fnv1a64(body);
  body.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return body;
}

}  // namespace

BOOST_AUTO_TEST_CASE(version_2_to_4_checkpoints_load_exactly) {
  // A version-4 file is a version-5 file without the (here empty) list of
  // afterstate and encoder networks; a version-3 file is a version-4 file
  // without the target network's weights; a version-2 file is a version-3 file without full
  // reanalyse's cursor and counter, keep_best's final evaluation and kept weights (checkpoint.cpp's
  // layout). Cut those out of a run's file (no mechanism on, so they hold 0, NaN and nothing), mark
  // it, and the loaded state must save to the original version-5 bytes again.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  o.keep_best = false;
  const fs::path dir = temp_dir("version2");
  o.checkpoint_dir = dir.string();
  Trainer t(*env, o);
  t.run();
  const fs::path file = dir / "checkpoint.bin";
  const std::string v5 = read_text_file(file.string());
  // From the end: checksum 8, the chance networks (u32 count 0) 4, then the
  // target weights (u64 count 0) 8.
  const std::string v4_body = v5.substr(0, v5.size() - 12);
  const std::string v3_body = v4_body.substr(0, v4_body.size() - 8);
  // Then kept weights (u32 flag, u64 count 0) 12, the log (u64 count, 13
  // fields of 8 per row), the next evaluation 8, then the summary's tail:
  // final mean and std 16 and the kept-at optional 12.
  const std::size_t rows = t.log().size();
  const std::size_t end = v3_body.size();
  const std::size_t log_start = end - 12 - (8 + rows * 13 * 8);
  const std::size_t summary_end = log_start - 8;
  const std::size_t tail_start = summary_end - 28;
  // The summary: 6 counters, the searches counter, then wall, eval, best (3 x
  // 8) and three optionals (3 x 12) before the tail; the cursor just before it.
  const std::size_t searches_at = tail_start - 36 - 24 - 8;
  const std::size_t summary_start = searches_at - 48;
  const std::size_t cursor_at = summary_start - 8;
  const std::string v2_body = v3_body.substr(0, cursor_at) +
                              v3_body.substr(summary_start, searches_at - summary_start) +
                              v3_body.substr(searches_at + 8, tail_start - (searches_at + 8)) +
                              v3_body.substr(summary_end, end - 12 - summary_end);
  for (const auto& [version, body] :
       {std::pair<std::uint32_t, std::string>{4, v4_body}, {3, v3_body}, {2, v2_body}}) {
    BOOST_TEST_CONTEXT("version " << version) {
      write_file_atomic(file.string(), framed(body, version));
      Trainer old(*env, o);
      old.load_checkpoint(dir.string());
      BOOST_TEST(old.summary().episodes == t.summary().episodes);
      BOOST_TEST(old.summary().reanalysed_searches == 0);
      BOOST_TEST(std::isnan(old.summary().final_eval_mean_return));
      BOOST_TEST(!old.summary().kept_at_env_steps.has_value());
      BOOST_TEST(old.replay().reanalyse_cursor() == 0u);
      old.save_checkpoint(dir.string());
      BOOST_TEST((read_text_file(file.string()) == v5));
    }
  }
  fs::remove_all(dir);
}

BOOST_AUTO_TEST_CASE(a_loaded_checkpoint_saves_the_same_bytes) {
  // Every field written is read back: saving the loaded state reproduces the file.
  const auto env = cartpole();
  TrainerOptions o = tiny_options();
  o.max_env_steps = 150;
  o.reanalyse_fraction = 0.5;
  o.target_network_interval = 5;  // its weights are written too
  o.solve_threshold = 10.0;       // likely solved, so the optional fields are set too
  const fs::path first = temp_dir("resave_first");
  const fs::path second = temp_dir("resave_second");
  {
    Trainer t(*env, o);
    t.run();
    t.save_checkpoint(first.string());
  }
  Trainer back(*env, o);
  back.load_checkpoint(first.string());
  back.save_checkpoint(second.string());
  BOOST_TEST((read_text_file((first / "checkpoint.bin").string()) ==
              read_text_file((second / "checkpoint.bin").string())));
  BOOST_TEST((read_text_file((first / "log.csv").string()) ==
              read_text_file((second / "log.csv").string())));
  fs::remove_all(first);
  fs::remove_all(second);
}

BOOST_AUTO_TEST_CASE(non_finite_loss_stops_and_keeps_the_last_good_checkpoint) {
  const fs::path dir = temp_dir("nan");
  auto resets = std::make_shared<int>(0);
  EnvSpec spec;
  spec.name = "cartpole";
  const PoisonedCartPole env(make_environment(spec), resets, 4);
  TrainerOptions o = tiny_options();
  o.networks.value_support = 0;  // scalar heads: the squared error overflows to inf
  o.networks.reward_support = 0;
  o.max_env_steps = 5000;
  o.eval_interval_steps = 0;
  o.checkpoint_dir = dir.string();
  o.checkpoint_interval_episodes = 1;
  Trainer t(env, o);
  const TrainerSummary s = t.run();
  BOOST_TEST(trainer_status_name(s.status) == "non_finite_loss");
  BOOST_TEST(!s.message.empty());
  BOOST_TEST(s.episodes == 4);
  // The file on disk is from episode 3, the last one trained without overflow.
  Trainer back(env, o);
  back.load_checkpoint(dir.string());
  BOOST_TEST(back.summary().episodes == 3);
  BOOST_TEST(back.networks().all_parameters().allFinite());
  fs::remove_all(dir);
}
