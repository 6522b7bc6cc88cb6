#pragma once
// Conversions between what Python passes and the library's types, shared by
// the areas of the extension: real vectors and matrices from any array-like
// of integer or float dtype (refused with a message naming the caller, the
// argument and the shape or type), integers the way operator.index takes
// them, and numpy arrays of the results.

#include <map>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <lookahead/dynamics/cartpole.hpp>
#include <lookahead/dynamics/pendulum.hpp>
#include <lookahead/dynamics/types.hpp>

namespace lookahead::python {

/// The Python type name of `value` ("float", "ndarray", ...).
std::string type_name(pybind11::handle value);
/// "(3,)", "(2, 4)".
std::string shape_text(const pybind11::array& a);

/// A real vector of `size` entries: shape (size,) or, for size 1, a scalar.
/// TypeError for a non-numeric value; lookahead::Error for another shape.
Vec real_vector(pybind11::handle value, Eigen::Index size, const std::string& who,
                const std::string& what);
/// real_vector() that also refuses a non-finite entry, naming its index.
Vec finite_vector(pybind11::handle value, Eigen::Index size, const std::string& who,
                  const std::string& what);
/// A real rows x cols matrix of finite entries (shape (rows, cols)).
Mat finite_matrix(pybind11::handle value, Eigen::Index rows, Eigen::Index cols,
                  const std::string& who, const std::string& what);
/// The rows of a (n, cols) array of finite entries, 1 <= n <= max_rows.
std::vector<Vec> finite_rows(pybind11::handle value, Eigen::Index cols, std::size_t max_rows,
                             const std::string& who, const std::string& what);

/// An integer (int, numpy integer, 0-d integer array; floats are refused with
/// TypeError).
long long integer_value(pybind11::handle value, const std::string& who, const std::string& what);

/// Keyword arguments of numbers, by name.
using Params = std::map<std::string, double>;
/// params[key], or `fallback` when it is not there.
double param(const Params& params, const char* key, double fallback);
/// Pendulum-v1's constants from keyword arguments (g, m, l, dt, max_speed,
/// max_torque; the others keep Gymnasium's values). Names are the caller's
/// to check; values are checked by validate() where the constants are used.
PendulumParams pendulum_params(const Params& params);
/// CartPole's constants likewise (gravity, masscart, masspole, length,
/// force_mag, tau, theta_threshold, x_threshold).
CartPoleParams cartpole_params(const Params& params);

/// (n, dim) float64 array of n vectors of one size `dim` (n may be 0).
pybind11::array_t<double> rows_array(const std::vector<Vec>& rows, Eigen::Index dim);
/// (rows, cols) float64 array.
pybind11::array_t<double> matrix_array(const Mat& m);

}  // namespace lookahead::python
