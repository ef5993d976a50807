#pragma once
// A sparse linear program and two solvers for it (private to the library):
//   minimize c'x  subject to  row_lower <= A x <= row_upper,  col_lower <= x <= col_upper
// (entries may be +-infinity; a row with equal bounds is an equality). GLPK's simplex and
// COIN-OR CLP's dual simplex; docs/feasibility_search.md has the measurement that picked CLP
// as the convex stage's default.

#include <Eigen/Dense>
#include <atomic>
#include <cstdint>
#include <list>
#include <vector>

struct glp_prob;  // GLPK's problem object (glpk.h)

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

/// Blocks solved before, for SolveSparseLp: a block identical (bounds, objective, coefficients,
/// in order) to one solved before gets that result without a solve, and a block with the same
/// columns as one solved before (same objective and column bounds: e.g. one robot after a few
/// rows were added or removed) starts CLP's dual simplex from that block's final basis (rows
/// matched by their coefficients and bounds; new rows start with their slack basic). Neither
/// changes what is returned: an identical LP has the same answer, and the simplex's optimality
/// and infeasibility verdicts do not depend on the starting basis.
class SparseLpCache {
 public:
  explicit SparseLpCache(std::size_t max_entries = 96) : max_entries_(max_entries) {}
  void Clear() { entries_.clear(); }
  int hits() const { return hits_; }
  int warm_starts() const { return warm_starts_; }
  int solves() const { return solves_; }

 private:
  friend SparseLpResult SolveSparseLp(const SparseLp&, SparseLpSolver, SparseLpCache*, const std::atomic<bool>*);
  struct Entry {
    SparseLp lp;
    SparseLpSolver solver;
    std::uint64_t hash = 0, column_hash = 0;
    std::vector<std::uint64_t> row_keys;  // per row: its coefficients and bounds
    SparseLpResult result;
    std::vector<unsigned char> column_status, row_status;  // CLP's final basis (may be empty)
  };
  std::size_t max_entries_;
  std::list<Entry> entries_;  // most recent first
  int hits_ = 0, warm_starts_ = 0, solves_ = 0;
  int last_infeasible_ = -1;  // block (of the last block-diagonal LP) found infeasible last
};

/// Solves the LP; a block-diagonal LP (columns fall into groups no row couples) is solved block
/// by block, which gives the same optimum (the objective is a sum over columns) at a fraction
/// of the simplex cost (e.g. one block per robot of a multi-robot problem). The blocks are
/// looked up in `cache` (if given) and the block found infeasible last time is solved first.
/// `stop` (may be null): once it is raised, a simplex running ends within an iteration (CLP's
/// event handler) or a slice of iterations (GLPK) and the call throws Interrupted; nothing
/// interrupted is cached.
SparseLpResult SolveSparseLp(const SparseLp& lp, SparseLpSolver solver, SparseLpCache* cache = nullptr,
                             const std::atomic<bool>* stop = nullptr);

/// The block of each column (0-based, in order of first column) and their number.
std::vector<int> SparseLpBlocks(const SparseLp& lp, int* num_blocks);

/// A GLPK problem that holds `lp` (rows, columns, their bounds, the objective to minimize and the
/// matrix); the caller owns it (glp_delete_prob). Shared by the LP and the MILP (sparse_milp.cc).
glp_prob* MakeGlpkProblem(const SparseLp& lp);

}  // namespace idprtl::internal
