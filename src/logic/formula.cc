#include "idprtl/formula.h"

#include <algorithm>
#include <cctype>
#include <functional>
#include <map>
#include <set>

namespace idprtl {

Formula::Formula() = default;

int Formula::Add(const FormulaNode& n) {
  auto key = std::make_tuple(static_cast<int>(n.kind), n.left, n.right, n.literal.atom,
                             n.literal.negated ? 1 : 0, n.lo, n.hi);
  auto it = index_.find(key);
  if (it != index_.end()) return it->second;
  int id = static_cast<int>(nodes_.size());
  nodes_.push_back(n);
  bool prop = true;
  if (n.kind == NodeKind::kUntil || n.kind == NodeKind::kRelease) prop = false;
  if (n.left >= 0 && !propositional_[n.left]) prop = false;
  if (n.right >= 0 && !propositional_[n.right]) prop = false;
  propositional_.push_back(prop);
  index_.emplace(key, id);
  return id;
}

int Formula::True() { return Add({NodeKind::kTrue, -1, -1, {}}); }
int Formula::False() { return Add({NodeKind::kFalse, -1, -1, {}}); }
int Formula::Lit(Literal literal) { return Add({NodeKind::kLiteral, -1, -1, literal}); }

int Formula::And(int a, int b) {
  if (nodes_[a].kind == NodeKind::kFalse || nodes_[b].kind == NodeKind::kFalse) return False();
  if (nodes_[a].kind == NodeKind::kTrue) return b;
  if (nodes_[b].kind == NodeKind::kTrue) return a;
  if (a == b) return a;
  return Add({NodeKind::kAnd, a, b, {}});
}

int Formula::Or(int a, int b) {
  if (nodes_[a].kind == NodeKind::kTrue || nodes_[b].kind == NodeKind::kTrue) return True();
  if (nodes_[a].kind == NodeKind::kFalse) return b;
  if (nodes_[b].kind == NodeKind::kFalse) return a;
  if (a == b) return a;
  return Add({NodeKind::kOr, a, b, {}});
}

int Formula::Until(int a, int b, int lo, int hi) {
  // f U true = true, f U false = false: the constants are left in place otherwise, since
  // `true U f` (F) and `false R f` (G) are the shapes users read.
  if (lo == 0 && hi == kInfiniteBound) {
    if (nodes_[b].kind == NodeKind::kTrue || nodes_[b].kind == NodeKind::kFalse) return b;
    return Add({NodeKind::kUntil, a, b, {}});
  }
  // Timed (spec v1.2). Exact at every real position: no witness for `false`; `true` is its
  // own witness at j = 0; [0,0] asks g at the position itself. F[a,b] true with a > 0 stays:
  // without a loop it fails where k + a is past the end.
  if (nodes_[b].kind == NodeKind::kFalse) return b;
  if (lo == 0 && (hi == 0 || nodes_[b].kind == NodeKind::kTrue)) return b;
  FormulaNode n{NodeKind::kUntil, a, b, {}};
  n.lo = lo;
  n.hi = hi;
  return Add(n);
}

int Formula::Release(int a, int b, int lo, int hi) {
  if (lo == 0 && hi == kInfiniteBound) {
    if (nodes_[b].kind == NodeKind::kTrue || nodes_[b].kind == NodeKind::kFalse) return b;
    return Add({NodeKind::kRelease, a, b, {}});
  }
  // Timed: [0,0] asks g at the position itself; `true R[a,b] g` with a > 0 is released at
  // the position itself, before its window (and is g when a = 0).
  if (lo == 0 && hi == 0) return b;
  if (nodes_[a].kind == NodeKind::kTrue) return lo > 0 ? True() : b;
  FormulaNode n{NodeKind::kRelease, a, b, {}};
  n.lo = lo;
  n.hi = hi;
  return Add(n);
}

bool Formula::IsTimed() const {
  for (int i : Reachable())
    if (nodes_[i].timed()) return true;
  return false;
}

Formula Formula::Untimed() const {
  Formula out = *this;
  if (root_ >= 0) out.set_root(out.AddUntimedNodes());
  return out;
}

int Formula::ShareWindows(int node) {
  std::map<int, int> memo;
  std::function<int(int)> share = [&](int id) -> int {
    if (auto it = memo.find(id); it != memo.end()) return it->second;
    const FormulaNode n = nodes_[id];  // (a copy: nodes_ may grow)
    int out = id;
    switch (n.kind) {
      case NodeKind::kTrue:
      case NodeKind::kFalse:
      case NodeKind::kLiteral: break;
      case NodeKind::kOr: out = Or(share(n.left), share(n.right)); break;
      case NodeKind::kUntil: out = Until(share(n.left), share(n.right), n.lo, n.hi); break;
      case NodeKind::kRelease: out = Release(share(n.left), share(n.right), n.lo, n.hi); break;
      case NodeKind::kAnd: {
        // The conjunction's conjuncts (nested ands flattened), each with shared windows.
        std::vector<int> conj, todo{id};
        bool changed = false;
        while (!todo.empty()) {
          const int c = todo.back();
          todo.pop_back();
          if (nodes_[c].kind == NodeKind::kAnd) {
            todo.push_back(nodes_[c].right);
            todo.push_back(nodes_[c].left);
          } else {
            conj.push_back(share(c));
            changed = changed || conj.back() != c;
          }
        }
        // The windows: G[0,b] f, i.e. false R[0,b] f (b may be infinite).
        std::vector<std::pair<int, int>> windows;  // (b, f)
        auto is_window = [&](int c) {
          const FormulaNode& w = nodes_[c];
          return w.kind == NodeKind::kRelease && nodes_[w.left].kind == NodeKind::kFalse && w.lo == 0;
        };
        for (int c : conj)
          if (is_window(c)) windows.push_back({nodes_[c].hi, nodes_[c].right});
        for (int& c : conj) {
          const FormulaNode w = nodes_[c];
          if ((w.kind != NodeKind::kUntil && w.kind != NodeKind::kRelease) || w.hi == kInfiniteBound) continue;
          int f = True();
          for (const auto& [b, g] : windows)
            if (b >= w.hi && !(is_window(c) && g == w.right && b == w.hi)) f = And(f, g);
          if (nodes_[f].kind == NodeKind::kTrue) continue;
          changed = true;
          // Positions 0..b' of c lie in the windows, where f holds: conjoin it to both operands.
          c = w.kind == NodeKind::kUntil ? Until(And(w.left, f), And(w.right, f), w.lo, w.hi)
                                         : Release(And(w.left, f), And(w.right, f), w.lo, w.hi);
        }
        if (!changed) break;  // the node itself
        out = conj[0];
        for (std::size_t i = 1; i < conj.size(); ++i) out = And(out, conj[i]);
        break;
      }
    }
    memo[id] = out;
    return out;
  };
  return share(node);
}

int Formula::AddUntimedNodes() {
  if (root_ < 0) return root_;
  Formula& out = *this;
  // From the formula with shared windows (an equivalence), the nodes reachable from it.
  const int start = ShareWindows(root_);
  const std::vector<int> reach = Reachable(start);
  std::vector<int> to(nodes_.size(), -1);
  for (int i : reach) {
    const FormulaNode n = nodes_[i];  // (a copy: `out` may grow nodes_)
    const int l = n.left >= 0 ? to[n.left] : -1, r = n.right >= 0 ? to[n.right] : -1;
    const bool same = l == n.left && r == n.right;
    switch (n.kind) {
      case NodeKind::kTrue:
      case NodeKind::kFalse:
      case NodeKind::kLiteral: to[i] = i; break;
      case NodeKind::kAnd: to[i] = same ? i : out.And(l, r); break;
      case NodeKind::kOr: to[i] = same ? i : out.Or(l, r); break;
      case NodeKind::kUntil:  // f U[a,b] g -> f U g
        to[i] = same && !n.timed() ? i : out.Until(l, r);
        break;
      case NodeKind::kRelease:
        if (!n.timed()) to[i] = same ? i : out.Release(l, r);
        else if (n.lo == 0) to[i] = r;  // j = 0 is in the window: g holds at the position
        else to[i] = out.Until(out.True(), out.Or(l, r));  // f R[a,b] g -> F (f | g)
        break;
    }
  }
  return to[start];
}

std::vector<int> Formula::Reachable(int node) const {
  std::vector<char> seen(nodes_.size(), 0);
  if (node < 0) return {};
  seen[node] = 1;
  for (int i = node; i >= 0; --i) {  // children have smaller indices
    if (!seen[i]) continue;
    if (nodes_[i].left >= 0) seen[nodes_[i].left] = 1;
    if (nodes_[i].right >= 0) seen[nodes_[i].right] = 1;
  }
  std::vector<int> out;
  for (int i = 0; i <= node; ++i)
    if (seen[i]) out.push_back(i);
  return out;
}

std::vector<int> Formula::StateSubformulas() const {
  std::vector<int> reach = Reachable();
  std::set<int> out;
  if (root_ < 0) return {};
  if (propositional_[root_]) return {root_};
  for (int i : reach) {
    if (propositional_[i]) continue;
    const FormulaNode& n = nodes_[i];
    for (int c : {n.left, n.right})
      if (c >= 0 && propositional_[c]) out.insert(c);
  }
  return {out.begin(), out.end()};
}

bool Formula::Dnf(int node, int cap, std::vector<std::vector<Literal>>* out) const {
  const FormulaNode& nd = this->node(node);
  out->clear();
  switch (nd.kind) {
    case NodeKind::kTrue: out->push_back({}); return true;
    case NodeKind::kFalse: return true;
    case NodeKind::kLiteral: out->push_back({nd.literal}); return true;
    case NodeKind::kOr: {
      std::vector<std::vector<Literal>> a, b;
      if (!Dnf(nd.left, cap, &a) || !Dnf(nd.right, cap, &b)) return false;
      *out = std::move(a);
      for (auto& c : b)
        if (std::find(out->begin(), out->end(), c) == out->end()) out->push_back(std::move(c));
      return static_cast<int>(out->size()) <= cap;
    }
    case NodeKind::kAnd: {
      std::vector<std::vector<Literal>> a, b;
      if (!Dnf(nd.left, cap, &a) || !Dnf(nd.right, cap, &b)) return false;
      if (static_cast<long long>(a.size()) * static_cast<long long>(b.size()) > cap) return false;
      for (const auto& x : a)
        for (const auto& y : b) {
          std::vector<Literal> c = x;
          c.insert(c.end(), y.begin(), y.end());
          std::sort(c.begin(), c.end());
          c.erase(std::unique(c.begin(), c.end()), c.end());
          if (std::find(out->begin(), out->end(), c) == out->end()) out->push_back(std::move(c));
        }
      return true;
    }
    default: return false;  // U / R: not propositional
  }
}

bool Formula::IsContradictory(const std::vector<Literal>& term) {
  for (std::size_t i = 0; i + 1 < term.size(); ++i)
    if (term[i].atom == term[i + 1].atom) return true;  // sorted and unique: l and !l
  return false;
}

std::vector<Literal> Formula::LiteralsUnder(int node) const {
  std::set<Literal> lits;
  std::vector<int> stack{node};
  std::vector<char> seen(nodes_.size(), 0);
  while (!stack.empty()) {
    int i = stack.back();
    stack.pop_back();
    if (seen[i]) continue;
    seen[i] = 1;
    const FormulaNode& n = nodes_[i];
    if (n.kind == NodeKind::kLiteral) lits.insert(n.literal);
    if (n.left >= 0) stack.push_back(n.left);
    if (n.right >= 0) stack.push_back(n.right);
  }
  return {lits.begin(), lits.end()};
}

bool Formula::EvaluatePropositional(int node,
                                    const std::function<bool(const Literal&)>& literal) const {
  const FormulaNode& n = nodes_[node];
  switch (n.kind) {
    case NodeKind::kTrue: return true;
    case NodeKind::kFalse: return false;
    case NodeKind::kLiteral: return literal(n.literal);
    case NodeKind::kAnd:
      return EvaluatePropositional(n.left, literal) && EvaluatePropositional(n.right, literal);
    case NodeKind::kOr:
      return EvaluatePropositional(n.left, literal) || EvaluatePropositional(n.right, literal);
    default: return false;  // not propositional
  }
}

bool Formula::HoldsWithAllLiteralsFalse(int node) const {
  const FormulaNode& n = nodes_[node];
  switch (n.kind) {
    case NodeKind::kTrue: return true;
    case NodeKind::kFalse:
    case NodeKind::kLiteral: return false;
    case NodeKind::kAnd: return HoldsWithAllLiteralsFalse(n.left) && HoldsWithAllLiteralsFalse(n.right);
    case NodeKind::kOr: return HoldsWithAllLiteralsFalse(n.left) || HoldsWithAllLiteralsFalse(n.right);
    case NodeKind::kUntil:
    case NodeKind::kRelease:
      if (n.timed()) return false;  // the sink is past the end: no window there
      return HoldsWithAllLiteralsFalse(n.right);  // a constant sequence
  }
  return false;
}

namespace {
int Precedence(const std::vector<FormulaNode>& nodes, int id) {
  const NodeKind k = nodes[id].kind;
  // F f and G f print as prefix operators, which bind like the other unary operators.
  if (k == NodeKind::kUntil && nodes[nodes[id].left].kind == NodeKind::kTrue) return 4;
  if (k == NodeKind::kRelease && nodes[nodes[id].left].kind == NodeKind::kFalse) return 4;
  switch (k) {
    case NodeKind::kOr: return 1;
    case NodeKind::kAnd: return 2;
    case NodeKind::kUntil:
    case NodeKind::kRelease: return 3;
    default: return 4;
  }
}

std::string IntervalText(const FormulaNode& n) {
  if (!n.timed()) return "";
  return "[" + std::to_string(n.lo) + "," + (n.hi == kInfiniteBound ? std::string("inf") : std::to_string(n.hi)) + "]";
}
}  // namespace

std::string Formula::ToString(int node, const std::vector<std::string>& names,
                              const std::map<int, std::string>* aliases) const {
  if (aliases) {
    auto it = aliases->find(node);
    if (it != aliases->end()) return it->second;
  }
  const FormulaNode& n = nodes_[node];
  auto sub = [&](int child, int min_prec) {
    std::string s = ToString(child, names, aliases);
    const bool aliased = aliases && aliases->count(child);
    return !aliased && Precedence(nodes_, child) < min_prec ? "(" + s + ")" : s;
  };
  switch (n.kind) {
    case NodeKind::kTrue: return "true";
    case NodeKind::kFalse: return "false";
    case NodeKind::kLiteral: {
      std::string name = n.literal.atom >= 0 && n.literal.atom < (int)names.size()
                             ? names[n.literal.atom]
                             : std::string("a").append(std::to_string(n.literal.atom));
      return (n.literal.negated ? "!" : "") + name;
    }
    case NodeKind::kAnd: return sub(n.left, 2) + " & " + sub(n.right, 2);
    case NodeKind::kOr: return sub(n.left, 1) + " | " + sub(n.right, 1);
    case NodeKind::kUntil:
      if (nodes_[n.left].kind == NodeKind::kTrue) return "F" + IntervalText(n) + " " + sub(n.right, 4);
      return sub(n.left, 4) + " U" + IntervalText(n) + " " + sub(n.right, 3);
    case NodeKind::kRelease:
      if (nodes_[n.left].kind == NodeKind::kFalse) return "G" + IntervalText(n) + " " + sub(n.right, 4);
      return sub(n.left, 4) + " R" + IntervalText(n) + " " + sub(n.right, 3);
  }
  return "";
}

// ---------------------------------------------------------------------------------------------
// Parser: recursive descent over the contract's grammar into a small syntax tree, then a
// memoized translation to NNF that pushes `!` inward by the dualities. Both the recursion
// depth and the height of the tree are bounded, so deeply nested input cannot overflow the
// stack here or in later recursive passes.

namespace {

struct Token {
  enum Kind { kName, kLParen, kRParen, kNot, kAnd, kOr, kImplies, kLBracket, kRBracket, kComma, kNumber, kEnd } kind;
  std::string text;
  int column;  // 1-based
};

enum class Syn { kTrue, kFalse, kName, kNot, kAnd, kOr, kImplies, kUntil, kRelease, kF, kG };
struct SynNode {
  Syn kind;
  int a = -1, b = -1;
  int height = 1;
  std::string name;
  int column = 0;
  int lo = 0, hi = kInfiniteBound;  // kUntil, kRelease, kF, kG: the time bound
};

class Parser {
 public:
  Parser(const std::string& text,
         const std::function<int(const std::string&, bool, Formula&)>& pred, Formula* f,
         FormulaParseError* err)
      : text_(text), pred_(pred), f_(f), err_(err) {}

  bool Run() {
    if (!Lex()) return false;
    if (tokens_.size() == 1) {  // only the end token: no column to point at
      err_->column = 1;
      err_->message = "formula is empty";
      return false;
    }
    int node = ParseFormulaRule();
    if (node < 0) return false;
    if (Peek().kind != Token::kEnd) return Fail(Peek().column, "unexpected '" + Peek().text + "'");
    memo_.assign(syn_.size() * 2, -2);
    int root = ToNnf(node, false);
    if (root < 0) return false;
    f_->set_root(root);
    // The nodes of the untimed over-approximation are made here, unreachable from the root,
    // so that the discrete layer's cells (node indices) name nodes of this formula too.
    if (f_->IsTimed()) f_->AddUntimedNodes();
    return true;
  }

 private:
  bool Fail(int column, std::string msg) {
    if (err_->message.empty()) {
      err_->column = column;
      err_->message = std::move(msg) + " at column " + std::to_string(column);
    }
    return false;
  }

  bool Lex() {
    size_t i = 0;
    while (i < text_.size()) {
      unsigned char c = text_[i];
      int col = static_cast<int>(i) + 1;
      if (std::isspace(c)) { ++i; continue; }
      if (std::isalpha(c) || c == '_') {
        size_t j = i;
        while (j < text_.size() && (std::isalnum((unsigned char)text_[j]) || text_[j] == '_')) ++j;
        tokens_.push_back({Token::kName, text_.substr(i, j - i), col});
        i = j;
        continue;
      }
      switch (c) {
        case '(': tokens_.push_back({Token::kLParen, "(", col}); ++i; continue;
        case ')': tokens_.push_back({Token::kRParen, ")", col}); ++i; continue;
        case '!': tokens_.push_back({Token::kNot, "!", col}); ++i; continue;
        case '[': tokens_.push_back({Token::kLBracket, "[", col}); ++i; continue;
        case ']': tokens_.push_back({Token::kRBracket, "]", col}); ++i; continue;
        case ',': tokens_.push_back({Token::kComma, ",", col}); ++i; continue;
        case '&': tokens_.push_back({Token::kAnd, "&", col}); ++i; continue;
        case '|': tokens_.push_back({Token::kOr, "|", col}); ++i; continue;
        case '-':
          if (i + 1 < text_.size() && text_[i + 1] == '>') {
            tokens_.push_back({Token::kImplies, "->", col});
            i += 2;
            continue;
          }
          break;
        default: break;
      }
      // A number (only meaningful as a time bound): sign, digits, fraction, exponent, so that
      // the interval can say what is wrong with `-3`, `2.5` or `1e3`.
      if (std::isdigit(c) || c == '.' ||
          (c == '-' && i + 1 < text_.size() && (std::isdigit((unsigned char)text_[i + 1]) || text_[i + 1] == '.'))) {
        size_t j = i + 1;
        while (j < text_.size()) {
          const unsigned char d = text_[j];
          const bool exp_sign = (d == '+' || d == '-') && (text_[j - 1] == 'e' || text_[j - 1] == 'E');
          if (!(std::isalnum(d) || d == '.' || exp_sign)) break;
          ++j;
        }
        tokens_.push_back({Token::kNumber, text_.substr(i, j - i), col});
        i = j;
        continue;
      }
      std::string shown = c >= 0x80 ? "non-ASCII character"
                          : c < 0x20 || c == 0x7f ? "non-printable character"
                                                  : std::string("character '") + (char)c + "'";
      return Fail(col, "unexpected " + shown);
    }
    tokens_.push_back({Token::kEnd, "end of formula", static_cast<int>(text_.size()) + 1});
    return true;
  }

  const Token& Peek() const { return tokens_[pos_]; }
  static bool IsKeyword(const Token& t, const char* kw) {
    return t.kind == Token::kName && t.text == kw;
  }

  int Make(Syn kind, int a, int b, int column, std::string name = {}) {
    SynNode n{kind, a, b, 1, std::move(name), column};
    if (a >= 0) n.height = std::max(n.height, syn_[a].height + 1);
    if (b >= 0) n.height = std::max(n.height, syn_[b].height + 1);
    if (n.height > kMaxFormulaDepth) {
      Fail(column, "formula nested deeper than " + std::to_string(kMaxFormulaDepth) + " levels");
      return -1;
    }
    syn_.push_back(std::move(n));
    return static_cast<int>(syn_.size()) - 1;
  }

  // Guards the recursion depth of the descent itself. One level of parentheses costs three
  // frames (formula, binary, unary), so the bound allows kMaxFormulaDepth nested parentheses
  // (counted in ParseUnary, which names the offending one); operator nesting is bounded by
  // the tree height in Make, and this guard stops the descent before Make sees the height.
  static constexpr int kMaxRecursion = 3 * kMaxFormulaDepth + 3;
  struct DepthGuard {
    Parser* p;
    bool ok;
    explicit DepthGuard(Parser* parser) : p(parser), ok(++parser->depth_ <= kMaxRecursion) {
      if (!ok)
        p->Fail(p->Peek().column,
                "formula nested deeper than " + std::to_string(kMaxFormulaDepth) + " levels");
    }
    ~DepthGuard() { --p->depth_; }
  };

  // formula := or ('->' formula)?
  int ParseFormulaRule() {
    DepthGuard g(this);
    if (!g.ok) return -1;
    int lhs = ParseOr();
    if (lhs < 0) return -1;
    if (Peek().kind == Token::kImplies) {
      int col = Peek().column;
      ++pos_;
      int rhs = ParseFormulaRule();
      if (rhs < 0) return -1;
      return Make(Syn::kImplies, lhs, rhs, col);
    }
    return lhs;
  }

  int ParseOr() {
    int acc = ParseAnd();
    while (acc >= 0 && Peek().kind == Token::kOr) {
      int col = Peek().column;
      ++pos_;
      int rhs = ParseAnd();
      if (rhs < 0) return -1;
      acc = Make(Syn::kOr, acc, rhs, col);
    }
    return acc;
  }

  int ParseAnd() {
    int acc = ParseBinary();
    while (acc >= 0 && Peek().kind == Token::kAnd) {
      int col = Peek().column;
      ++pos_;
      int rhs = ParseBinary();
      if (rhs < 0) return -1;
      acc = Make(Syn::kAnd, acc, rhs, col);
    }
    return acc;
  }

  // binary := unary (('U' | 'R') interval? binary)?    right associative
  int ParseBinary() {
    DepthGuard g(this);
    if (!g.ok) return -1;
    int lhs = ParseUnary();
    if (lhs < 0) return -1;
    const Token& t = Peek();
    if (IsKeyword(t, "U") || IsKeyword(t, "R")) {
      Syn kind = t.text == "U" ? Syn::kUntil : Syn::kRelease;
      int col = t.column;
      ++pos_;
      int lo = 0, hi = kInfiniteBound;
      if (!ParseInterval(&lo, &hi)) return -1;
      int rhs = ParseBinary();
      if (rhs < 0) return -1;
      int id = Make(kind, lhs, rhs, col);
      if (id >= 0) syn_[id].lo = lo, syn_[id].hi = hi;
      return id;
    }
    return lhs;
  }

  // unary := ('!' | ('F' | 'G') interval?) unary | 'true' | 'false' | NAME | '(' formula ')'
  int ParseUnary() {
    DepthGuard g(this);
    if (!g.ok) return -1;
    const Token t = Peek();
    switch (t.kind) {
      case Token::kNot: {
        ++pos_;
        int inner = ParseUnary();
        return inner < 0 ? -1 : Make(Syn::kNot, inner, -1, t.column);
      }
      case Token::kLParen: {
        if (paren_depth_ >= kMaxFormulaDepth) {
          Fail(t.column, "formula nested deeper than " + std::to_string(kMaxFormulaDepth) + " levels");
          return -1;
        }
        ++pos_;
        ++paren_depth_;
        int inner = ParseFormulaRule();
        --paren_depth_;
        if (inner < 0) return -1;
        if (Peek().kind != Token::kRParen) {
          Fail(Peek().column, "expected ')' to close '(' at column " + std::to_string(t.column) +
                                  ", found " + Describe(Peek()));
          return -1;
        }
        ++pos_;
        return inner;
      }
      case Token::kName: break;
      case Token::kEnd: Fail(t.column, "unexpected end of formula"); return -1;
      default: Fail(t.column, "unexpected '" + t.text + "'"); return -1;
    }
    ++pos_;
    if (t.text == "F" || t.text == "G") {
      int lo = 0, hi = kInfiniteBound;
      if (!ParseInterval(&lo, &hi)) return -1;
      int inner = ParseUnary();
      if (inner < 0) return -1;
      int id = Make(t.text == "F" ? Syn::kF : Syn::kG, inner, -1, t.column);
      if (id >= 0) syn_[id].lo = lo, syn_[id].hi = hi;
      return id;
    }
    if (t.text == "X") {
      Fail(t.column, "'X' (next) is not allowed: PRTL formulas are stutter-invariant");
      return -1;
    }
    if (t.text == "U" || t.text == "R") {
      Fail(t.column, "'" + t.text + "' needs a left operand");
      return -1;
    }
    if (t.text == "true") return Make(Syn::kTrue, -1, -1, t.column);
    if (t.text == "false") return Make(Syn::kFalse, -1, -1, t.column);
    return Make(Syn::kName, -1, -1, t.column, t.text);
  }

  // interval := '[' INT ',' (INT | 'inf') ']'   (optional: absent, [0, inf]).
  bool ParseInterval(int* lo, int* hi) {
    if (Peek().kind != Token::kLBracket) return true;
    const int open = Peek().column;
    ++pos_;
    if (!ParseBound(false, lo)) return false;
    if (Peek().kind != Token::kComma)
      return Fail(Peek().column, "expected ',' in the time bound at column " + std::to_string(open) + ", found " +
                                     Describe(Peek()));
    ++pos_;
    const int upper_column = Peek().column;
    if (!ParseBound(true, hi)) return false;
    if (Peek().kind != Token::kRBracket)
      return Fail(Peek().column, "expected ']' to close the time bound '[' at column " + std::to_string(open) +
                                     ", found " + Describe(Peek()));
    ++pos_;
    if (*lo > *hi)
      return Fail(upper_column, "empty time bound [" + std::to_string(*lo) + "," + std::to_string(*hi) +
                                    "]: the lower bound is above the upper bound");
    return true;
  }

  // A bound: a non-negative integer up to kMaxTimeBound, or `inf` (upper bound only).
  bool ParseBound(bool upper, int* value) {
    const Token t = Peek();
    const std::string which = upper ? "upper" : "lower";
    if (upper && IsKeyword(t, "inf")) {
      ++pos_;
      *value = kInfiniteBound;
      return true;
    }
    if (t.kind != Token::kNumber)
      return Fail(t.column, "expected the " + which + " time bound (a non-negative integer" +
                                (upper ? std::string(" or 'inf'") : std::string()) + "), found " + Describe(t));
    const std::string& x = t.text;
    if (x[0] == '-') return Fail(t.column, "negative time bound '" + x + "'");
    for (char ch : x)
      if (!std::isdigit((unsigned char)ch)) return Fail(t.column, "time bound '" + x + "' is not an integer");
    const size_t first = x.find_first_not_of('0');
    const std::string digits = first == std::string::npos ? "0" : x.substr(first);
    if (digits.size() > 7 || std::stol(digits) > kMaxTimeBound)
      return Fail(t.column, "time bound " + x + " is above " + std::to_string(kMaxTimeBound) + " (10^6)");
    *value = static_cast<int>(std::stol(digits));
    ++pos_;
    return true;
  }

  static std::string Describe(const Token& t) {
    return t.kind == Token::kEnd ? "end of formula" : "'" + t.text + "'";
  }

  // NNF of syntax node `s` under polarity `neg` (memoized: linear in the tree).
  int ToNnf(int s, bool neg) {
    int& memo = memo_[2 * s + (neg ? 1 : 0)];
    if (memo != -2) return memo;
    const SynNode& n = syn_[s];
    int r = -1;
    auto both = [&](bool na, bool nb, int& x, int& y) {
      x = ToNnf(n.a, na);
      if (x < 0) return false;
      y = ToNnf(n.b, nb);
      return y >= 0;
    };
    int x = -1, y = -1;
    switch (n.kind) {
      case Syn::kTrue: r = neg ? f_->False() : f_->True(); break;
      case Syn::kFalse: r = neg ? f_->True() : f_->False(); break;
      case Syn::kName:
        r = pred_(n.name, neg, *f_);
        if (r < 0) Fail(n.column, "unknown predicate '" + n.name + "'");
        break;
      case Syn::kNot: r = ToNnf(n.a, !neg); break;
      case Syn::kAnd:
        if (both(neg, neg, x, y)) r = neg ? f_->Or(x, y) : f_->And(x, y);
        break;
      case Syn::kOr:
        if (both(neg, neg, x, y)) r = neg ? f_->And(x, y) : f_->Or(x, y);
        break;
      case Syn::kImplies:  // f -> g == !f | g;  !(f -> g) == f & !g
        if (both(!neg, neg, x, y)) r = neg ? f_->And(x, y) : f_->Or(x, y);
        break;
      case Syn::kUntil:  // !(f U[a,b] g) == !f R[a,b] !g
        if (both(neg, neg, x, y)) r = neg ? f_->Release(x, y, n.lo, n.hi) : f_->Until(x, y, n.lo, n.hi);
        break;
      case Syn::kRelease:
        if (both(neg, neg, x, y)) r = neg ? f_->Until(x, y, n.lo, n.hi) : f_->Release(x, y, n.lo, n.hi);
        break;
      case Syn::kF:  // !F[a,b] f == G[a,b] !f
        x = ToNnf(n.a, neg);
        if (x >= 0)
          r = neg ? f_->Release(f_->False(), x, n.lo, n.hi) : f_->Until(f_->True(), x, n.lo, n.hi);
        break;
      case Syn::kG:
        x = ToNnf(n.a, neg);
        if (x >= 0)
          r = neg ? f_->Until(f_->True(), x, n.lo, n.hi) : f_->Release(f_->False(), x, n.lo, n.hi);
        break;
    }
    memo_[2 * s + (neg ? 1 : 0)] = r;
    return r;
  }

  const std::string& text_;
  const std::function<int(const std::string&, bool, Formula&)>& pred_;
  Formula* f_;
  FormulaParseError* err_;
  std::vector<Token> tokens_;
  std::vector<SynNode> syn_;
  std::vector<int> memo_;
  size_t pos_ = 0;
  int depth_ = 0;
  int paren_depth_ = 0;  // open parentheses around the current position
};

}  // namespace

bool ParseFormula(const std::string& text,
                  const std::function<int(const std::string&, bool, Formula&)>& predicate_node,
                  Formula* formula, FormulaParseError* error) {
  *error = {};
  Parser p(text, predicate_node, formula, error);
  return p.Run();
}

}  // namespace idprtl
