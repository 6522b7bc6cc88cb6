#include "convert.hpp"

#include <cmath>

#include <lookahead/dynamics/error.hpp>

namespace py = pybind11;

namespace lookahead::python {

namespace {

// `value` as a real array (any integer or float dtype), or TypeError.
py::array real_array(py::handle value, const std::string& who, const std::string& what) {
  py::array a = py::array::ensure(value);
  if (!a) {
    PyErr_Clear();
    throw py::type_error(who + ": " + what + " must be an array of numbers, got " +
                         type_name(value));
  }
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(who + ": " + what + " must hold real numbers, got dtype " +
                         py::str(a.dtype()).cast<std::string>());
  return a;
}

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void check_finite(double v, const std::string& who, const std::string& what,
                  const std::string& index) {
  if (!std::isfinite(v)) throw make_error(who, ": ", what, index, " = ", v, " is not finite");
}

}  // namespace

std::string type_name(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>();
}

std::string shape_text(const py::array& a) {
  std::string out = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    out += std::to_string(a.shape(i));
    if (a.ndim() == 1 || i + 1 < a.ndim()) out += a.ndim() == 1 ? "," : ", ";
  }
  return out + ")";
}

Vec real_vector(py::handle value, Eigen::Index size, const std::string& who,
                const std::string& what) {
  const py::array a = real_array(value, who, what);
  const bool scalar_ok = a.ndim() == 0 && size == 1;
  if (!(a.ndim() == 1 && a.shape(0) == size) && !scalar_ok)
    throw make_error(who, ": ", what, " has shape ", shape_text(a), ", expected (", size, ",)");
  const auto d = DoubleArray::ensure(a);
  Vec v(size);
  const double* data = d.data();
  for (Eigen::Index i = 0; i < size; ++i) v(i) = data[i];
  return v;
}

Vec finite_vector(py::handle value, Eigen::Index size, const std::string& who,
                  const std::string& what) {
  Vec v = real_vector(value, size, who, what);
  for (Eigen::Index i = 0; i < size; ++i)
    check_finite(v(i), who, what, "[" + std::to_string(i) + "]");
  return v;
}

Mat finite_matrix(py::handle value, Eigen::Index rows, Eigen::Index cols, const std::string& who,
                  const std::string& what) {
  const py::array a = real_array(value, who, what);
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols)
    throw make_error(who, ": ", what, " has shape ", shape_text(a), ", expected (", rows, ", ",
                     cols, ")");
  const auto d = DoubleArray::ensure(a);
  Mat m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      m(i, j) = d.data()[i * cols + j];
      check_finite(m(i, j), who, what, "[" + std::to_string(i) + ", " + std::to_string(j) + "]");
    }
  return m;
}

std::vector<Vec> finite_rows(py::handle value, Eigen::Index cols, std::size_t max_rows,
                             const std::string& who, const std::string& what) {
  const py::array a = real_array(value, who, what);
  if (a.ndim() != 2 || a.shape(1) != cols)
    throw make_error(who, ": ", what, " has shape ", shape_text(a), ", expected (n, ", cols, ")");
  const auto n = static_cast<std::size_t>(a.shape(0));
  if (n < 1 || n > max_rows)
    throw make_error(who, ": ", what, " has ", n, " rows, expected 1 to ", max_rows);
  const auto d = DoubleArray::ensure(a);
  std::vector<Vec> out(n, Vec(cols));
  for (std::size_t i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) {
      out[i](j) = d.data()[static_cast<Eigen::Index>(i) * cols + j];
      check_finite(out[i](j), who, what, "[" + std::to_string(i) + ", " + std::to_string(j) + "]");
    }
  return out;
}

long long integer_value(py::handle value, const std::string& who, const std::string& what) {
  PyObject* index = PyNumber_Index(value.ptr());
  if (index == nullptr) {
    PyErr_Clear();
    throw py::type_error(who + ": " + what + " must be an integer, got " + type_name(value) + " " +
                         py::repr(value).cast<std::string>());
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(index, &overflow);
  Py_DECREF(index);
  if (overflow != 0)
    throw make_error(who, ": ", what, " ", py::repr(value).cast<std::string>(), " is out of range");
  return v;
}

double param(const Params& params, const char* key, double fallback) {
  const auto it = params.find(key);
  return it == params.end() ? fallback : it->second;
}

PendulumParams pendulum_params(const Params& params) {
  PendulumParams p;
  p.g = param(params, "g", p.g);
  p.m = param(params, "m", p.m);
  p.l = param(params, "l", p.l);
  p.dt = param(params, "dt", p.dt);
  p.max_speed = param(params, "max_speed", p.max_speed);
  p.max_torque = param(params, "max_torque", p.max_torque);
  return p;
}

CartPoleParams cartpole_params(const Params& params) {
  CartPoleParams p;
  p.gravity = param(params, "gravity", p.gravity);
  p.masscart = param(params, "masscart", p.masscart);
  p.masspole = param(params, "masspole", p.masspole);
  p.length = param(params, "length", p.length);
  p.force_mag = param(params, "force_mag", p.force_mag);
  p.tau = param(params, "tau", p.tau);
  p.theta_threshold = param(params, "theta_threshold", p.theta_threshold);
  p.x_threshold = param(params, "x_threshold", p.x_threshold);
  return p;
}

py::array_t<double> rows_array(const std::vector<Vec>& rows, Eigen::Index dim) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> out({n, static_cast<py::ssize_t>(dim)});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i)
    for (py::ssize_t j = 0; j < dim; ++j) o(i, j) = rows[static_cast<std::size_t>(i)](j);
  return out;
}

py::array_t<double> matrix_array(const Mat& m) {
  py::array_t<double> out({static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
  auto o = out.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < m.rows(); ++i)
    for (py::ssize_t j = 0; j < m.cols(); ++j) o(i, j) = m(i, j);
  return out;
}

}  // namespace lookahead::python
