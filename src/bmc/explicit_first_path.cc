// Explicit-state first path of the discrete layer; see explicit_first_path.h.

#include "bmc/explicit_first_path.h"

#include "bmc/explicit_cells.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <utility>

#include "common/lp.h"
#include "idprtl/belief.h"
#include "idprtl/ltl.h"

namespace idprtl::internal {
namespace {

// The minimal monotone DNF of a positive Boolean function of the U/R subformulas: each term a
// set of them (bits), no term a superset of another. {} is false, {0} is true.
using Obligation = std::vector<std::uint64_t>;

Obligation Normalize(Obligation f) {
  std::sort(f.begin(), f.end(), [](std::uint64_t x, std::uint64_t y) {
    const int px = __builtin_popcountll(x), py = __builtin_popcountll(y);
    return px != py ? px < py : x < y;
  });
  f.erase(std::unique(f.begin(), f.end()), f.end());
  Obligation out;
  for (std::uint64_t t : f) {
    bool absorbed = false;
    for (std::uint64_t s : out) absorbed = absorbed || (s & t) == s;
    if (!absorbed) out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}
Obligation Or(const Obligation& x, const Obligation& y) {
  Obligation f = x;
  f.insert(f.end(), y.begin(), y.end());
  return Normalize(std::move(f));
}
// Obligations stay small for the formulas people write; a conjunction of many disjunctive
// eventualities could multiply out, so their size is a limit too.
constexpr std::size_t kMaxObligationTerms = 1024;

Obligation And(const Obligation& x, const Obligation& y) {
  if (x.size() * y.size() > kMaxObligationTerms)
    throw LimitReached{"an obligation of more than " + std::to_string(kMaxObligationTerms) +
                       " terms"};
  Obligation f;
  for (std::uint64_t s : x)
    for (std::uint64_t t : y) f.push_back(s | t);
  return Normalize(std::move(f));
}

class Search {
 public:
  Search(const Problem& problem, const std::vector<int>& subformulas,
         const std::vector<char>& initial_bits, const ExplicitPathLimits& limits,
         ExplicitPathSearch* out)
      : problem_(problem), formula_(problem.formula), limits_(limits), out_(out),
        geometry_(problem, NonConstantNodes(problem.formula, subformulas), limits, limits.max_lps, out) {
    const int size = formula_.size();
    sf_index_.assign(size, -1);
    for (size_t s = 0; s < subformulas.size(); ++s) {
      const NodeKind kind = formula_.node(subformulas[s]).kind;
      if (kind == NodeKind::kTrue || kind == NodeKind::kFalse) continue;  // constants: no bit
      sf_index_[subformulas[s]] = static_cast<int>(nodes_.size());
      nodes_.push_back(subformulas[s]);
      if (initial_bits[s] && nodes_.size() <= 64) initial_mask_ |= std::uint64_t{1} << (nodes_.size() - 1);
    }
    all_subformulas_ = subformulas;
    temporal_bit_.assign(size, -1);
    for (int id : formula_.Reachable()) {
      const NodeKind kind = formula_.node(id).kind;
      if (kind != NodeKind::kUntil && kind != NodeKind::kRelease) continue;
      temporal_bit_[id] = static_cast<int>(temporal_.size());
      temporal_.push_back(id);
      temporal_sink_.push_back(formula_.HoldsWithAllLiteralsFalse(id));
    }
  }

  // Returns false (with out_->outcome set) when the problem is outside the limits.
  bool Prepare() {
    if (static_cast<int>(nodes_.size()) > limits_.max_subformulas)
      return Fail("more than " + std::to_string(limits_.max_subformulas) + " state subformulas");
    if (static_cast<int>(temporal_.size()) > std::min(limits_.max_temporal, 63))
      return Fail("more than " + std::to_string(limits_.max_temporal) + " U/R subformulas");
    if (!geometry_.Prepare())
      return Fail("a disjunction with more than " + std::to_string(limits_.max_terms) +
                  " DNF terms in a state subformula");
    admissible_zero_ = geometry_.admissible_zero();
    return true;
  }

  void Run(int max_bound) {
    // Layer 0: the initial state (cell index -1) with the formula progressed over its label.
    std::vector<std::vector<int>> layers(1);
    states_.push_back({-1, ProgressRoot(initial_mask_), -1});
    layers[0].push_back(0);
    seen_[{-1, states_[0].obligation}] = 0;
    for (int K = 0; K <= max_bound; ++K) {
      // Finite paths of K + 1 cells end in a state of layer K.
      if (K > 0) {
        std::vector<int> next;
        for (int index : layers[K - 1]) Expand(index, K, &next);
        layers.push_back(std::move(next));
      }
      for (int index : layers[K])
        if (SinkHolds(states_[index].obligation)) return Found(index, {}, std::nullopt);
      // Lassos of K cells: prefix c_0..c_{L-1} (a state of layer L-1), loop c_L..c_{K-1}.
      // Short loops first: they are cheap to enumerate and the usual answer (F G, a self loop).
      for (int L = K - 1; L >= 1; --L)
        for (int index : layers[L - 1])
          if (CloseLoops(index, L, K)) return;
    }
    out_->outcome = "no path up to bound " + std::to_string(max_bound) + " in the explicit search";
  }

 private:
  struct State {
    int cell;  // index into cells_, or -1 for the initial point
    Obligation obligation;  // what the rest of the run must satisfy after this cell
    int parent;
  };
  struct Cell {
    std::uint64_t mask = 0;
    Eigen::VectorXd witness;  // a mean with this label
  };

  bool Fail(const std::string& why) {
    out_->outcome = why;
    return false;
  }

  // ---- cells and transitions, computed on demand ----

  // Index of the realizable cell with this mask, or -1 if R(mask) is empty.
  int CellOf(std::uint64_t mask) {
    auto it = cell_index_.find(mask);
    if (it != cell_index_.end()) return it->second;
    const std::optional<Eigen::VectorXd> witness = geometry_.CellWitness(Bits(mask));
    const int index = witness ? AddCell(mask, *witness) : -1;
    cell_index_[mask] = index;
    return index;
  }
  std::vector<char> Bits(std::uint64_t mask) const {
    std::vector<char> bits(nodes_.size());
    for (size_t j = 0; j < nodes_.size(); ++j) bits[j] = (mask >> j & 1) != 0;
    return bits;
  }
  std::optional<std::uint64_t> LabelAt(const Eigen::VectorXd& x) const {
    const std::optional<std::vector<char>> bits = geometry_.LabelAt(x);
    if (!bits) return std::nullopt;
    std::uint64_t mask = 0;
    for (size_t j = 0; j < bits->size(); ++j)
      if ((*bits)[j]) mask |= std::uint64_t{1} << j;
    return mask;
  }
  int AddCell(std::uint64_t mask, const Eigen::VectorXd& witness) {
    cells_.push_back({mask, witness});
    const int index = static_cast<int>(cells_.size()) - 1;
    cell_index_[mask] = index;
    return index;
  }

  // The successor labels seen by sampling: from the cell's witness (or the initial mean) with
  // u = 0, when admissible. Cheap, and often enough for the first steps of a path.
  void Sample(int from) {
    if (!sampled_.emplace(from).second || !admissible_zero_) return;
    const Eigen::VectorXd z = from < 0 ? Eigen::VectorXd(problem_.initial.mean) : cells_[from].witness;
    const Eigen::VectorXd y = problem_.system.A * z;
    const std::optional<std::uint64_t> mask = LabelAt(y);
    if (!mask) return;
    auto it = cell_index_.find(*mask);
    const int to = it != cell_index_.end() && it->second >= 0 ? it->second : AddCell(*mask, y);
    edges_[{from, to}] = true;
  }

  bool Edge(int from, int to) {
    Sample(from);
    auto it = edges_.find({from, to});
    if (it != edges_.end()) return it->second;
    const std::vector<char> from_bits = from < 0 ? std::vector<char>() : Bits(cells_[from].mask);
    const bool exists = geometry_.EdgeExists(from < 0 ? nullptr : &from_bits, Bits(cells_[to].mask));
    edges_[{from, to}] = exists;
    return exists;
  }

  // ---- the formula: progression of obligations over cell labels ----

  Obligation Progress(int node, std::uint64_t mask, std::map<int, Obligation>* memo) {
    auto it = memo->find(node);
    if (it != memo->end()) return it->second;
    const FormulaNode& n = formula_.node(node);
    Obligation result;
    if (n.kind == NodeKind::kTrue) {
      result = {0};
    } else if (n.kind == NodeKind::kFalse) {
      result = {};
    } else if (sf_index_[node] >= 0) {
      result = (mask >> sf_index_[node] & 1) ? Obligation{0} : Obligation{};
    } else {
      const Obligation l = Progress(n.left, mask, memo), r = Progress(n.right, mask, memo);
      auto self = [&]() { return Obligation{std::uint64_t{1} << temporal_bit_[node]}; };
      switch (n.kind) {
        case NodeKind::kAnd: result = And(l, r); break;
        case NodeKind::kOr: result = Or(l, r); break;
        case NodeKind::kUntil: result = Or(r, And(l, self())); break;
        case NodeKind::kRelease: result = And(r, Or(l, self())); break;
        default: break;  // a propositional node that is not a state subformula: unreachable
      }
    }
    memo->emplace(node, result);
    return result;
  }
  Obligation ProgressRoot(std::uint64_t mask) {
    std::map<int, Obligation> memo;
    return Progress(formula_.root(), mask, &memo);
  }
  // The obligation f, due from the next cell on, progressed over a cell with this mask.
  Obligation ProgressObligation(const Obligation& f, std::uint64_t mask) {
    auto key = std::make_pair(f, mask);
    auto it = progress_memo_.find(key);
    if (it != progress_memo_.end()) return it->second;
    std::map<int, Obligation> memo;
    Obligation result;
    for (std::uint64_t term : f) {
      Obligation t{0};
      for (size_t b = 0; b < temporal_.size(); ++b)
        if (term >> b & 1) t = And(t, Progress(temporal_[b], mask, &memo));
      result = Or(result, t);
    }
    progress_memo_.emplace(std::move(key), result);
    return result;
  }
  bool SinkHolds(const Obligation& f) const {
    for (std::uint64_t term : f) {
      bool all = true;
      for (size_t b = 0; b < temporal_.size() && all; ++b)
        if (term >> b & 1) all = temporal_sink_[b] != 0;
      if (all) return true;
    }
    return false;
  }

  // ---- the search ----

  // The candidate next masks: every label (cells are found lazily).
  std::uint64_t MaskCount() const { return std::uint64_t{1} << nodes_.size(); }

  void Expand(int index, int position, std::vector<int>* next) {
    const State state = states_[index];
    for (std::uint64_t mask = 0; mask < MaskCount(); ++mask) {
      if (position >= 2 && cells_[state.cell].mask == mask) continue;  // destuttered
      Obligation f = ProgressObligation(state.obligation, mask);
      if (f.empty()) continue;  // no continuation satisfies the formula
      const int to = CellOf(mask);
      if (to < 0 || !Edge(state.cell, to)) continue;
      auto key = std::make_pair(to, f);
      if (seen_.count(key)) continue;
      if (static_cast<int>(states_.size()) >= limits_.max_states)
        throw LimitReached{"more than " + std::to_string(limits_.max_states) + " search states"};
      seen_[key] = static_cast<int>(states_.size());
      states_.push_back({to, std::move(f), index});
      next->push_back(static_cast<int>(states_.size()) - 1);
      out_->states = static_cast<int>(states_.size());
    }
  }

  // Loops are searched over successor lists when there are at most this many labels; with
  // more, computing every transition out of a cell costs more than it saves.
  static constexpr std::uint64_t kSuccessorListMasks = 64;

  // Every realizable cell, in mask order (computed once).
  const std::vector<int>& AllCells() {
    if (!all_cells_) {
      all_cells_.emplace();
      for (std::uint64_t mask = 0; mask < MaskCount(); ++mask)
        if (const int c = CellOf(mask); c >= 0) all_cells_->push_back(c);
      std::sort(all_cells_->begin(), all_cells_->end(),
                [&](int x, int y) { return cells_[x].mask < cells_[y].mask; });
    }
    return *all_cells_;
  }
  // The cells reachable in one step from `from` (-1: the initial mean), in mask order. Loops
  // are searched over these, so a loop cell costs one successor, not one try per label.
  const std::vector<int>& Successors(int from) {
    auto it = successors_.find(from);
    if (it != successors_.end()) return it->second;
    std::vector<int> next;
    for (int to : AllCells())
      if (Edge(from, to)) next.push_back(to);
    return successors_.emplace(from, std::move(next)).first->second;
  }

  // Loops c_L..c_{K-1} after the prefix ending in state `index` (position L - 1).
  bool CloseLoops(int index, int L, int K) {
    std::vector<int> loop;
    return ExtendLoop(index, L, K, states_[index].cell, states_[index].obligation, &loop);
  }
  bool ExtendLoop(int index, int L, int K, int previous, const Obligation& f,
                  std::vector<int>* loop) {
    const int position = L + static_cast<int>(loop->size());
    if (position == K) {
      // Close the loop: c_{K-1} -> c_L, and the formula on the whole lasso.
      if (!Edge(loop->back(), loop->front())) return false;
      if (++out_->evaluations > limits_.max_evaluations)
        throw LimitReached{"more than " + std::to_string(limits_.max_evaluations) + " lassos evaluated"};
      std::vector<std::uint64_t> masks = PrefixMasks(index);
      for (int c : *loop) masks.push_back(cells_[c].mask);
      const bool holds = HoldsOnLasso(
          formula_, static_cast<int>(masks.size()), L, LeafLevel::kStateSubformulas,
          [&](int node, int k) { return (masks[k] >> sf_index_[node] & 1) != 0; });
      if (holds) Found(index, *loop, L);
      return holds;
    }
    // One more loop cell `to`: the destuttering rules, the obligation, then deeper.
    auto extend = [&](int to, const Obligation& g) {
      loop->push_back(to);
      const bool found = ExtendLoop(index, L, K, to, g, loop);
      loop->pop_back();
      return found;
    };
    auto allowed = [&](std::uint64_t mask) {
      if (position >= 2 && previous >= 0 && cells_[previous].mask == mask) return false;
      // The last cell of a loop of two or more differs from its first (else it is shorter).
      if (position == K - 1 && !loop->empty() && cells_[loop->front()].mask == mask) return false;
      if (++out_->cycle_nodes > limits_.max_cycle_nodes)
        throw LimitReached{"more than " + std::to_string(limits_.max_cycle_nodes) + " loop cells tried"};
      return true;
    };
    if (MaskCount() <= kSuccessorListMasks) {
      // Few labels: over the successors of the previous cell (all transitions out of it).
      for (int to : Successors(previous)) {
        if (!allowed(cells_[to].mask)) continue;
        const Obligation g = ProgressObligation(f, cells_[to].mask);
        if (!g.empty() && extend(to, g)) return true;
      }
      return false;
    }
    // Many labels: over every label, with the obligation checked before any transition.
    for (std::uint64_t mask = 0; mask < MaskCount(); ++mask) {
      if (!allowed(mask)) continue;
      const Obligation g = ProgressObligation(f, mask);
      if (g.empty()) continue;
      const int to = CellOf(mask);
      if (to >= 0 && Edge(previous, to) && extend(to, g)) return true;
    }
    return false;
  }

  std::vector<std::uint64_t> PrefixMasks(int index) const {
    std::vector<std::uint64_t> masks;
    for (int i = index; i >= 0; i = states_[i].parent)
      masks.push_back(states_[i].cell < 0 ? initial_mask_ : cells_[states_[i].cell].mask);
    std::reverse(masks.begin(), masks.end());
    return masks;
  }

  void Found(int index, const std::vector<int>& loop, std::optional<int> loop_start) {
    std::vector<std::uint64_t> masks = PrefixMasks(index);
    for (int c : loop) masks.push_back(cells_[c].mask);
    ExplicitPath path;
    for (int i = index; i >= 0; i = states_[i].parent)
      path.witnesses.push_back(states_[i].cell < 0 ? Eigen::VectorXd(problem_.initial.mean)
                                                   : cells_[states_[i].cell].witness);
    std::reverse(path.witnesses.begin(), path.witnesses.end());
    for (int c : loop) path.witnesses.push_back(cells_[c].witness);
    for (std::uint64_t mask : masks) {
      std::vector<int> label;
      for (int node : all_subformulas_) {
        const int j = sf_index_[node];
        if (j < 0 ? formula_.node(node).kind == NodeKind::kTrue : (mask >> j & 1) != 0)
          label.push_back(node);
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
  CellGeometry geometry_;
  bool admissible_zero_ = false;
  std::vector<int> all_subformulas_;
  std::vector<int> nodes_;  // non-constant state subformulas; bit j of a mask is nodes_[j]
  std::vector<int> sf_index_;
  std::uint64_t initial_mask_ = 0;
  std::vector<int> temporal_;  // U and R nodes; bit b of an obligation term is temporal_[b]
  std::vector<int> temporal_bit_;
  std::vector<char> temporal_sink_;  // truth of temporal_[b] on the all-literals-false sink
  std::vector<Cell> cells_;
  std::map<std::uint64_t, int> cell_index_;
  std::map<std::pair<int, int>, bool> edges_;
  std::optional<std::vector<int>> all_cells_;
  std::map<int, std::vector<int>> successors_;
  std::set<int> sampled_;
  std::vector<State> states_;
  std::map<std::pair<int, Obligation>, int> seen_;
  std::map<std::pair<Obligation, std::uint64_t>, Obligation> progress_memo_;
};

}  // namespace

std::vector<int> NonConstantNodes(const Formula& formula, const std::vector<int>& subformulas) {
  std::vector<int> nodes;
  for (int node : subformulas) {
    const NodeKind kind = formula.node(node).kind;
    if (kind != NodeKind::kTrue && kind != NodeKind::kFalse) nodes.push_back(node);
  }
  return nodes;
}

ExplicitPathSearch FindExplicitFirstPath(const Problem& problem, const std::vector<int>& subformulas,
                                         const std::vector<char>& initial_bits, int max_bound,
                                         const ExplicitPathLimits& limits) {
  // Above max_subformulas the labels are too many to enumerate: the chain search finds the
  // cells from their predecessors instead (explicit_chain_search.cc).
  if (static_cast<int>(NonConstantNodes(problem.formula, subformulas).size()) > limits.max_subformulas)
    return FindExplicitChainPath(problem, subformulas, initial_bits, max_bound, limits);
  ExplicitPathSearch out;
  Search search(problem, subformulas, initial_bits, limits, &out);
  if (!search.Prepare()) return out;
  try {
    search.Run(std::min(max_bound, limits.max_bound));
  } catch (const LimitReached& limit) {
    out.path.reset();
    out.outcome = limit.what;
  }
  return out;
}

}  // namespace idprtl::internal
