#pragma once
/// \file
/// Vector and matrix aliases shared by every module.

#include <Eigen/Core>

namespace lookahead {

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

}  // namespace lookahead
