#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace idprtl {
/// Checks that {u : H u <= c} is non-empty, bounded and full-dimensional (by LPs).
/// On failure returns false with a reason for the user (naming the input by `input_names`).
bool CheckInputPolytope(const Eigen::MatrixXd& H, const Eigen::VectorXd& c,
                        const std::vector<std::string>& input_names, std::string* why);
}  // namespace idprtl
