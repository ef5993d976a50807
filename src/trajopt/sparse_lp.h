#pragma once
// A sparse linear program and two solvers for it (private to the library):
//   minimize c'x  subject to  row_lower <= A x <= row_upper,  col_lower <= x <= col_upper
// (entries may be +-infinity; a row with equal bounds is an equality). GLPK's simplex and
// COIN-OR CLP's dual simplex; docs/feasibility_search.md has the measurement that picked CLP
// as the convex stage's default.

#include <Eigen/Dense>
#include <vector>

namespace idprtl::internal {

enum class SparseLpSolver { kGlpk, kClp };
enum class SparseLpStatus { kOptimal, kInfeasible, kUnbounded, kError };

struct SparseLp {
  Eigen::VectorXd objective, col_lower, col_upper;  // one entry per column
  std::vector<double> row_lower, row_upper;         // one entry per row
  // Coefficients as triplets (row, column, value); duplicates are not allowed.
  std::vector<int> entry_row, entry_col;
  std::vector<double> entry_value;

  int cols() const { return static_cast<int>(objective.size()); }
  int rows() const { return static_cast<int>(row_lower.size()); }
  /// Appends a row with these bounds and returns its index.
  int AddRow(double lower, double upper) {
    row_lower.push_back(lower);
    row_upper.push_back(upper);
    return rows() - 1;
  }
  void Add(int row, int col, double value) {
    if (value == 0.0) return;
    entry_row.push_back(row);
    entry_col.push_back(col);
    entry_value.push_back(value);
  }
};

struct SparseLpResult {
  SparseLpStatus status = SparseLpStatus::kError;
  double objective = 0.0;
  Eigen::VectorXd x;  // iff optimal
};

/// Solves the LP; a block-diagonal LP (columns fall into groups no row couples) is solved block
/// by block, which gives the same optimum (the objective is a sum over columns) at a fraction
/// of the simplex cost (e.g. one block per robot of a multi-robot problem).
SparseLpResult SolveSparseLp(const SparseLp& lp, SparseLpSolver solver);

/// The block of each column (0-based, in order of first column) and their number.
std::vector<int> SparseLpBlocks(const SparseLp& lp, int* num_blocks);

}  // namespace idprtl::internal
