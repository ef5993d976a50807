#include "trajopt/timed_unrolling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

namespace idprtl::internal {

namespace {

using Kind = PositionDag::Kind;
constexpr int kTrueId = 0, kFalseId = 1;

struct TooLarge {};

class Builder {
 public:
  explicit Builder(int max_nodes) : max_nodes_(max_nodes) {
    dag_.nodes.push_back({Kind::kTrue, {}, -1, {}});
    dag_.nodes.push_back({Kind::kFalse, {}, -1, {}});
  }
  int Leaf(const Literal& l, int position) {
    const auto key = std::make_pair(std::make_pair(l.atom, l.negated ? 1 : 0), position);
    auto it = leaves_.find(key);
    if (it != leaves_.end()) return it->second;
    const int id = Push({Kind::kLeaf, l, position, {}});
    leaves_.emplace(key, id);
    return id;
  }
  // n-ary AND / OR with the constants folded, duplicates dropped, single children passed
  // through, and identical nodes shared. Children of the same kind are not merged in: the
  // prefix chains of U / R windows share their nodes, so a window costs O(its length) nodes
  // and rows, where merged chains would cost O(length^2).
  int Combine(Kind kind, std::vector<int> kids) {
    const int unit = kind == Kind::kAnd ? kTrueId : kFalseId;
    const int zero = kind == Kind::kAnd ? kFalseId : kTrueId;
    std::vector<int> flat;
    for (int c : kids) {
      if (c == zero) return zero;
      if (c == unit) continue;
      flat.push_back(c);  // (not flattened: a window's chain is shared by its terms)
    }
    std::sort(flat.begin(), flat.end());
    flat.erase(std::unique(flat.begin(), flat.end()), flat.end());
    if (flat.empty()) return unit;
    if (flat.size() == 1) return flat[0];
    auto key = std::make_pair(kind == Kind::kAnd ? 0 : 1, flat);
    auto it = inner_.find(key);
    if (it != inner_.end()) return it->second;
    const int id = Push({kind, {}, -1, flat});
    inner_.emplace(std::move(key), id);
    return id;
  }
  int And(int a, int b) { return Combine(Kind::kAnd, {a, b}); }
  int Or(int a, int b) { return Combine(Kind::kOr, {a, b}); }
  PositionDag Take(int root) {
    dag_.root = root;
    return std::move(dag_);
  }

 private:
  int Push(PositionDag::Node n) {
    if (static_cast<int>(dag_.nodes.size()) >= max_nodes_) throw TooLarge{};
    dag_.nodes.push_back(std::move(n));
    return static_cast<int>(dag_.nodes.size()) - 1;
  }
  int max_nodes_;
  PositionDag dag_;
  std::map<std::pair<std::pair<int, int>, int>, int> leaves_;
  std::map<std::pair<int, std::vector<int>>, int> inner_;
};

}  // namespace

bool PositionDag::Holds(const std::function<bool(const Literal&, int)>& leaf) const {
  std::vector<char> v(nodes.size(), 0);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Node& n = nodes[i];
    switch (n.kind) {
      case Kind::kTrue: v[i] = 1; break;
      case Kind::kFalse: v[i] = 0; break;
      case Kind::kLeaf: v[i] = leaf(n.literal, n.position) ? 1 : 0; break;
      case Kind::kAnd:
        v[i] = 1;
        for (int c : n.children) v[i] = v[i] && v[c];
        break;
      case Kind::kOr:
        v[i] = 0;
        for (int c : n.children) v[i] = v[i] || v[c];
        break;
    }
  }
  return root >= 0 && v[root];
}

int PositionDag::Leaves() const {
  return static_cast<int>(std::count_if(nodes.begin(), nodes.end(), [](const Node& n) { return n.kind == Kind::kLeaf; }));
}

std::optional<PositionDag> UnrollOverPositions(const Formula& formula, int length, std::optional<int> loop,
                                               int max_nodes) {
  if (length <= 0) throw std::invalid_argument("UnrollOverPositions: empty sequence");
  if (loop && (*loop < 0 || *loop >= length)) throw std::invalid_argument("UnrollOverPositions: loop start out of range");
  Builder b(max_nodes);
  const int P = loop ? length - *loop : 0;  // loop length
  // rows[node][k]: the DAG node of `node` at position k (0..length-1) and at the sink (length).
  std::vector<std::vector<int>> rows(formula.size());
  // Unrolled index t (the t-th successor of position 0 of the run... here of k: k + j) to a
  // position, or -1 past the end of a run without loop.
  auto pos = [&](long long t) -> int {
    if (t < length) return static_cast<int>(t);
    if (!loop) return -1;
    return static_cast<int>(*loop + (t - *loop) % P);
  };
  auto at = [&](const std::vector<int>& row, long long t) {
    const int p = pos(t);
    return p < 0 ? kFalseId : row[p];
  };
  // Distinct positions reachable from k (k included).
  auto reachable = [&](int k) { return loop ? (k >= *loop ? P : length - k) : length - k; };
  try {
    for (int id : formula.Reachable()) {
      const FormulaNode& n = formula.node(id);
      std::vector<int>& row = rows[id];
      row.assign(length + 1, kFalseId);
      const int sink = formula.HoldsWithAllLiteralsFalse(id) ? kTrueId : kFalseId;
      switch (n.kind) {
        case NodeKind::kTrue: std::fill(row.begin(), row.end(), kTrueId); break;
        case NodeKind::kFalse: break;
        case NodeKind::kLiteral:
          for (int k = 0; k < length; ++k) row[k] = b.Leaf(n.literal, k);
          break;
        case NodeKind::kAnd:
        case NodeKind::kOr:
          for (int k = 0; k <= length; ++k)
            row[k] = n.kind == NodeKind::kAnd ? b.And(rows[n.left][k], rows[n.right][k])
                                              : b.Or(rows[n.left][k], rows[n.right][k]);
          break;
        case NodeKind::kUntil:
        case NodeKind::kRelease: {
          const bool until = n.kind == NodeKind::kUntil;
          const std::vector<int>& f = rows[n.left];
          const std::vector<int>& g = rows[n.right];
          if (!n.timed()) {
            // f U g = g | (f & X(f U g));  f R g = g & (f | X(f R g)): ltl.cc's sweeps.
            auto update = [&](int k, int next) {
              return until ? b.Or(g[k], b.And(f[k], next)) : b.And(g[k], b.Or(f[k], next));
            };
            row[length] = sink;
            if (!loop) {
              for (int k = length - 1; k >= 0; --k) row[k] = update(k, row[k + 1]);
            } else {
              int carry = until ? kFalseId : kTrueId;
              for (int sweep = 0; sweep < 2; ++sweep) {
                for (int k = length - 1; k >= *loop; --k) {
                  row[k] = update(k, carry);
                  carry = row[k];
                }
                carry = row[*loop];
              }
              for (int k = *loop - 1; k >= 0; --k) row[k] = update(k, row[k + 1]);
            }
            break;
          }
          // Timed (ltl.cc, EvaluateTimed):
          //   f U[a,b] g at k = OR_{a<=j<=b} (g at k+j & AND_{i<j} f at k+i);
          //   f R[a,b] g at k = OR_{i<a} f at k+i | AND_{a<=j<=b} (g at k+j | OR_{i<j} f at k+i).
          // With a loop, terms past j = a + length repeat a position of an earlier term with
          // a longer chain (U: stronger, R: weaker), so they are implied and left out; without
          // one, U's witness must lie within the plan, and R's conditions past the end are all
          // that of the first position past it.
          const long long a = n.lo;
          const long long hi = n.hi == kInfiniteBound ? std::numeric_limits<long long>::max() / 4 : n.hi;
          for (int k = 0; k < length; ++k) {
            const int reach = reachable(k);
            std::vector<char> seen(length, 0);
            int seen_count = 0;
            int chain = until ? kTrueId : kFalseId;  // AND (U) / OR (R) of f over i < j
            long long next_i = 0;                    // chain holds i < next_i
            auto extend = [&](long long upto) {      // chain over i < upto
              for (; next_i < upto && seen_count < reach; ++next_i) {
                const int p = pos(k + next_i);
                if (p < 0) {  // past the end: f false there
                  if (until) chain = kFalseId;
                  next_i = upto;
                  break;
                }
                if (seen[p]) continue;
                seen[p] = 1;
                ++seen_count;
                chain = until ? b.And(chain, f[p]) : b.Or(chain, f[p]);
              }
              next_i = std::max(next_i, upto);
            };
            extend(a);
            std::vector<int> terms;
            if (until) {
              const long long jmax = loop ? std::min(hi, a + length) : std::min<long long>(hi, length - 1 - k);
              for (long long j = a; j <= jmax; ++j) {
                extend(j);
                terms.push_back(b.And(at(g, k + j), chain));
              }
              row[k] = b.Combine(Kind::kOr, std::move(terms));
            } else {
              const int early = chain;  // OR_{i<a} f
              const long long jmax =
                  loop ? std::min(hi, a + length) : std::min(hi, std::max<long long>(a, length - k));
              for (long long j = a; j <= jmax; ++j) {
                extend(j);
                terms.push_back(b.Or(at(g, k + j), chain));
              }
              row[k] = b.Or(early, b.Combine(Kind::kAnd, std::move(terms)));
            }
          }
          row[length] = kFalseId;  // a timed node at the sink
          break;
        }
      }
    }
  } catch (const TooLarge&) {
    return std::nullopt;
  }
  return b.Take(rows[formula.root()][0]);
}

std::optional<long long> FormulaHorizon(const Formula& formula) {
  std::vector<long long> h(formula.size(), 0);
  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    switch (n.kind) {
      case NodeKind::kTrue:
      case NodeKind::kFalse:
      case NodeKind::kLiteral: h[id] = 0; break;
      case NodeKind::kAnd:
      case NodeKind::kOr: h[id] = std::max(h[n.left], h[n.right]); break;
      case NodeKind::kUntil:
      case NodeKind::kRelease:
        if (n.hi == kInfiniteBound) return std::nullopt;
        h[id] = std::max<long long>(n.hi + h[n.right], n.hi > 0 ? n.hi - 1 + h[n.left] : 0);
        break;
    }
  }
  return h[formula.root()];
}

long long FormulaMinPositions(const Formula& formula) {
  std::vector<long long> need(formula.size(), 0);
  auto plus = [](long long a, long long b) { return std::min(kNeverHolds, a + b); };
  for (int id : formula.Reachable()) {
    const FormulaNode& n = formula.node(id);
    switch (n.kind) {
      case NodeKind::kTrue: need[id] = 0; break;
      case NodeKind::kFalse: need[id] = kNeverHolds; break;
      case NodeKind::kLiteral: need[id] = 1; break;
      case NodeKind::kAnd: need[id] = std::max(need[n.left], need[n.right]); break;
      case NodeKind::kOr: need[id] = std::min(need[n.left], need[n.right]); break;
      case NodeKind::kUntil:
        // A witness j >= lo has the right operand at j (and the left one before it, if lo > 0).
        need[id] = std::max(plus(n.lo, need[n.right]), n.lo > 0 ? need[n.left] : 0LL);
        break;
      case NodeKind::kRelease: {
        const bool always = formula.node(n.left).kind == NodeKind::kFalse;
        if (always) {  // every j in [lo, hi] has the right operand (hi infinite: never finite)
          need[id] = n.hi == kInfiniteBound ? kNeverHolds : plus(n.hi, need[n.right]);
        } else if (n.lo == 0) {
          need[id] = need[n.right];  // j = 0 has it: no i < 0 releases it
        } else {  // released at some i < lo (the left operand there), or the right at lo
          need[id] = std::min(need[n.left], plus(n.lo, need[n.right]));
        }
        break;
      }
    }
  }
  return need[formula.root()];
}

bool EncodePositionDag(const PositionDag& dag, const std::function<LiteralRow(const Literal&, int)>& row_of,
                       SparseLp* lp, std::vector<int>* binaries, std::vector<int>* columns, double tighten) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  columns->assign(dag.nodes.size(), -1);
  if (dag.root == kTrueId) return true;
  if (dag.root == kFalseId) {
    lp->AddRow(-kInf, -1.0);  // 0 <= -1: no point
    return true;
  }
  const int N = static_cast<int>(dag.nodes.size());
  // Nodes below the root, and which of them need a column of their own: a conjunction of
  // leaves (a box at a position) is one binary enforcing all its rows (fewer binaries, no
  // symmetric choices among its literals); a leaf gets a column only where a node other than
  // such a conjunction refers to it.
  std::vector<char> used(N, 0), group(N, 0), own(N, 0);
  used[dag.root] = 1;
  for (int i = dag.root; i >= 0; --i)
    if (used[i])
      for (int c : dag.nodes[i].children) used[c] = 1;
  for (int i = 0; i < N; ++i) group[i] = used[i] && dag.IsBox(i);
  own[dag.root] = 1;
  for (int i = 0; i < N; ++i)
    if (used[i] && !group[i])
      for (int c : dag.nodes[i].children) own[c] = 1;
  auto new_column = [&](double lower) {
    const int z = lp->cols();
    lp->objective.conservativeResize(z + 1);
    lp->col_lower.conservativeResize(z + 1);
    lp->col_upper.conservativeResize(z + 1);
    lp->objective(z) = 0.0;
    lp->col_lower(z) = lower;
    lp->col_upper(z) = 1.0;
    return z;
  };
  // sum vals x + M z <= rhs + M: the literal's row when z = 1, slack when z = 0.
  auto enforce = [&](const PositionDag::Node& leaf, int z) {
    const LiteralRow r = row_of(leaf.literal, leaf.position);
    double big = 0.0;  // the largest left side over the column bounds
    for (std::size_t c = 0; c < r.cols.size(); ++c) {
      const double v = r.vals[c];
      big += std::max(v * lp->col_lower(r.cols[c]), v * lp->col_upper(r.cols[c]));
    }
    if (!std::isfinite(big)) return false;
    const double M0 = std::max(0.0, big - r.rhs), t = tighten * (1.0 + M0), M = M0 + t;
    const int row = lp->AddRow(-kInf, r.rhs + M - t);
    for (std::size_t c = 0; c < r.cols.size(); ++c) lp->Add(row, r.cols[c], r.vals[c]);
    lp->Add(row, z, M);
    return true;
  };
  for (int i = 0; i < N; ++i) {
    const PositionDag::Node& n = dag.nodes[i];
    if (!used[i] || n.kind == Kind::kTrue || n.kind == Kind::kFalse) continue;
    if (n.kind == Kind::kLeaf && !own[i]) continue;  // only inside conjunctions of leaves
    const int z = new_column(i == dag.root ? 1.0 : 0.0);
    (*columns)[i] = z;
    if (n.kind == Kind::kLeaf) {
      binaries->push_back(z);
      if (!enforce(n, z)) return false;
    } else if (group[i]) {
      binaries->push_back(z);
      for (int c : n.children)
        if (!enforce(dag.nodes[c], z)) return false;
    } else if (n.kind == Kind::kAnd) {
      for (int c : n.children) {  // z <= z_c (children are never constants: folded)
        const int row = lp->AddRow(-kInf, 0.0);
        lp->Add(row, z, 1.0);
        lp->Add(row, (*columns)[c], -1.0);
      }
    } else {  // kOr: z <= sum z_c
      const int row = lp->AddRow(-kInf, 0.0);
      lp->Add(row, z, 1.0);
      for (int c : n.children) lp->Add(row, (*columns)[c], -1.0);
    }
  }
  return true;
}

std::vector<std::pair<Literal, int>> EnforcedLeaves(const PositionDag& dag, const std::vector<int>& columns,
                                                     const Eigen::VectorXd& x) {
  std::vector<std::pair<Literal, int>> out;
  for (std::size_t i = 0; i < dag.nodes.size(); ++i) {
    const PositionDag::Node& n = dag.nodes[i];
    if (columns[i] < 0 || !(x(columns[i]) > 0.5)) continue;
    if (n.kind == Kind::kLeaf) {
      out.push_back({n.literal, n.position});
    } else if (dag.IsBox(static_cast<int>(i))) {
      for (int c : n.children) out.push_back({dag.nodes[c].literal, dag.nodes[c].position});
    }
  }
  return out;
}

}  // namespace idprtl::internal
