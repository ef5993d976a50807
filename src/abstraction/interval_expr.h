#pragma once
// Interval evaluation of noise expressions (spec-format.md: a number or an expression over the
// state names with + - * / ^, min, max, abs, sqrt, exp, log). muParser has no interval mode,
// so the expression is parsed again here, with muParser's grammar for this subset (precedence
// + - < * / = unary sign < ^, ^ right-associative with a signed exponent: -x^2 = -(x^2),
// 2^-x^2 = 2^(-(x^2))), and evaluated over a box with outward rounding: every result interval
// contains every value muParser's double evaluation can give at a point of the box.
//
// Supported: numbers, the state names, + - * / ^, unary + -, ( ), and the functions abs,
// sqrt, exp, log, ln (both natural), log10, log2, min, max, sum, avg. Anything else
// (other muParser built-ins, constants, comparisons, ?:, &&) makes Parse fail: no bound.
//
// Soundness: the arithmetic and sqrt are correctly rounded in IEEE doubles, so widening each
// result by one ulp outward contains the rounded value; exp, log, log10, log2 and pow (glibc:
// errors below 1-2 ulp) are widened by 4 ulps. Values muParser can produce that are NaN (sqrt
// of a negative, 0 * inf, ...) are tracked by a flag, because muParser's min and max drop a
// NaN in a later argument (min(1, sqrt(-1)) = 1). A NaN variance is invalid in a plan, so the
// flag only matters inside min / max. muParser's optimizer rewrites expressions (a*x + b forms,
// constant folding) and can turn an infinite intermediate into NaN, so every interval that
// may hold an infinite (or nearly overflowing) value has the flag too. Tested against muParser at sampled points of random
// expressions (tests/emptiness_noise_bound_test.cc).

#include <optional>
#include <string>
#include <vector>

namespace idprtl::internal {

struct Interval {
  double lo = 0.0, hi = 0.0;  // [lo, hi] over the extended reals, lo <= hi
  bool nan = false;           // NaN possible as well
};

/// What an expression is over a box (IntervalExpression::ShapeOver): the quadrature of the
/// expected noise (src/control/noise_margin.cc) picks its rule by it.
struct ExpressionShape {
  /// Every min and max keeps one argument over the box (its interval lies below, for min, or
  /// above, for max, every other's), every abs argument keeps its sign, sqrt, log and a
  /// non-integer power see a positive argument, no division by an interval holding 0, and no
  /// NaN: the expression is one analytic branch on the box. False: a kink or a singularity
  /// may lie inside.
  bool smooth = true;
  /// On that branch, its total degree as a polynomial in the variables that vary over the box
  /// (a constant: 0); -1 if it is not a polynomial there (exp, log, sqrt, division by a
  /// non-constant, a non-integer or negative power). Meaningful only when smooth.
  int degree = 0;
};

class IntervalExpression {
 public:
  /// Parses `text` over the variables `vars`; nullopt with the reason in `why` if the
  /// expression uses something this evaluator does not bound.
  static std::optional<IntervalExpression> Parse(const std::string& text, const std::vector<std::string>& vars,
                                                 std::string* why = nullptr);
  /// Contains every value of the expression at points of the box (one interval per variable).
  Interval Evaluate(const std::vector<Interval>& box) const;
  /// The expression's shape over the box (ExpressionShape).
  ExpressionShape ShapeOver(const std::vector<Interval>& box) const;
  /// The analytic branch the expression takes at `ref`, evaluated at `x`: every min and max
  /// takes the argument that wins at `ref` (the first on a tie), every abs the sign it has
  /// there. At x = ref, EvaluatePoint(ref).
  double EvaluateOnBranch(const std::vector<double>& x, const std::vector<double>& ref) const;
  /// The choices EvaluateOnBranch makes at `ref` (one per node), for EvaluateWithBranch.
  void BranchChoices(const std::vector<double>& ref, std::vector<int>* choices) const;
  /// EvaluatePoint(x) and EvaluateOnBranch(x, ref) in one walk, `choices` from
  /// BranchChoices(ref); the subtrees without min, max or abs are evaluated once.
  void EvaluateWithBranch(const std::vector<double>& x, const std::vector<int>& choices, double* value,
                          double* branch) const;
  /// The same tree in plain doubles (as muParser computes it), for cross-checks.
  double EvaluatePoint(const std::vector<double>& x) const;
  /// EvaluatePoint at `count` points at once, the same operations point by point (so the same
  /// doubles), without the recursion: point j is x[j * stride + v] for variable v, its value
  /// goes to value[j]. `work` is scratch space (grown as needed).
  void EvaluatePoints(const double* x, int stride, int count, double* value, std::vector<double>* work) const;
  /// EvaluateWithBranch at `count` points at once, laid out as EvaluatePoints: the same doubles.
  void EvaluateWithBranchPoints(const double* x, int stride, int count, const std::vector<int>& choices,
                                double* value, double* branch, std::vector<double>* work) const;
  /// Variables the expression uses.
  const std::vector<int>& variables() const { return used_; }

 private:
  enum class Op { kNum, kVar, kNeg, kAdd, kSub, kMul, kDiv, kPow, kAbs, kSqrt, kExp, kLog, kLog10, kLog2, kMin, kMax, kSum, kAvg };
  struct Node {
    Op op;
    double value = 0.0;
    int var = -1;
    std::vector<int> args;
  };
  Interval Eval(int node, const std::vector<Interval>& box) const;
  Interval Eval1(int node, const std::vector<Interval>& box) const;
  // Eval1 with the children's intervals from child(id) (recursively, or from a table).
  template <typename Child>
  Interval Eval1With(int node, const std::vector<Interval>& box, const Child& child) const;
  ExpressionShape Shape(int node, const std::vector<Interval>& box, const std::vector<Interval>& values) const;
  template <bool kBranch>
  void Points(const double* x, int stride, int count, const std::vector<int>* choices, double* value,
              double* branch, std::vector<double>* work) const;
  double Point(int node, const std::vector<double>& x) const;
  double Branch(int node, const std::vector<double>& x, const std::vector<double>& ref) const;
  void Dual(int node, const std::vector<double>& x, const std::vector<int>& choices, double* value,
            double* branch) const;
  friend class ExpressionParser;
  std::vector<Node> nodes_;
  int root_ = -1;
  std::vector<int> used_;
  std::vector<bool> branches_;  // per node: its subtree holds a min, max or abs
  std::vector<int> order_;      // the nodes reachable from the root, children before parents
};

/// Outward interval operations (exposed for tests).
Interval IntervalPow(const Interval& x, const Interval& y);

}  // namespace idprtl::internal
