#pragma once
#include <Eigen/Dense>
#include <string>

namespace idprtl {
/// Checks that {u : H u <= c} is non-empty, bounded and full-dimensional (by LPs).
/// On failure returns false with a reason for the user.
bool CheckInputPolytope(const Eigen::MatrixXd& H, const Eigen::VectorXd& c, std::string* why);
}  // namespace idprtl
