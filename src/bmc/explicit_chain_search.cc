// The explicit first path for many state subformulas (explicit_first_path.h, FindExplicitChainPath;
// docs/discrete_layer.md, "Explicit first path").
//
// The label search of explicit_first_path.cc enumerates every label (2^n for n subformulas), so it
// stops at 12. Here the cells are only those a run can reach: the successors of a cell are found
// by a search over the bits (CellGeometry::Successors), so the work grows with the cells reached,
// not with the labels. The progression of the formula is the same, with two differences that keep
// a sequence linear in its length: obligations are simplified with implications between the U/R
// subformulas (in F(b1 & F(b2 & F b3)), having visited b1 leaves "F(b1 & ...) or F(b2 & ...)",
// and the first implies the second), and an obligation of more than chain_max_terms terms ends the
// search (a formula whose obligations grow, e.g. many eventualities in any order, is left to Z3).
// Loops come from a table of the cell graph's cycles, shortest first, each evaluated once on its
// own (which U/R subformulas hold at its start, repeated forever); a lasso closes where a term of
// the prefix's obligation holds there.

#include <algorithm>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <utility>

#include "bmc/chain_implication.h"
#include "bmc/explicit_cells.h"
#include "bmc/explicit_first_path.h"
#include "idprtl/ltl.h"

namespace idprtl::internal {
namespace {

using Set = std::vector<std::uint64_t>;  // a bit set over the U/R subformulas
using Obligation = std::vector<Set>;     // a monotone DNF: any term (a conjunction) suffices

bool Test(const Set& s, int b) { return (s[b >> 6] >> (b & 63) & 1) != 0; }
void Put(Set* s, int b) { (*s)[b >> 6] |= std::uint64_t{1} << (b & 63); }
void Clear(Set* s, int b) { (*s)[b >> 6] &= ~(std::uint64_t{1} << (b & 63)); }
bool SubsetOf(const Set& x, const Set& y) {
  for (size_t w = 0; w < x.size(); ++w)
    if (x[w] & ~y[w]) return false;
  return true;
}
std::vector<int> Members(const Set& s) {
  std::vector<int> out;
  for (size_t w = 0; w < s.size(); ++w)
    for (std::uint64_t v = s[w]; v; v &= v - 1) out.push_back(static_cast<int>(w * 64) + __builtin_ctzll(v));
  return out;
}
int Count(const Set& s) {
  int c = 0;
  for (std::uint64_t w : s) c += __builtin_popcountll(w);
  return c;
}

// The chain search's LP budget (ExplicitPathLimits::chain_max_lps and its n^2 scaling).
int ChainLpLimit(const ExplicitPathLimits& limits, long long n) {
  const long long scaled = std::max<long long>(limits.chain_min_lps, limits.chain_lps_per_square * n * n);
  return static_cast<int>(std::min<long long>(limits.chain_max_lps, scaled));
}

class ChainSearch {
 public:
  ChainSearch(const Problem& problem, const std::vector<int>& subformulas, const std::vector<char>& initial_bits,
              const ExplicitPathLimits& limits, ExplicitPathSearch* out)
      : problem_(problem),
        formula_(problem.formula),
        limits_(limits),
        out_(out),
        nodes_(NonConstantNodes(problem.formula, subformulas)),
        geometry_(problem, nodes_, limits, ChainLpLimit(limits, static_cast<long long>(nodes_.size())), out) {
    sf_index_.assign(formula_.size(), -1);
    for (size_t s = 0; s < subformulas.size(); ++s) {
      const NodeKind kind = formula_.node(subformulas[s]).kind;
      if (kind == NodeKind::kTrue || kind == NodeKind::kFalse) continue;
      sf_index_[subformulas[s]] = static_cast<int>(initial_.size());
      initial_.push_back(initial_bits[s]);
    }
    all_subformulas_ = subformulas;
    temporal_bit_.assign(formula_.size(), -1);
    for (int id : formula_.Reachable()) {
      const NodeKind kind = formula_.node(id).kind;
      if (kind != NodeKind::kUntil && kind != NodeKind::kRelease) continue;
      temporal_bit_[id] = static_cast<int>(temporal_.size());
      temporal_.push_back(id);
      temporal_sink_.push_back(formula_.HoldsWithAllLiteralsFalse(id));
    }
    words_ = std::max<size_t>(1, (temporal_.size() + 63) / 64);
  }

  bool Prepare() {
    if (!geometry_.Prepare()) {
      out_->outcome = "a disjunction with more than " + std::to_string(limits_.max_terms) +
                      " DNF terms in a state subformula";
      return false;
    }
    // implied_[a]: the U/R subformulas that temporal_[a] implies (itself included).
    implied_.assign(temporal_.size(), Set(words_, 0));
    for (size_t a = 0; a < temporal_.size(); ++a)
      for (size_t b = 0; b < temporal_.size(); ++b)
        if (implication_.Implies(temporal_[a], temporal_[b])) Put(&implied_[a], static_cast<int>(b));
    return true;
  }

  void Run(int max_bound) {
    std::vector<std::vector<int>> layers(1);
    states_.push_back({-1, ProgressRoot(), -1});
    layers[0].push_back(0);
    seen_[{-1, states_[0].obligation}] = 0;
    int last_layer = 0;  // the last non-empty layer
    for (int K = 0; K <= max_bound; ++K) {
      if (K > 0) {
        std::vector<int> next;
        if (K - 1 < static_cast<int>(layers.size()))
          for (int index : layers[K - 1]) Expand(index, K, &next);
        if (!next.empty()) last_layer = K;
        layers.push_back(std::move(next));
      }
      for (int index : layers[K])
        if (SinkHolds(states_[index].obligation)) return Found(index, {}, std::nullopt);
      // Lassos of K cells: a prefix ending in a state of layer L - 1, a loop of K - L cells.
      for (int L = K - 1; L >= 1; --L) {
        const int length = K - L;
        if (length > loop_cap_ || length > static_cast<int>(cells_.size())) continue;
        for (int index : layers[L - 1])
          if (CloseLoop(index, L, length)) return;
      }
      // Nothing new since last_layer, and every loop length that could still close is past
      // (loops are tried up to loop_cap_ cells and up to as many cells as were found).
      if (K > last_layer + std::min<long>(loop_cap_, static_cast<long>(cells_.size())) + 1) break;
    }
    out_->outcome = "no path up to bound " + std::to_string(max_bound) + " in the explicit search";
  }

 private:
  struct State {
    int cell;  // index into cells_, or -1 for the initial point
    Obligation obligation;
    int parent;
  };
  struct Cell {
    std::vector<char> bits;
    Eigen::VectorXd witness;
  };
  struct Cycle {
    std::vector<int> cells;
    Set holds;  // the U/R subformulas that hold at its first cell when it repeats forever
  };

  // ---- obligations ----

  // x implies y (as conjunctions): every bit of y is implied by a bit of x.
  bool TermImplies(const Set& x, const Set& y) const {
    Set closure(words_, 0);
    for (int b : Members(x))
      for (size_t w = 0; w < words_; ++w) closure[w] |= implied_[b][w];
    return SubsetOf(y, closure);
  }
  Obligation Normalize(Obligation f) const {
    for (Set& t : f) {  // a & b is a where a implies b
      const std::vector<int> bits = Members(t);
      for (int b : bits)
        for (int a : bits)
          if (a != b && Test(t, a) && Test(implied_[a], b)) {
            Clear(&t, b);
            break;
          }
    }
    std::sort(f.begin(), f.end(), [](const Set& x, const Set& y) {
      const int cx = Count(x), cy = Count(y);
      return cx != cy ? cx < cy : x < y;
    });
    f.erase(std::unique(f.begin(), f.end()), f.end());
    Obligation out;  // x | y is y where x implies y
    for (const Set& t : f) {
      bool absorbed = false;
      for (const Set& s : out) absorbed = absorbed || TermImplies(t, s);
      if (absorbed) continue;
      out.erase(std::remove_if(out.begin(), out.end(), [&](const Set& s) { return TermImplies(s, t); }), out.end());
      out.push_back(t);
    }
    std::sort(out.begin(), out.end());
    if (static_cast<int>(out.size()) > limits_.chain_max_terms)
      throw LimitReached{"an obligation of more than " + std::to_string(limits_.chain_max_terms) + " terms"};
    return out;
  }
  Obligation Or(const Obligation& x, const Obligation& y) const {
    Obligation f = x;
    f.insert(f.end(), y.begin(), y.end());
    return Normalize(std::move(f));
  }
  Obligation And(const Obligation& x, const Obligation& y) const {
    Obligation f;
    for (const Set& s : x)
      for (const Set& t : y) {
        Set u = s;
        for (size_t w = 0; w < words_; ++w) u[w] |= t[w];
        f.push_back(std::move(u));
      }
    return Normalize(std::move(f));
  }
  Obligation TrueObligation() const { return {Set(words_, 0)}; }

  bool Bit(int cell, int node) const {
    const std::vector<char>& bits = cell < 0 ? initial_ : cells_[cell].bits;
    return bits[sf_index_[node]] != 0;
  }
  // (`memo` is per cell.)
  Obligation Progress(int node, int cell, std::map<int, Obligation>* memo) {
    auto it = memo->find(node);
    if (it != memo->end()) return it->second;
    const FormulaNode& n = formula_.node(node);
    Obligation result;
    if (n.kind == NodeKind::kTrue) {
      result = TrueObligation();
    } else if (n.kind == NodeKind::kFalse) {
      result = {};
    } else if (sf_index_[node] >= 0) {
      result = Bit(cell, node) ? TrueObligation() : Obligation{};
    } else {
      // The propositional operand first: an And with a false one (a box not visited) or an
      // Or with a true one is decided without progressing the other, so progressing
      // F(b1 & F(b2 & ...)) over a cell outside b1 does not walk the whole chain.
      const bool swap = !formula_.IsPropositional(n.left) && formula_.IsPropositional(n.right);
      const int first = swap ? n.right : n.left, second = swap ? n.left : n.right;
      const Obligation a = Progress(first, cell, memo);
      const bool is_true = a.size() == 1 && Count(a[0]) == 0;
      Obligation self = {Set(words_, 0)};
      if (temporal_bit_[node] >= 0) Put(&self[0], temporal_bit_[node]);
      switch (n.kind) {
        case NodeKind::kAnd: result = a.empty() ? a : And(a, Progress(second, cell, memo)); break;
        case NodeKind::kOr: result = is_true ? a : Or(a, Progress(second, cell, memo)); break;
        case NodeKind::kUntil: {  // g | (f & self)
          const Obligation g = Progress(n.right, cell, memo);
          const bool g_true = g.size() == 1 && Count(g[0]) == 0;
          result = g_true ? g : Or(g, And(Progress(n.left, cell, memo), self));
          break;
        }
        case NodeKind::kRelease: {  // g & (f | self)
          const Obligation g = Progress(n.right, cell, memo);
          result = g.empty() ? g : And(g, Or(Progress(n.left, cell, memo), self));
          break;
        }
        default: break;
      }
    }
    memo->emplace(node, result);
    return result;
  }
  Obligation ProgressRoot() {
    std::map<int, Obligation> memo;
    return Progress(formula_.root(), -1, &memo);
  }
  Obligation ProgressObligation(const Obligation& f, int cell) {
    auto key = std::make_pair(f, cell);
    auto it = progress_memo_.find(key);
    if (it != progress_memo_.end()) return it->second;
    std::map<int, Obligation>& memo = node_progress_[cell];
    Obligation result;
    for (const Set& term : f) {
      Obligation t = TrueObligation();
      for (int b : Members(term)) t = And(t, Progress(temporal_[b], cell, &memo));
      result = Or(result, t);
    }
    progress_memo_.emplace(std::move(key), result);
    return result;
  }
  bool SinkHolds(const Obligation& f) const {
    for (const Set& term : f) {
      bool all = true;
      for (int b : Members(term)) all = all && temporal_sink_[b] != 0;
      if (all) return true;
    }
    return false;
  }

  // ---- cells ----

  const std::vector<int>& Successors(int from) {
    auto it = successors_.find(from);
    if (it != successors_.end()) return it->second;
    std::vector<int> next;
    for (auto& [bits, witness] : geometry_.Successors(from < 0 ? nullptr : &cells_[from].bits)) {
      auto found = cell_index_.find(bits);
      int index;
      if (found != cell_index_.end()) {
        index = found->second;
      } else {
        if (static_cast<int>(cells_.size()) >= limits_.chain_max_cells)
          throw LimitReached{"more than " + std::to_string(limits_.chain_max_cells) + " cells"};
        index = static_cast<int>(cells_.size());
        cell_index_.emplace(bits, index);
        cells_.push_back({std::move(bits), std::move(witness)});
      }
      next.push_back(index);
    }
    return successors_.emplace(from, std::move(next)).first->second;
  }
  bool HasEdge(int from, int to) {
    const std::vector<int>& next = Successors(from);
    return std::find(next.begin(), next.end(), to) != next.end();
  }

  // ---- the search ----

  void Expand(int index, int position, std::vector<int>* next) {
    const int cell = states_[index].cell;
    const Obligation obligation = states_[index].obligation;
    const std::vector<int> successors = Successors(cell);  // (a copy: cells_ may grow)
    for (int to : successors) {
      if (position >= 2 && to == cell) continue;  // destuttered
      Obligation f = ProgressObligation(obligation, to);
      if (f.empty()) continue;
      auto key = std::make_pair(to, f);
      if (seen_.count(key)) continue;
      if (static_cast<int>(states_.size()) >= limits_.chain_max_states)
        throw LimitReached{"more than " + std::to_string(limits_.chain_max_states) + " search states"};
      seen_[key] = static_cast<int>(states_.size());
      states_.push_back({to, std::move(f), index});
      next->push_back(static_cast<int>(states_.size()) - 1);
      out_->states = static_cast<int>(states_.size());
    }
  }

  // The cycles of `length` cells that start at `first`: consecutive cells differ, and so do
  // the last and the first (else the loop is shorter). When the budget of loop cells runs out,
  // loops of this length and longer are no longer tried (loop_cap_).
  const std::vector<Cycle>* Cycles(int first, int length) {
    auto key = std::make_pair(first, length);
    auto it = cycles_.find(key);
    if (it != cycles_.end()) return &it->second;
    std::vector<Cycle> found;
    std::vector<int> path{first};
    if (!CycleSearch(length, &path, &found)) {
      loop_cap_ = length - 1;
      return nullptr;
    }
    return &cycles_.emplace(key, std::move(found)).first->second;
  }
  bool CycleSearch(int length, std::vector<int>* path, std::vector<Cycle>* found) {
    if (++out_->cycle_nodes > limits_.chain_max_cycle_nodes) return false;
    const int last = path->back();
    if (static_cast<int>(path->size()) == length) {
      if (!HasEdge(last, path->front())) return true;
      if (length >= 2 && last == path->front()) return true;
      found->push_back({*path, Evaluate(*path)});
      return true;
    }
    const std::vector<int> successors = Successors(last);
    for (int to : successors) {
      if (to == last) continue;
      if (static_cast<int>(path->size()) == length - 1 && to == path->front()) continue;
      path->push_back(to);
      const bool ok = CycleSearch(length, path, found);
      path->pop_back();
      if (!ok) return false;
    }
    return true;
  }
  Set Evaluate(const std::vector<int>& loop) {
    ++out_->evaluations;
    const LassoEvaluation ev(formula_, static_cast<int>(loop.size()), 0, LeafLevel::kStateSubformulas,
                             [&](int node, int k) { return Bit(loop[k], node); });
    Set holds(words_, 0);
    for (size_t b = 0; b < temporal_.size(); ++b)
      if (ev.Holds(temporal_[b], 0)) Put(&holds, static_cast<int>(b));
    return holds;
  }

  // A loop of `length` cells after the prefix ending in state `index` (position L - 1).
  bool CloseLoop(int index, int L, int length) {
    const State& state = states_[index];
    const std::vector<int> successors = Successors(state.cell);
    for (int first : successors) {
      if (L >= 2 && first == state.cell) continue;
      const std::vector<Cycle>* cycles = Cycles(first, length);
      if (!cycles) return false;
      for (const Cycle& cycle : *cycles)
        for (const Set& term : states_[index].obligation)
          if (SubsetOf(term, cycle.holds) && LassoHolds(index, cycle.cells, L)) {
            Found(index, cycle.cells, L);
            return true;
          }
    }
    return false;
  }

  // The whole lasso with the LTL evaluator, once per lasso found (the progression says it
  // holds; this keeps an error in it from becoming a wrong path).
  bool LassoHolds(int index, const std::vector<int>& loop, int L) {
    std::vector<int> cells;
    for (int i = index; i >= 0; i = states_[i].parent) cells.push_back(states_[i].cell);
    std::reverse(cells.begin(), cells.end());
    cells.insert(cells.end(), loop.begin(), loop.end());
    return HoldsOnLasso(formula_, static_cast<int>(cells.size()), L, LeafLevel::kStateSubformulas,
                        [&](int node, int k) { return Bit(cells[k], node); });
  }

  void Found(int index, const std::vector<int>& loop, std::optional<int> loop_start) {
    std::vector<int> cells;
    for (int i = index; i >= 0; i = states_[i].parent) cells.push_back(states_[i].cell);
    std::reverse(cells.begin(), cells.end());
    cells.insert(cells.end(), loop.begin(), loop.end());
    ExplicitPath path;
    for (int c : cells) {
      path.witnesses.push_back(c < 0 ? Eigen::VectorXd(problem_.initial.mean) : cells_[c].witness);
      std::vector<int> label;
      for (int node : all_subformulas_) {
        const int j = sf_index_[node];
        if (j < 0 ? formula_.node(node).kind == NodeKind::kTrue : Bit(c, node)) label.push_back(node);
      }
      path.labels.push_back(std::move(label));
    }
    path.loop = loop_start;
    out_->path = std::move(path);
    out_->outcome = "path";
  }

  const Problem& problem_;
  const Formula& formula_;
  const ExplicitPathLimits& limits_;
  ExplicitPathSearch* out_;
  std::vector<int> nodes_;  // non-constant state subformulas; bit j of a label is nodes_[j]
  CellGeometry geometry_;
  std::vector<int> all_subformulas_;
  std::vector<int> sf_index_;
  std::vector<char> initial_;  // the initial belief's label
  std::vector<int> temporal_;  // U and R nodes; bit b of an obligation term is temporal_[b]
  std::vector<int> temporal_bit_;
  std::vector<char> temporal_sink_;
  size_t words_ = 1;
  std::vector<Set> implied_;
  SubformulaImplication implication_{formula_};
  std::vector<Cell> cells_;
  std::map<std::vector<char>, int> cell_index_;
  std::map<int, std::vector<int>> successors_;
  std::map<std::pair<int, int>, std::vector<Cycle>> cycles_;
  int loop_cap_ = 1 << 30;
  std::vector<State> states_;
  std::map<std::pair<int, Obligation>, int> seen_;
  std::map<std::pair<Obligation, int>, Obligation> progress_memo_;
  std::map<int, std::map<int, Obligation>> node_progress_;  // per cell, per node
};

}  // namespace

bool SubformulaImplication::Implies(int x, int y) {
  if (x == y) return true;
  const std::uint64_t key = static_cast<std::uint64_t>(x) << 32 | static_cast<std::uint32_t>(y);
  auto it = memo_.find(key);
  if (it != memo_.end()) return it->second;
  memo_[key] = false;  // (no cycles: children have smaller ids; a guard anyway)
  const bool result = Uncached(x, y);
  memo_[key] = result;
  return result;
}

bool SubformulaImplication::Uncached(int x, int y) {
  const FormulaNode& X = formula_.node(x);
  const FormulaNode& Y = formula_.node(y);
  if (Y.kind == NodeKind::kTrue || X.kind == NodeKind::kFalse) return true;
  // Two state subformulas (or parts of one): only by identity, above.
  if (formula_.IsPropositional(x) && formula_.IsPropositional(y)) return false;
  if (X.kind == NodeKind::kAnd && (Implies(X.left, y) || Implies(X.right, y))) return true;
  if (Y.kind == NodeKind::kAnd) return Implies(x, Y.left) && Implies(x, Y.right);
  if (X.kind == NodeKind::kOr) return Implies(X.left, y) && Implies(X.right, y);
  if (Y.kind == NodeKind::kOr && (Implies(x, Y.left) || Implies(x, Y.right))) return true;
  if (Y.kind == NodeKind::kUntil) {
    if (Implies(x, Y.right)) return true;  // g implies f U g
    // f U g implies f' U g' if f implies f' and g implies f' U g'.
    if (X.kind == NodeKind::kUntil && Implies(X.left, Y.left) && Implies(X.right, y)) return true;
  }
  if (Y.kind == NodeKind::kRelease) {
    if (Implies(x, Y.left) && Implies(x, Y.right)) return true;  // f' & g' implies f' R g'
    if (X.kind == NodeKind::kRelease && Implies(X.left, Y.left) && Implies(X.right, Y.right)) return true;
  }
  if (X.kind == NodeKind::kRelease && Implies(X.right, y)) return true;  // f R g implies g
  return false;
}

ExplicitPathSearch FindExplicitChainPath(const Problem& problem, const std::vector<int>& subformulas,
                                         const std::vector<char>& initial_bits, int max_bound,
                                         const ExplicitPathLimits& limits) {
  ExplicitPathSearch out;
  ChainSearch search(problem, subformulas, initial_bits, limits, &out);
  try {
    if (!search.Prepare()) return out;
    search.Run(max_bound);
  } catch (const LimitReached& limit) {
    out.path.reset();
    out.outcome = limit.what;
  }
  return out;
}

}  // namespace idprtl::internal
