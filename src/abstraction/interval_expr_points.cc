// Point evaluation of noise expressions (IntervalExpression::EvaluatePoint and the branch
// evaluations); see interval_expr.h. The batch forms (EvaluatePoints, EvaluateWithBranchPoints)
// do the same operations as the recursive ones, node by node over all points: the expected
// noise's quadrature (src/control/noise_margin.cc) evaluates W at 128 points and more per call.

#include <algorithm>
#include <cmath>

#include "abstraction/interval_expr.h"

namespace idprtl::internal {

// a^b at a point. Small integer exponents by multiplication: the noise expressions' squares
// went through std::pow, a third of the closed-loop quadrotor's solve (its E[W] quadrature
// evaluates W at thousands of points). Within an ulp of std::pow; NaN and infinities as pow.
namespace {
double Power(double a, double b) {
  if (b == 2.0) return a * a;
  if (b == 1.0) return a;
  if (b == 3.0) return a * a * a;
  if (b == 4.0) {
    const double s = a * a;
    return s * s;
  }
  return std::pow(a, b);
}
}  // namespace

double IntervalExpression::Point(int id, const std::vector<double>& x) const {
  const Node& n = nodes_[id];
  auto arg = [&](int i) { return Point(n.args[i], x); };
  switch (n.op) {
    case Op::kNum: return n.value;
    case Op::kVar: return x[n.var];
    case Op::kNeg: return -arg(0);
    case Op::kAdd: return arg(0) + arg(1);
    case Op::kSub: return arg(0) - arg(1);
    case Op::kMul: return arg(0) * arg(1);
    case Op::kDiv: return arg(0) / arg(1);
    case Op::kPow: return Power(arg(0), arg(1));
    case Op::kAbs: {  // as muParser: abs(-0) = -0
      const double v = arg(0);
      return v >= 0 ? v : -v;
    }
    case Op::kSqrt: return std::sqrt(arg(0));
    case Op::kExp: return std::exp(arg(0));
    case Op::kLog: return std::log(arg(0));
    case Op::kLog10: return std::log10(arg(0));
    case Op::kLog2: return std::log2(arg(0));
    case Op::kMin:
    case Op::kMax: {
      double r = arg(0);
      for (size_t i = 1; i < n.args.size(); ++i) r = n.op == Op::kMin ? std::min(r, arg(static_cast<int>(i)))
                                                                      : std::max(r, arg(static_cast<int>(i)));
      return r;
    }
    case Op::kSum:
    case Op::kAvg: {
      double s = 0.0;
      for (size_t i = 0; i < n.args.size(); ++i) s += arg(static_cast<int>(i));
      return n.op == Op::kAvg ? s / static_cast<double>(n.args.size()) : s;
    }
  }
  return std::nan("");
}

double IntervalExpression::EvaluatePoint(const std::vector<double>& x) const { return Point(root_, x); }

double IntervalExpression::EvaluateOnBranch(const std::vector<double>& x, const std::vector<double>& ref) const {
  return Branch(root_, x, ref);
}

double IntervalExpression::Branch(int id, const std::vector<double>& x, const std::vector<double>& ref) const {
  const Node& n = nodes_[id];
  auto arg = [&](int i) { return Branch(n.args[i], x, ref); };
  switch (n.op) {
    case Op::kNum: return n.value;
    case Op::kVar: return x[n.var];
    case Op::kNeg: return -arg(0);
    case Op::kAdd: return arg(0) + arg(1);
    case Op::kSub: return arg(0) - arg(1);
    case Op::kMul: return arg(0) * arg(1);
    case Op::kDiv: return arg(0) / arg(1);
    case Op::kPow: return Power(arg(0), arg(1));
    case Op::kAbs: return Point(n.args[0], ref) >= 0 ? arg(0) : -arg(0);
    case Op::kSqrt: return std::sqrt(arg(0));
    case Op::kExp: return std::exp(arg(0));
    case Op::kLog: return std::log(arg(0));
    case Op::kLog10: return std::log10(arg(0));
    case Op::kLog2: return std::log2(arg(0));
    case Op::kMin:
    case Op::kMax: {
      size_t best = 0;
      double v = Point(n.args[0], ref);
      for (size_t i = 1; i < n.args.size(); ++i) {
        const double w = Point(n.args[i], ref);
        if (n.op == Op::kMin ? w < v : w > v) v = w, best = i;
      }
      return arg(static_cast<int>(best));
    }
    case Op::kSum:
    case Op::kAvg: {
      double s = 0.0;
      for (size_t i = 0; i < n.args.size(); ++i) s += arg(static_cast<int>(i));
      return n.op == Op::kAvg ? s / static_cast<double>(n.args.size()) : s;
    }
  }
  return std::nan("");
}

void IntervalExpression::BranchChoices(const std::vector<double>& ref, std::vector<int>* choices) const {
  choices->assign(nodes_.size(), 0);
  for (size_t id = 0; id < nodes_.size(); ++id) {
    const Node& n = nodes_[id];
    if (n.op == Op::kAbs) (*choices)[id] = Point(n.args[0], ref) >= 0 ? 1 : -1;
    if (n.op != Op::kMin && n.op != Op::kMax) continue;
    int best = 0;
    double v = Point(n.args[0], ref);
    for (size_t i = 1; i < n.args.size(); ++i) {
      const double w = Point(n.args[i], ref);
      if (n.op == Op::kMin ? w < v : w > v) v = w, best = static_cast<int>(i);
    }
    (*choices)[id] = best;
  }
}

void IntervalExpression::EvaluateWithBranch(const std::vector<double>& x, const std::vector<int>& choices,
                                            double* value, double* branch) const {
  Dual(root_, x, choices, value, branch);
}

void IntervalExpression::Dual(int id, const std::vector<double>& x, const std::vector<int>& choices, double* v,
                              double* b) const {
  if (!branches_[id]) {
    *v = *b = Point(id, x);
    return;
  }
  const Node& n = nodes_[id];
  double v0, b0, v1, b1;
  switch (n.op) {
    case Op::kNeg: Dual(n.args[0], x, choices, &v0, &b0); *v = -v0, *b = -b0; return;
    case Op::kAdd:
    case Op::kSub:
    case Op::kMul:
    case Op::kDiv:
    case Op::kPow: {
      Dual(n.args[0], x, choices, &v0, &b0);
      Dual(n.args[1], x, choices, &v1, &b1);
      auto f = [&](double p, double q) {
        switch (n.op) {
          case Op::kAdd: return p + q;
          case Op::kSub: return p - q;
          case Op::kMul: return p * q;
          case Op::kDiv: return p / q;
          default: return Power(p, q);
        }
      };
      *v = f(v0, v1), *b = f(b0, b1);
      return;
    }
    case Op::kAbs:
      Dual(n.args[0], x, choices, &v0, &b0);
      *v = v0 >= 0 ? v0 : -v0;
      *b = choices[id] >= 0 ? b0 : -b0;
      return;
    case Op::kSqrt:
    case Op::kExp:
    case Op::kLog:
    case Op::kLog10:
    case Op::kLog2: {
      Dual(n.args[0], x, choices, &v0, &b0);
      double (*f)(double) = n.op == Op::kSqrt ? static_cast<double (*)(double)>(std::sqrt)
                            : n.op == Op::kExp ? static_cast<double (*)(double)>(std::exp)
                            : n.op == Op::kLog ? static_cast<double (*)(double)>(std::log)
                            : n.op == Op::kLog10 ? static_cast<double (*)(double)>(std::log10)
                                                 : static_cast<double (*)(double)>(std::log2);
      *v = f(v0), *b = f(b0);
      return;
    }
    case Op::kMin:
    case Op::kMax: {
      double r = 0, chosen = 0;
      for (size_t i = 0; i < n.args.size(); ++i) {
        Dual(n.args[i], x, choices, &v0, &b0);
        r = i == 0 ? v0 : (n.op == Op::kMin ? std::min(r, v0) : std::max(r, v0));
        if (static_cast<int>(i) == choices[id]) chosen = b0;
      }
      *v = r, *b = chosen;
      return;
    }
    case Op::kSum:
    case Op::kAvg: {
      double sv = 0, sb = 0;
      for (int a : n.args) {
        Dual(a, x, choices, &v0, &b0);
        sv += v0, sb += b0;
      }
      const double k = n.op == Op::kAvg ? static_cast<double>(n.args.size()) : 1.0;
      *v = sv / k, *b = sb / k;
      return;
    }
    default: *v = *b = Point(id, x); return;
  }
}

void IntervalExpression::EvaluatePoints(const double* x, int stride, int count, double* value,
                                        std::vector<double>* work) const {
  Points<false>(x, stride, count, nullptr, value, nullptr, work);
}

void IntervalExpression::EvaluateWithBranchPoints(const double* x, int stride, int count,
                                                  const std::vector<int>& choices, double* value, double* branch,
                                                  std::vector<double>* work) const {
  Points<true>(x, stride, count, &choices, value, branch, work);
}

// Row `id` of the table holds node id's values at the points; with kBranch a second table holds
// the values on the branch `choices` (Dual's b; equal to the value where no min, max or abs is
// below the node, as Dual takes Point there). Each operation is Point's (and Dual's) own.
template <bool kBranch>
void IntervalExpression::Points(const double* x, int stride, int count, const std::vector<int>* choices,
                                double* value, double* branch, std::vector<double>* work) const {
  const size_t rows = nodes_.size(), cols = static_cast<size_t>(count);
  work->resize((kBranch ? 2 : 1) * rows * cols);
  double* const V = work->data();
  double* const B = kBranch ? V + rows * cols : nullptr;
  for (int id : order_) {
    const Node& n = nodes_[id];
    double* v = V + static_cast<size_t>(id) * cols;
    const double* a0 = n.args.empty() ? nullptr : V + static_cast<size_t>(n.args[0]) * cols;
    const double* a1 = n.args.size() < 2 ? nullptr : V + static_cast<size_t>(n.args[1]) * cols;
    switch (n.op) {
      case Op::kNum: std::fill(v, v + cols, n.value); break;
      case Op::kVar:
        for (size_t j = 0; j < cols; ++j) v[j] = x[j * stride + n.var];
        break;
      case Op::kNeg: for (size_t j = 0; j < cols; ++j) v[j] = -a0[j]; break;
      case Op::kAdd: for (size_t j = 0; j < cols; ++j) v[j] = a0[j] + a1[j]; break;
      case Op::kSub: for (size_t j = 0; j < cols; ++j) v[j] = a0[j] - a1[j]; break;
      case Op::kMul: for (size_t j = 0; j < cols; ++j) v[j] = a0[j] * a1[j]; break;
      case Op::kDiv: for (size_t j = 0; j < cols; ++j) v[j] = a0[j] / a1[j]; break;
      case Op::kPow: for (size_t j = 0; j < cols; ++j) v[j] = Power(a0[j], a1[j]); break;
      case Op::kAbs: for (size_t j = 0; j < cols; ++j) v[j] = a0[j] >= 0 ? a0[j] : -a0[j]; break;
      case Op::kSqrt: for (size_t j = 0; j < cols; ++j) v[j] = std::sqrt(a0[j]); break;
      case Op::kExp: for (size_t j = 0; j < cols; ++j) v[j] = std::exp(a0[j]); break;
      case Op::kLog: for (size_t j = 0; j < cols; ++j) v[j] = std::log(a0[j]); break;
      case Op::kLog10: for (size_t j = 0; j < cols; ++j) v[j] = std::log10(a0[j]); break;
      case Op::kLog2: for (size_t j = 0; j < cols; ++j) v[j] = std::log2(a0[j]); break;
      case Op::kMin:
      case Op::kMax:
        std::copy(a0, a0 + cols, v);
        for (size_t i = 1; i < n.args.size(); ++i) {
          const double* a = V + static_cast<size_t>(n.args[i]) * cols;
          if (n.op == Op::kMin)
            for (size_t j = 0; j < cols; ++j) v[j] = std::min(v[j], a[j]);
          else
            for (size_t j = 0; j < cols; ++j) v[j] = std::max(v[j], a[j]);
        }
        break;
      case Op::kSum:
      case Op::kAvg: {
        std::fill(v, v + cols, 0.0);
        for (int arg : n.args) {
          const double* a = V + static_cast<size_t>(arg) * cols;
          for (size_t j = 0; j < cols; ++j) v[j] += a[j];
        }
        if (n.op == Op::kAvg) {
          const double k = static_cast<double>(n.args.size());
          for (size_t j = 0; j < cols; ++j) v[j] /= k;
        }
        break;
      }
    }
    if constexpr (kBranch) {
      double* b = B + static_cast<size_t>(id) * cols;
      if (!branches_[id]) {
        std::copy(v, v + cols, b);
        continue;
      }
      const double* b0 = n.args.empty() ? nullptr : B + static_cast<size_t>(n.args[0]) * cols;
      const double* b1 = n.args.size() < 2 ? nullptr : B + static_cast<size_t>(n.args[1]) * cols;
      switch (n.op) {
        case Op::kNeg: for (size_t j = 0; j < cols; ++j) b[j] = -b0[j]; break;
        case Op::kAdd: for (size_t j = 0; j < cols; ++j) b[j] = b0[j] + b1[j]; break;
        case Op::kSub: for (size_t j = 0; j < cols; ++j) b[j] = b0[j] - b1[j]; break;
        case Op::kMul: for (size_t j = 0; j < cols; ++j) b[j] = b0[j] * b1[j]; break;
        case Op::kDiv: for (size_t j = 0; j < cols; ++j) b[j] = b0[j] / b1[j]; break;
        case Op::kPow: for (size_t j = 0; j < cols; ++j) b[j] = Power(b0[j], b1[j]); break;
        case Op::kAbs:
          if ((*choices)[id] >= 0) std::copy(b0, b0 + cols, b);
          else for (size_t j = 0; j < cols; ++j) b[j] = -b0[j];
          break;
        case Op::kSqrt: for (size_t j = 0; j < cols; ++j) b[j] = std::sqrt(b0[j]); break;
        case Op::kExp: for (size_t j = 0; j < cols; ++j) b[j] = std::exp(b0[j]); break;
        case Op::kLog: for (size_t j = 0; j < cols; ++j) b[j] = std::log(b0[j]); break;
        case Op::kLog10: for (size_t j = 0; j < cols; ++j) b[j] = std::log10(b0[j]); break;
        case Op::kLog2: for (size_t j = 0; j < cols; ++j) b[j] = std::log2(b0[j]); break;
        case Op::kMin:
        case Op::kMax: {
          const double* c = B + static_cast<size_t>(n.args[(*choices)[id]]) * cols;
          std::copy(c, c + cols, b);
          break;
        }
        case Op::kSum:
        case Op::kAvg: {
          std::fill(b, b + cols, 0.0);
          for (int arg : n.args) {
            const double* a = B + static_cast<size_t>(arg) * cols;
            for (size_t j = 0; j < cols; ++j) b[j] += a[j];
          }
          const double k = n.op == Op::kAvg ? static_cast<double>(n.args.size()) : 1.0;
          for (size_t j = 0; j < cols; ++j) b[j] /= k;
          break;
        }
        default: std::copy(v, v + cols, b); break;
      }
    }
  }
  const double* root = V + static_cast<size_t>(root_) * cols;
  std::copy(root, root + cols, value);
  if constexpr (kBranch) {
    const double* root_b = B + static_cast<size_t>(root_) * cols;
    std::copy(root_b, root_b + cols, branch);
  }
}

}  // namespace idprtl::internal
