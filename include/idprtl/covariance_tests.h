#pragma once
// Scale-free numerical tests on covariance matrices (spec-format.md, "Numerical tests on
// covariances are scale-free"). Entry (i, j) is measured against its own scale
// sqrt(S_ii S_jj), never against the largest entry, so that a state in other units, or one
// that is never measured (variance 1e12), cannot hide a small state that still changes.
// Every test here gives the same answer for T S T' as for S, with T diagonal and positive
// (a change of units), up to rounding.

#include <Eigen/Dense>

namespace idprtl {

/// The largest scaled change max_ij |a_ij - b_ij| / (d_i d_j), d_i = sqrt(max(a_ii, b_ii)).
/// An entry with d_i d_j = 0 counts only if it differs (then +infinity: the matrices are not
/// PSD there, or they differ where both claim no variance). 0 for equal matrices.
double ScaledChange(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

/// The smallest eigenvalue of D M D, D = diag(1/sqrt(M_ii)) where M_ii > 0 and 1 where
/// M_ii <= 0 (of the symmetric part of M): the smallest eigenvalue of M's correlation matrix
/// when the diagonal is positive. Scale-free.
double ScaledMinEigenvalue(const Eigen::MatrixXd& M);

/// Every diagonal entry positive and ScaledMinEigenvalue(M) > tolerance.
bool IsPositiveDefiniteScaled(const Eigen::MatrixXd& M, double tolerance = 1e-12);

/// Every diagonal entry >= 0 and ScaledMinEigenvalue(M) >= -tolerance.
bool IsPositiveSemidefiniteScaled(const Eigen::MatrixXd& M, double tolerance = 1e-10);

/// The largest scaled asymmetry max_ij |M_ij - M_ji| / sqrt(|M_ii M_jj|) (0/0 = 0; a
/// difference where a diagonal is 0 is +infinity).
double ScaledAsymmetry(const Eigen::MatrixXd& M);

/// larger - smaller >= 0 in the PSD order, tested on both matrices scaled by
/// d_i = sqrt(max(larger_ii, smaller_ii)): the smallest eigenvalue of
/// D (larger - smaller) D is >= -tolerance.
bool PsdOrderScaled(const Eigen::MatrixXd& larger, const Eigen::MatrixXd& smaller,
                    double tolerance = 1e-12);

}  // namespace idprtl
