#pragma once
// A belief-space planning problem: the linear system with its noise, the bounds, the initial
// belief, the chance-constraint atoms and the NNF formula. Built by LoadSpec (spec.h).

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/formula.h"

namespace idprtl {

/// Measurement noise covariance W(x): a constant p x p matrix or a diagonal of expressions
/// over the state names (muParser). Copies are independent (each has its own parsers);
/// one object must not be evaluated from two threads at once.
class NoiseModel {
 public:
  NoiseModel();
  explicit NoiseModel(Eigen::MatrixXd constant);
  /// Throws SpecError(file, key + "[i]", ...) for syntax errors and unknown variables.
  NoiseModel(const std::vector<std::string>& diagonal_expressions,
             const std::vector<std::string>& state_names, const std::string& file,
             const std::string& key);
  NoiseModel(const NoiseModel& other);
  NoiseModel& operator=(const NoiseModel& other);
  NoiseModel(NoiseModel&&) noexcept;
  NoiseModel& operator=(NoiseModel&&) noexcept;
  ~NoiseModel();

  int dim() const;
  bool state_dependent() const;
  /// The expressions (empty for a constant model).
  const std::vector<std::string>& expressions() const;
  /// Indices of the states that diagonal entry `entry`'s expression reads, sorted (empty for a
  /// constant model).
  std::vector<int> ExpressionStates(int entry) const;

  /// W at state x (p x p). Throws SpecError naming the expression and the state when a
  /// variance is not positive and finite.
  void Evaluate(const Eigen::VectorXd& x, Eigen::MatrixXd* W) const;
  Eigen::MatrixXd Evaluate(const Eigen::VectorXd& x) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct LinearSystem {
  std::vector<std::string> state_names;  // n
  std::vector<std::string> input_names;  // m
  double dt = 1.0;                       // seconds per step (display only)
  Eigen::MatrixXd A;                     // n x n
  Eigen::MatrixXd B;                     // n x m
  Eigen::MatrixXd C;                     // p x n
  Eigen::MatrixXd disturbance;           // R, n x n, symmetric PSD
  NoiseModel noise;                      // W(x), p x p

  int n() const { return static_cast<int>(A.rows()); }
  int m() const { return static_cast<int>(B.cols()); }
  int p() const { return static_cast<int>(C.rows()); }
  /// Index of a state name, or -1.
  int StateIndex(const std::string& name) const;
};

/// Admissible inputs: the polytope H u <= c. A box is also kept as lower/upper.
struct InputBounds {
  bool is_box = true;
  Eigen::VectorXd lower, upper;  // box only
  Eigen::MatrixXd H;             // always set (2m rows for a box)
  Eigen::VectorXd c;
  /// The box lower <= u <= upper, with H and c set (rows 2j: u_j <= upper_j, 2j + 1: -u_j <= -lower_j).
  static InputBounds Box(Eigen::VectorXd lower, Eigen::VectorXd upper);
  /// Tolerance used by Contains: |violation| <= tol * (1 + |c_i|).
  static constexpr double kTolerance = 1e-9;
  bool Contains(const Eigen::VectorXd& u) const;
  /// Largest violation max_i (H u - c)_i (<= 0 inside).
  double Violation(const Eigen::VectorXd& u, int* row = nullptr) const;
};

/// The workspace box. Means must stay inside.
struct StateBounds {
  Eigen::VectorXd lower, upper;  // entries may be +-infinity
  static constexpr double kTolerance = 1e-9;
  /// The tolerance of state i's bounds: kTolerance times the larger of |bound| and the width
  /// of the bounds (1 + |bound| where the width is not finite), so that it scales with the
  /// state's units (a verdict must not change when a state is rescaled).
  double Slack(Eigen::Index i, double bound) const;
  /// True iff lower - tol <= x <= upper + tol (tol: Slack).
  bool Contains(const Eigen::VectorXd& x, int* violated_index = nullptr) const;
};

struct Belief {
  Eigen::VectorXd mean;        // m
  Eigen::MatrixXd covariance;  // S
};

/// A chance-constraint atom P(h'x <= a) > 1 - eps: holds at N(m, S) iff
/// h'm + q sqrt(h'S h) < a with q = Phi^-1(1 - eps). Its negation holds iff
/// -h'm + q sqrt(h'S h) < -a.
struct Atom {
  std::string name;   // "low" for a half-space predicate, "pole1.px.hi" for a box face
  Eigen::VectorXd h;  // n
  double a = 0.0;
  double eps = 0.05;
  double q = 0.0;     // Phi^-1(1 - eps)
  int predicate = -1; // index into Problem::predicates
};

struct Predicate {
  enum class Kind { kHalfSpace, kBox };
  std::string name;
  Kind kind = Kind::kHalfSpace;
  double eps = 0.05;
  std::vector<int> atoms;  // indices into Problem::atoms (a box: its finite faces)
  int node = -1;           // formula node of the predicate (conjunction of its atoms)
  int negated_node = -1;   // formula node of its negation (disjunction of negated atoms)
  // Box predicates: the bounds per state (infinite where unconstrained).
  Eigen::VectorXd box_lower, box_upper;
};

/// Optional solver settings from the spec's `solver:` section (command-line flags override).
struct SolverSettings {
  std::optional<std::uint64_t> seed;
  std::optional<double> time_limit;
  std::optional<int> max_bound;
  std::optional<int> samples;
};

/// The spec's `execution` block (spec-format.md, "Execution"): the controller that executes
/// the plan, u = u_nom + F (mhat - m), and which distribution the chances are certified for.
struct ExecutionSettings {
  enum class Chance { kMlo, kClosedLoop };
  Chance chance = Chance::kMlo;
  bool given = false;             // the spec has an `execution` block
  Eigen::MatrixXd state_weight;   // Q, n x n, symmetric PSD (default I)
  Eigen::MatrixXd input_weight;   // R_u, m x m, symmetric PD (default I)
  /// F (m x n) of the stabilizing DARE solution for these weights (control.h, SolveLqr);
  /// nullopt when there is none (allowed under mlo only: `simulate` then flies open loop).
  std::optional<Eigen::MatrixXd> gain;
  /// Where W(x) is evaluated in the closed-loop covariances (`execution.noise`, an idprtl
  /// extension of spec 1.1; docs/closed_loop.md, "Expected noise"): at the nominal means (the
  /// contract's recursions, the default) or as its expectation along the a-priori true state.
  enum class Noise { kNominal, kExpected };
  Noise noise = Noise::kNominal;
  bool closed_loop() const { return chance == Chance::kClosedLoop; }
  bool expected_noise() const { return closed_loop() && noise == Noise::kExpected; }
};

struct Problem {
  std::string source;  // the spec's file name, for messages
  std::string name;
  std::string description;
  LinearSystem system;
  InputBounds input_bounds;
  StateBounds state_bounds;
  Belief initial;
  double eps = 0.05;
  std::vector<Atom> atoms;
  std::vector<Predicate> predicates;
  std::string formula_text;
  Formula formula;  // NNF over `atoms`
  SolverSettings solver;
  ExecutionSettings execution;
  std::vector<std::string> warnings;  // e.g. a predicate the formula does not use

  std::vector<std::string> AtomNames() const;
  /// The NNF formula as text (atom names as in docs/atoms.md).
  std::string FormulaString() const { return formula.ToString(AtomNames()); }
  /// A subformula as text for people: predicates by name (`pole1`, `!line`).
  std::string NodeString(int node) const;
  /// The whole formula that way.
  std::string ReadableFormula() const { return NodeString(formula.root()); }
  /// Index of a predicate by name, or -1.
  int PredicateIndex(const std::string& name) const;
};

/// The problem with the untimed formula that its timed one implies (Formula::Untimed,
/// docs/discrete_layer.md "Time bounds"): what the discrete and continuous layers solve for
/// a spec v1.2 formula. Every run satisfying `problem` satisfies the result, so an empty
/// abstraction of the result is a proof for `problem`, while a plan for the result must
/// still be verified on `problem`. Node indices (predicates) stay valid. Without time bounds
/// an identical copy.
Problem UntimedProblem(const Problem& problem);

/// Throws std::invalid_argument naming `who` if the formula has time bounds: for the parts of
/// the discrete layer that read U and R as unbounded (BMC, the emptiness check, the
/// shortest-run and explicit searches); they take UntimedProblem's formula instead.
void RequireUntimed(const Problem& problem, const char* who);

}  // namespace idprtl
