// Interval evaluation of noise expressions; see interval_expr.h.

#include "abstraction/interval_expr.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>

namespace idprtl::internal {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double Dn(double x, int ulps = 1) {
  for (int i = 0; i < ulps && x > -kInf; ++i) x = std::nextafter(x, -kInf);
  return x;
}
double Up(double x, int ulps = 1) {
  for (int i = 0; i < ulps && x < kInf; ++i) x = std::nextafter(x, kInf);
  return x;
}
constexpr int kTranscUlps = 4;

bool Empty(const Interval& a) { return a.lo > a.hi; }
Interval EmptyNan() { return {kInf, -kInf, true}; }
bool HasInf(const Interval& a) { return std::isinf(a.lo) || std::isinf(a.hi); }
bool HasZero(const Interval& a) { return a.lo <= 0 && a.hi >= 0; }

// Widens [lo, hi] by `ulps` outward; a NaN endpoint (inf - inf) becomes infinite and sets nan.
Interval Make(double lo, double hi, bool nan, int ulps) {
  if (std::isnan(lo)) lo = -kInf, nan = true;
  if (std::isnan(hi)) hi = kInf, nan = true;
  return {Dn(lo, ulps), Up(hi, ulps), nan};
}

Interval Neg(const Interval& a) {
  if (Empty(a)) return a;
  return {-a.hi, -a.lo, a.nan};
}

Interval Add(const Interval& a, const Interval& b) {
  if (Empty(a) || Empty(b)) return EmptyNan();
  const bool nan = a.nan || b.nan || (a.hi == kInf && b.lo == -kInf) || (a.lo == -kInf && b.hi == kInf);
  return Make(a.lo + b.lo, a.hi + b.hi, nan, 1);
}

double MulCorner(double x, double y) { return (x == 0 || y == 0) ? 0.0 : x * y; }

Interval Mul(const Interval& a, const Interval& b) {
  if (Empty(a) || Empty(b)) return EmptyNan();
  const bool nan = a.nan || b.nan || (HasZero(a) && HasInf(b)) || (HasZero(b) && HasInf(a));
  const double c[4] = {MulCorner(a.lo, b.lo), MulCorner(a.lo, b.hi), MulCorner(a.hi, b.lo), MulCorner(a.hi, b.hi)};
  return Make(*std::min_element(c, c + 4), *std::max_element(c, c + 4), nan, 1);
}

Interval Div(const Interval& a, const Interval& b) {
  if (Empty(a) || Empty(b)) return EmptyNan();
  if (HasZero(b) || (HasInf(a) && HasInf(b))) return {-kInf, kInf, true};
  const double c[4] = {a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi};
  return Make(*std::min_element(c, c + 4), *std::max_element(c, c + 4), a.nan || b.nan, 1);
}

Interval Abs(const Interval& a) {
  if (Empty(a)) return a;
  if (a.lo >= 0) return a;
  if (a.hi <= 0) return Neg(a);
  return {0.0, std::max(-a.lo, a.hi), a.nan};
}

Interval Sqrt(const Interval& a) {
  if (Empty(a) || a.hi < 0) return EmptyNan();
  const double lo = std::max(a.lo, 0.0);
  return {std::max(0.0, Dn(std::sqrt(lo))), Up(std::sqrt(a.hi)), a.nan || a.lo < 0};
}

Interval Exp(const Interval& a) {
  if (Empty(a)) return a;
  return {std::max(0.0, Dn(std::exp(a.lo), kTranscUlps)), Up(std::exp(a.hi), kTranscUlps), a.nan};
}

// log, log10, log2: increasing on [0, inf] (log 0 = -inf), NaN below 0.
Interval Log(const Interval& a, double (*f)(double)) {
  if (Empty(a) || a.hi < 0) return EmptyNan();
  const double lo = std::max(a.lo, 0.0);
  return {Dn(f(lo), kTranscUlps), Up(f(a.hi), kTranscUlps), a.nan || a.lo < 0};
}

// min / max over the arguments with muParser's NaN rule (a NaN argument may be dropped by
// std::min / std::max, depending on its position): the non-NaN result lies within the hull of
// the arguments' lower (upper) ends, and an argument that is never NaN always takes part.
Interval MinMax(const std::vector<Interval>& v, bool is_min) {
  bool nan = false, any_sure = false;
  double lo = kInf, hi = -kInf, sure = is_min ? kInf : -kInf;
  for (const Interval& a : v) {
    nan = nan || a.nan;
    if (Empty(a)) continue;
    lo = std::min(lo, a.lo);
    hi = std::max(hi, a.hi);
    if (!a.nan) {
      any_sure = true;
      sure = is_min ? std::min(sure, a.hi) : std::max(sure, a.lo);
    }
  }
  if (lo > hi) return EmptyNan();
  if (any_sure) (is_min ? hi : lo) = sure;
  return {lo, hi, nan};
}

bool IsInteger(double y) { return std::isfinite(y) && std::floor(y) == y; }

}  // namespace

Interval IntervalPow(const Interval& x, const Interval& y) {
  // pow(1, NaN) = pow(NaN, 0) = 1 (C99 F.9.4.4).
  if (Empty(y)) return !Empty(x) && x.lo <= 1 && x.hi >= 1 ? Interval{1.0, 1.0, true} : EmptyNan();
  if (Empty(x)) return HasZero(y) ? Interval{1.0, 1.0, true} : EmptyNan();
  const bool nan = x.nan || y.nan;
  auto P = [](double a, double b) { return std::pow(a, b); };
  if (y.lo == y.hi && IsInteger(y.lo)) {
    const double n = y.lo;
    if (n == 0) return {1.0, 1.0, y.nan};  // pow(anything, 0) = 1, NaN included
    const bool odd = std::fmod(n, 2.0) != 0;
    double lo, hi;
    if (n > 0) {
      if (odd) lo = P(x.lo, n), hi = P(x.hi, n);
      else if (x.lo >= 0) lo = P(x.lo, n), hi = P(x.hi, n);
      else if (x.hi <= 0) lo = P(x.hi, n), hi = P(x.lo, n);
      else lo = 0.0, hi = std::max(P(x.lo, n), P(x.hi, n));
    } else if (HasZero(x)) {
      if (odd) return {-kInf, kInf, nan};
      lo = P(std::max(-x.lo, x.hi), n), hi = kInf;
    } else {
      // Away from 0: decreasing in |x|; odd keeps the sign.
      if (odd) lo = P(x.hi, n), hi = P(x.lo, n);
      else if (x.lo > 0) lo = P(x.hi, n), hi = P(x.lo, n);
      else lo = P(x.lo, n), hi = P(x.hi, n);
    }
    Interval r = Make(lo, hi, nan, kTranscUlps);
    if (!odd) r.lo = std::max(r.lo, 0.0);
    return r;
  }
  if (y.lo == y.hi && std::isinf(y.lo)) return {0.0, kInf, nan};  // pow(x, +-inf): 0, 1 or inf
  Interval b = x;
  bool n2 = nan;
  double extra = std::nan("");  // pow(-inf, y) for a non-integer point y: +inf (y > 0) or 0
  if (x.lo < 0) {
    // A negative base gives NaN for a non-integer exponent, a real value for an integer one.
    if (y.lo != y.hi) return {-kInf, kInf, true};
    if (x.lo == -kInf) extra = y.lo > 0 ? kInf : 0.0;
    if (x.hi < 0) return std::isnan(extra) ? EmptyNan() : Interval{extra, extra, true};
    b.lo = 0.0;
    n2 = true;
  }
  // b >= 0: pow = exp(y log b), and y * log b is extreme at a corner of the box.
  const double c[4] = {P(b.lo, y.lo), P(b.lo, y.hi), P(b.hi, y.lo), P(b.hi, y.hi)};
  double lo = kInf, hi = -kInf;
  for (double v : c) {
    if (std::isnan(v)) return {-kInf, kInf, true};
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  if (HasZero(y) || (b.lo <= 1 && b.hi >= 1)) lo = std::min(lo, 1.0), hi = std::max(hi, 1.0);
  if (!std::isnan(extra)) lo = std::min(lo, extra), hi = std::max(hi, extra);
  Interval r = Make(lo, hi, n2, kTranscUlps);
  r.lo = std::max(r.lo, 0.0);
  return r;
}

// Recursive descent over muParser's grammar for the subset (see the header).
class ExpressionParser {
 public:
  ExpressionParser(const std::string& s, const std::vector<std::string>& vars, IntervalExpression* out)
      : s_(s), vars_(vars), out_(out) {}

  bool Run(std::string* why) {
    const int root = Expr();
    Skip();
    if (root < 0 || pos_ != s_.size()) {
      if (why) *why = error_.empty() ? "unexpected '" + s_.substr(pos_, 10) + "'" : error_;
      return false;
    }
    out_->root_ = root;
    return true;
  }

 private:
  using Op = IntervalExpression::Op;
  void Skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool Eat(char c) {
    Skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  int Add(Op op, std::vector<int> args, double value = 0.0, int var = -1) {
    IntervalExpression::Node n;
    n.op = op;
    n.args = std::move(args);
    n.value = value;
    n.var = var;
    out_->nodes_.push_back(std::move(n));
    return static_cast<int>(out_->nodes_.size()) - 1;
  }
  int Fail(const std::string& why) {
    if (error_.empty()) error_ = why;
    return -1;
  }
  int Expr() {
    int left = Term();
    while (left >= 0) {
      if (Eat('+')) {
        const int r = Term();
        left = r < 0 ? -1 : Add(Op::kAdd, {left, r});
      } else if (Eat('-')) {
        const int r = Term();
        left = r < 0 ? -1 : Add(Op::kSub, {left, r});
      } else {
        break;
      }
    }
    return left;
  }
  int Term() {
    int left = Unary();
    while (left >= 0) {
      if (Eat('*')) {
        const int r = Unary();
        left = r < 0 ? -1 : Add(Op::kMul, {left, r});
      } else if (Eat('/')) {
        const int r = Unary();
        left = r < 0 ? -1 : Add(Op::kDiv, {left, r});
      } else {
        break;
      }
    }
    return left;
  }
  int Unary() {
    if (Eat('-')) {
      const int a = Unary();
      return a < 0 ? -1 : Add(Op::kNeg, {a});
    }
    if (Eat('+')) return Unary();
    return Power();
  }
  int Power() {
    const int base = Primary();
    if (base < 0) return -1;
    if (!Eat('^')) return base;
    const int e = Unary();  // right-associative, with a signed exponent
    return e < 0 ? -1 : Add(Op::kPow, {base, e});
  }
  int Primary() {
    Skip();
    if (pos_ >= s_.size()) return Fail("unexpected end");
    const char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      const int e = Expr();
      if (e < 0) return -1;
      return Eat(')') ? e : Fail("missing ')'");
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      size_t p = pos_;
      bool digits = false;
      while (p < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p]))) ++p, digits = true;
      if (p < s_.size() && s_[p] == '.') {
        ++p;
        while (p < s_.size() && std::isdigit(static_cast<unsigned char>(s_[p]))) ++p, digits = true;
      }
      if (!digits) return Fail("bad number");
      if (p < s_.size() && (s_[p] == 'e' || s_[p] == 'E')) {
        size_t q = p + 1;
        if (q < s_.size() && (s_[q] == '+' || s_[q] == '-')) ++q;
        if (q >= s_.size() || !std::isdigit(static_cast<unsigned char>(s_[q]))) return Fail("bad number");
        while (q < s_.size() && std::isdigit(static_cast<unsigned char>(s_[q]))) ++q;
        p = q;
      }
      const double v = std::strtod(s_.substr(pos_, p - pos_).c_str(), nullptr);
      pos_ = p;
      return Add(Op::kNum, {}, v);
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t p = pos_;
      while (p < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[p])) || s_[p] == '_')) ++p;
      const std::string name = s_.substr(pos_, p - pos_);
      pos_ = p;
      Skip();
      if (pos_ < s_.size() && s_[pos_] == '(') {
        static const std::map<std::string, std::pair<Op, bool>> kFunctions = {
            {"abs", {Op::kAbs, false}},   {"sqrt", {Op::kSqrt, false}},  {"exp", {Op::kExp, false}},
            {"log", {Op::kLog, false}},   {"ln", {Op::kLog, false}},     {"log10", {Op::kLog10, false}},
            {"log2", {Op::kLog2, false}}, {"min", {Op::kMin, true}},     {"max", {Op::kMax, true}},
            {"sum", {Op::kSum, true}},    {"avg", {Op::kAvg, true}}};
        auto it = kFunctions.find(name);
        if (it == kFunctions.end()) return Fail("function '" + name + "' is not bounded by interval evaluation");
        ++pos_;
        std::vector<int> args;
        do {
          const int a = Expr();
          if (a < 0) return -1;
          args.push_back(a);
        } while (Eat(','));
        if (!Eat(')')) return Fail("missing ')'");
        if (!it->second.second && args.size() != 1) return Fail("'" + name + "' takes one argument");
        return Add(it->second.first, std::move(args));
      }
      for (size_t i = 0; i < vars_.size(); ++i)
        if (vars_[i] == name) {
          if (std::find(out_->used_.begin(), out_->used_.end(), static_cast<int>(i)) == out_->used_.end())
            out_->used_.push_back(static_cast<int>(i));
          return Add(Op::kVar, {}, 0.0, static_cast<int>(i));
        }
      return Fail("'" + name + "' is not a state name");
    }
    return Fail(std::string("'") + c + "' is not bounded by interval evaluation");
  }

  const std::string& s_;
  const std::vector<std::string>& vars_;
  IntervalExpression* out_;
  size_t pos_ = 0;
  std::string error_;
};

std::optional<IntervalExpression> IntervalExpression::Parse(const std::string& text,
                                                            const std::vector<std::string>& vars,
                                                            std::string* why) {
  IntervalExpression e;
  ExpressionParser p(text, vars, &e);
  if (!p.Run(why)) return std::nullopt;
  std::sort(e.used_.begin(), e.used_.end());
  // Which subtrees hold a min, max or abs (children come before their parents? not assumed:
  // a fixed point over the nodes).
  e.branches_.assign(e.nodes_.size(), false);
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t i = 0; i < e.nodes_.size(); ++i) {
      const Node& n = e.nodes_[i];
      bool b = n.op == Op::kMin || n.op == Op::kMax || n.op == Op::kAbs;
      for (int a : n.args) b = b || e.branches_[a];
      if (b && !e.branches_[i]) e.branches_[i] = true, changed = true;
    }
  }
  // Every node reachable from the root once, children before parents.
  std::vector<char> seen(e.nodes_.size(), 0);
  auto visit = [&](auto&& self, int id) -> void {
    if (seen[id]) return;
    seen[id] = 1;
    for (int a : e.nodes_[id].args) self(self, a);
    e.order_.push_back(id);
  };
  visit(visit, e.root_);
  return e;
}

Interval IntervalExpression::Evaluate(const std::vector<Interval>& box) const { return Eval(root_, box); }

namespace {
// muParser's optimizer rewrites expressions (a*x + b forms, constant folding), which can turn an
// infinite intermediate into NaN where the literal evaluation has none (log(0) * (x + x)); so
// any value that may be infinite or close to overflow may also be NaN.
Interval Flag(Interval r) {
  if (!Empty(r) && !(std::abs(r.lo) <= 1e300 && std::abs(r.hi) <= 1e300)) r.nan = true;
  return r;
}
}  // namespace

Interval IntervalExpression::Eval(int id, const std::vector<Interval>& box) const { return Flag(Eval1(id, box)); }

Interval IntervalExpression::Eval1(int id, const std::vector<Interval>& box) const {
  return Eval1With(id, box, [&](int child) { return Eval(child, box); });
}

template <typename Child>
Interval IntervalExpression::Eval1With(int id, const std::vector<Interval>& box, const Child& child) const {
  const Node& n = nodes_[id];
  auto arg = [&](int i) { return child(n.args[i]); };
  switch (n.op) {
    case Op::kNum: return {n.value, n.value, false};
    case Op::kVar: return box[n.var];
    case Op::kNeg: return Neg(arg(0));
    case Op::kAdd: return Add(arg(0), arg(1));
    case Op::kSub: return Add(arg(0), Neg(arg(1)));
    case Op::kMul: return Mul(arg(0), arg(1));
    case Op::kDiv: return Div(arg(0), arg(1));
    case Op::kPow: return IntervalPow(arg(0), arg(1));
    case Op::kAbs: return Abs(arg(0));
    case Op::kSqrt: return Sqrt(arg(0));
    case Op::kExp: return Exp(arg(0));
    case Op::kLog: return Log(arg(0), [](double v) { return std::log(v); });
    case Op::kLog10: return Log(arg(0), [](double v) { return std::log10(v); });
    case Op::kLog2: return Log(arg(0), [](double v) { return std::log2(v); });
    case Op::kMin:
    case Op::kMax: {
      std::vector<Interval> v;
      for (size_t i = 0; i < n.args.size(); ++i) v.push_back(arg(static_cast<int>(i)));
      return MinMax(v, n.op == Op::kMin);
    }
    case Op::kSum:
    case Op::kAvg: {
      Interval s = arg(0);
      for (size_t i = 1; i < n.args.size(); ++i) s = Add(s, arg(static_cast<int>(i)));
      if (n.op == Op::kAvg) {
        const double k = static_cast<double>(n.args.size());
        s = Div(s, {k, k, false});
      }
      return s;
    }
  }
  return {-kInf, kInf, true};
}

ExpressionShape IntervalExpression::ShapeOver(const std::vector<Interval>& box) const {
  // Every node's interval once, children first (the same operations as Evaluate's recursion,
  // so the same intervals): Shape asks for a node's interval and its children's at every node.
  std::vector<Interval> value(nodes_.size());
  for (int id : order_) value[id] = Flag(Eval1With(id, box, [&](int child) { return value[child]; }));
  return Shape(root_, box, value);
}

ExpressionShape IntervalExpression::Shape(int id, const std::vector<Interval>& box,
                                          const std::vector<Interval>& values) const {
  const Node& n = nodes_[id];
  const ExpressionShape kKink{false, -1};
  const ExpressionShape kAnalytic{true, -1};  // smooth, not a polynomial
  auto shape = [&](int i) { return Shape(n.args[i], box, values); };
  auto value = [&](int i) { return values[n.args[i]]; };
  auto join = [](const ExpressionShape& a, const ExpressionShape& b, bool multiply) {
    if (!a.smooth || !b.smooth) return ExpressionShape{false, -1};
    if (a.degree < 0 || b.degree < 0) return ExpressionShape{true, -1};
    return ExpressionShape{true, multiply ? a.degree + b.degree : std::max(a.degree, b.degree)};
  };
  if (values[id].nan) return kKink;
  switch (n.op) {
    case Op::kNum: return {true, 0};
    case Op::kVar: return {true, box[n.var].lo == box[n.var].hi ? 0 : 1};
    case Op::kNeg: return shape(0);
    case Op::kAdd:
    case Op::kSub: return join(shape(0), shape(1), false);
    case Op::kMul: return join(shape(0), shape(1), true);
    case Op::kDiv: {
      const Interval d = value(1);
      const ExpressionShape b = shape(1);
      if (HasZero(d) || !b.smooth) return kKink;
      const ExpressionShape a = shape(0);
      if (!a.smooth) return kKink;
      return b.degree == 0 ? a : kAnalytic;
    }
    case Op::kPow: {
      const ExpressionShape a = shape(0), b = shape(1);
      if (!a.smooth || !b.smooth) return kKink;
      const Interval y = value(1);
      if (b.degree == 0 && y.lo == y.hi && IsInteger(y.lo) && y.lo >= 0 && y.lo <= 64) {
        return {true, a.degree < 0 ? -1 : a.degree * static_cast<int>(y.lo)};
      }
      const Interval x = value(0);
      if (b.degree == 0 && y.lo == y.hi && IsInteger(y.lo)) return HasZero(x) ? kKink : kAnalytic;
      return x.lo > 0 ? kAnalytic : kKink;
    }
    case Op::kAbs: {
      const Interval x = value(0);
      const ExpressionShape a = shape(0);
      return (x.lo >= 0 || x.hi <= 0) ? a : kKink;
    }
    case Op::kSqrt:
    case Op::kLog:
    case Op::kLog10:
    case Op::kLog2: {
      const ExpressionShape a = shape(0);
      return a.smooth && value(0).lo > 0 ? kAnalytic : kKink;
    }
    case Op::kExp: return shape(0).smooth ? kAnalytic : kKink;
    case Op::kMin:
    case Op::kMax: {
      // One argument that lies below (min) or above (max) every other over the whole box.
      const bool is_min = n.op == Op::kMin;
      std::vector<Interval> v;
      for (size_t i = 0; i < n.args.size(); ++i) v.push_back(value(static_cast<int>(i)));
      for (size_t i = 0; i < v.size(); ++i) {
        bool wins = true;
        for (size_t j = 0; j < v.size() && wins; ++j)
          if (j != i) wins = is_min ? v[i].hi <= v[j].lo : v[i].lo >= v[j].hi;
        if (wins) return shape(static_cast<int>(i));
      }
      return kKink;
    }
    case Op::kSum:
    case Op::kAvg: {
      ExpressionShape s = shape(0);
      for (size_t i = 1; i < n.args.size(); ++i) s = join(s, shape(static_cast<int>(i)), false);
      return s;
    }
  }
  return kKink;
}

}  // namespace idprtl::internal
