// The shortest bound of the abstraction's satisfying runs: breadth first over the product of
// the reachable cells with a truth-set automaton of the NNF formula. See emptiness.h
// (ShortestRunBound) and docs/discrete_layer.md ("Shortest run").
//
// Why a truth-set automaton and not the tableau of CheckEmptiness: a state of that tableau is
// what the run still owes, which depends on the history, so a lasso of n cells can need a
// longer lasso of product nodes (an obligation made in the prefix and met in the first pass
// of the loop). Here a state is the set T of U/R subformulas that hold at this position; T is
// a function of the suffix, so a lasso of cells (its suffixes repeat) is a lasso of product
// nodes of the same length. Transitions follow the expansion laws in both directions:
//   f U g holds at k  <=>  g holds at k, or f holds at k and f U g at k + 1,
//   f R g holds at k  <=>  g holds at k, and f holds at k or f R g at k + 1,
// and a loop must, for every U subformula, contain a position where it is false or its g
// holds (otherwise it would be claimed forever and never met). Then (NNF: temporal
// subformulas occur positively) every accepted run satisfies the formula, and every cell run
// that satisfies it is accepted with T = its actual truth sets.

#include <algorithm>
#include <bit>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "abstraction/product_queries.h"
#include "idprtl/emptiness.h"

namespace idprtl {
namespace {

using internal::Deadline;
using internal::Queries;
using internal::Scc;
using internal::Set;
using internal::TooLarge;

// The formula compiled bottom-up over the nodes above the state subformulas.
struct Program {
  enum class Op { kLeaf, kTrue, kFalse, kAnd, kOr, kUntil, kRelease };
  struct Instr {
    Op op;
    int a = -1, b = -1;  // operand instructions
    int node = -1;       // kLeaf: the state subformula; kUntil/kRelease: the node
    int bit = -1;        // kUntil/kRelease: the bit of T
  };
  std::vector<Instr> code;  // the root last
  std::vector<int> temporal;  // bit -> instruction
  std::uint64_t until_bits = 0;
};

Program Compile(const Formula& f) {
  Program p;
  std::map<int, int> at;  // node -> instruction
  const Set ss = f.StateSubformulas();
  std::function<int(int)> emit = [&](int node) -> int {
    auto it = at.find(node);
    if (it != at.end()) return it->second;
    const FormulaNode& n = f.node(node);
    Program::Instr in;
    in.node = node;
    if (n.kind == NodeKind::kTrue) {
      in.op = Program::Op::kTrue;
    } else if (n.kind == NodeKind::kFalse) {
      in.op = Program::Op::kFalse;
    } else if (f.IsPropositional(node)) {
      in.op = Program::Op::kLeaf;
    } else {
      in.a = emit(n.left);
      in.b = emit(n.right);
      in.op = n.kind == NodeKind::kAnd     ? Program::Op::kAnd
              : n.kind == NodeKind::kOr    ? Program::Op::kOr
              : n.kind == NodeKind::kUntil ? Program::Op::kUntil
                                           : Program::Op::kRelease;
      if (in.op == Program::Op::kUntil || in.op == Program::Op::kRelease) {
        if (p.temporal.size() >= 64) throw TooLarge{"more than 64 U/R subformulas"};
        in.bit = static_cast<int>(p.temporal.size());
        p.temporal.push_back(static_cast<int>(p.code.size()));
        if (in.op == Program::Op::kUntil) p.until_bits |= std::uint64_t{1} << in.bit;
      }
    }
    p.code.push_back(in);
    return at[node] = static_cast<int>(p.code.size()) - 1;
  };
  emit(f.root());
  return p;
}

// What a product node (cell, T) implies for its successors and its loop.
struct NodeInfo {
  std::uint64_t t = 0;
  std::uint64_t next_mask = 0, next_val = 0;  // bits of the successor's T fixed by the laws
  std::uint64_t fulfils = 0;                  // U bits false here or with g true here
  bool root = false;                          // the formula holds here (position 0 only)
};

class Automaton {
 public:
  Automaton(const Formula& f, const Program& p, int max_branching)
      : f_(f), p_(p), max_(max_branching), vals_(p.code.size(), 0) {}

  // Every T consistent with the cell's label (and with the bits fixed by the predecessor).
  void Enumerate(const Set& label, std::uint64_t mask, std::uint64_t val, std::vector<NodeInfo>* out) {
    out->clear();
    label_ = &label;
    mask_ = mask;
    val_ = val;
    out_ = out;
    Go(0, 0);
  }

  // T of the all-literals-false sink (the contract's finite semantics).
  std::uint64_t SinkTruth() const {
    std::uint64_t t = 0;
    for (size_t i = 0; i < p_.temporal.size(); ++i)
      if (f_.HoldsWithAllLiteralsFalse(p_.code[p_.temporal[i]].node)) t |= std::uint64_t{1} << i;
    return t;
  }

 private:
  void Go(size_t pc, std::uint64_t t) {
    for (; pc < p_.code.size(); ++pc) {
      const Program::Instr& in = p_.code[pc];
      switch (in.op) {
        case Program::Op::kTrue: vals_[pc] = 1; break;
        case Program::Op::kFalse: vals_[pc] = 0; break;
        case Program::Op::kLeaf: vals_[pc] = std::binary_search(label_->begin(), label_->end(), in.node); break;
        case Program::Op::kAnd: vals_[pc] = vals_[in.a] && vals_[in.b]; break;
        case Program::Op::kOr: vals_[pc] = vals_[in.a] || vals_[in.b]; break;
        case Program::Op::kUntil:
        case Program::Op::kRelease: {
          const bool fv = vals_[in.a], gv = vals_[in.b];
          int forced = -1;  // the local law: U: g => 1, !g & !f => 0; R: g & f => 1, !g => 0
          if (in.op == Program::Op::kUntil) forced = gv ? 1 : (!fv ? 0 : -1);
          else forced = !gv ? 0 : (fv ? 1 : -1);
          const std::uint64_t bit = std::uint64_t{1} << in.bit;
          int fixed = (mask_ & bit) ? ((val_ & bit) ? 1 : 0) : -1;
          if (forced >= 0 && fixed >= 0 && forced != fixed) return;
          const int v = forced >= 0 ? forced : fixed;
          if (v < 0) {  // free: both
            vals_[pc] = 0;
            Go(pc + 1, t);
            vals_[pc] = 1;
            Go(pc + 1, t | bit);
            return;
          }
          vals_[pc] = static_cast<char>(v);
          if (v) t |= bit;
          break;
        }
      }
    }
    NodeInfo info;
    info.t = t;
    info.root = vals_.back() != 0;
    for (size_t i = 0; i < p_.temporal.size(); ++i) {
      const Program::Instr& in = p_.code[p_.temporal[i]];
      const bool fv = vals_[in.a], gv = vals_[in.b];
      const std::uint64_t bit = std::uint64_t{1} << i;
      const bool carried = in.op == Program::Op::kUntil ? (!gv && fv) : (gv && !fv);
      if (carried) {
        info.next_mask |= bit;
        info.next_val |= t & bit;
      }
      if (in.op == Program::Op::kUntil && (!(t & bit) || gv)) info.fulfils |= bit;
    }
    out_->push_back(info);
    if (static_cast<int>(out_->size()) > max_)
      throw TooLarge{"more than " + std::to_string(max_) + " automaton successors"};
  }

  const Formula& f_;
  const Program& p_;
  int max_;
  std::vector<char> vals_;
  const Set* label_ = nullptr;
  std::uint64_t mask_ = 0, val_ = 0;
  std::vector<NodeInfo>* out_ = nullptr;
};

struct KeyHash {
  size_t operator()(const std::pair<int, std::uint64_t>& k) const {
    return std::hash<std::uint64_t>()(k.second * 0x9e3779b97f4a7c15ULL ^ static_cast<std::uint64_t>(k.first));
  }
};
struct Key3Hash {
  size_t operator()(const std::tuple<int, std::uint64_t, std::uint64_t>& k) const {
    return std::hash<std::uint64_t>()((std::get<1>(k) * 0x9e3779b97f4a7c15ULL) ^ (std::get<2>(k) * 0xbf58476d1ce4e5b9ULL) ^
                                      static_cast<std::uint64_t>(std::get<0>(k)));
  }
};

}  // namespace

ShortestRunResult ShortestRunBound(const Problem& pb, const ShortestRunOptions& opt) {
  RequireUntimed(pb, "the shortest-run search");
  const auto start = std::chrono::steady_clock::now();
  ShortestRunResult res;
  const Deadline deadline = Deadline::Make(opt.time_budget_seconds, opt.cpu_budget_seconds, opt.stop);
  const Formula& f = pb.formula;
  const int cap = opt.max_bound >= 0 ? opt.max_bound : ShortestRunResult::kNoRun - 1;
  try {
    const Program prog = Compile(f);
    Automaton automaton(f, prog, opt.max_branching);
    EmptinessOptions eo;
    eo.verifier_tolerances = opt.verifier_tolerances;
    eo.stop = opt.stop;
    // One level, no shift: the plain mean abstraction.
    Queries q(pb, eo, {std::vector<double>(pb.atoms.size(), 0.0)}, false, deadline);

    // Cells, discovered on demand; 0 is the initial state (its label with the initial
    // covariance, its successors from the initial mean exactly). No transition enters it.
    std::vector<Set> cell_label;
    std::vector<std::optional<std::vector<int>>> cell_succ;
    std::map<Set, int> cell_index;
    const Set init_label = q.InitialLabel();
    cell_label.push_back(init_label);
    cell_succ.emplace_back();
    int checks = 0;
    auto successors = [&](int c) -> const std::vector<int>& {
      if (!cell_succ[c]) {
        deadline.Check();
        std::vector<Set> labels = q.Successors(c == 0 ? nullptr : &cell_label[c], 0, 0, 0, &checks);
        std::vector<int> out;
        for (Set& l : labels) {
          auto it = cell_index.find(l);
          int id;
          if (it == cell_index.end()) {
            if (static_cast<int>(cell_index.size()) >= opt.max_cells)
              throw TooLarge{"more than " + std::to_string(opt.max_cells) + " cells"};
            id = static_cast<int>(cell_label.size());
            cell_index[l] = id;
            cell_label.push_back(l);
            cell_succ.emplace_back();
          } else {
            id = it->second;
          }
          out.push_back(id);
        }
        cell_succ[c] = std::move(out);
      }
      return *cell_succ[c];
    };

    // Product nodes in breadth-first order (so depth is non-decreasing in the index).
    std::unordered_map<std::pair<int, std::uint64_t>, int, KeyHash> index;
    std::vector<int> cell_of, depth;
    std::vector<NodeInfo> info;
    std::vector<std::vector<int>> adj;
    auto intern = [&](int cell, const NodeInfo& ni, int d) {
      auto key = std::make_pair(cell, ni.t);
      auto it = index.find(key);
      if (it != index.end()) return it->second;
      if ((info.size() & 1023) == 0) deadline.Check();
      if (static_cast<long long>(info.size()) >= opt.max_product_nodes)
        throw TooLarge{"more than " + std::to_string(opt.max_product_nodes) + " product nodes"};
      const int id = static_cast<int>(info.size());
      index.emplace(key, id);
      cell_of.push_back(cell);
      depth.push_back(d);
      info.push_back(ni);
      adj.emplace_back();
      return id;
    };
    std::vector<NodeInfo> buf;
    automaton.Enumerate(init_label, 0, 0, &buf);
    for (const NodeInfo& ni : buf)
      if (ni.root) intern(0, ni, 0);
    std::unordered_map<std::tuple<int, std::uint64_t, std::uint64_t>, std::vector<NodeInfo>, Key3Hash> memo;
    for (size_t v = 0; v < info.size(); ++v) {
      if (depth[v] >= cap) continue;  // its successors would have a bound above the cap
      const std::vector<int> succ = successors(cell_of[v]);  // copy: successors() may grow the tables
      const NodeInfo here = info[v];
      for (int c2 : succ) {
        auto key = std::make_tuple(c2, here.next_mask, here.next_val);
        auto it = memo.find(key);
        if (it == memo.end()) {
          automaton.Enumerate(cell_label[c2], here.next_mask, here.next_val, &buf);
          it = memo.emplace(key, buf).first;
        }
        for (const NodeInfo& ni : it->second) {
          const int w = intern(c2, ni, depth[v] + 1);  // (may grow adj)
          adj[v].push_back(w);
        }
      }
    }
    res.cells = static_cast<int>(cell_label.size());
    res.product_nodes = static_cast<long long>(info.size());
    const int n = static_cast<int>(info.size());

    // A finite path ends at a node whose laws accept the sink's truth set next: bound = depth.
    const std::uint64_t sink = automaton.SinkTruth();
    int best = ShortestRunResult::kNoRun;
    bool best_attained = false, best_lasso = false;
    for (int v = 0; v < n; ++v)
      if ((sink & info[v].next_mask) == info[v].next_val) {
        best = depth[v];
        best_attained = true;
        break;
      }

    // A lasso enters its loop at node v (depth(v) <= the loop start, which is >= 1) and
    // returns to v through every unfulfilled U set of v's SCC: bound >= depth(v) + cycle.
    // Candidates in order of depth; each cycle search is breadth first over (node, the U
    // sets met so far) inside the SCC, no longer than what would beat the best so far.
    int ncomp = 0;
    const std::vector<int> comp = Scc(adj, &ncomp);
    std::vector<char> nontrivial(ncomp, 0);
    std::vector<std::uint64_t> any(ncomp, 0), all(ncomp, ~std::uint64_t{0});
    for (int v = 0; v < n; ++v) {
      for (int w : adj[v])
        if (comp[w] == comp[v]) nontrivial[comp[v]] = 1;
      any[comp[v]] |= info[v].fulfils;
      all[comp[v]] &= info[v].fulfils;
    }
    const std::uint64_t U = prog.until_bits;
    // Per SCC: its nodes (local indices) and the U sets not met by every node of it.
    std::vector<std::vector<int>> members(ncomp);
    std::vector<int> local(n, -1);
    for (int v = 0; v < n; ++v) {
      local[v] = static_cast<int>(members[comp[v]].size());
      members[comp[v]].push_back(v);
    }
    long long loop_states = 0;
    std::vector<std::uint32_t> stamp;  // (local node, met sets) -> search id that saw it
    std::uint32_t search_id = 0;
    std::vector<std::pair<int, std::uint32_t>> frontier, next;
    for (int v = 0; v < n; ++v) {
      const int c = comp[v];
      if (!nontrivial[c] || (any[c] & U) != U) continue;
      const int limit = std::min(best - 1, cap) - depth[v];  // longest useful cycle
      if (limit < 1) break;  // candidates come in order of depth
      const std::uint64_t needed = U & ~all[c];
      const int k = std::popcount(needed);
      const bool exact = k <= 16 && members[c].size() * (std::size_t{1} << k) <= (std::size_t{1} << 24);
      // The needed bits compressed to 0..k-1; how many one node meets at most.
      std::vector<int> bits;
      for (int b = 0; b < 64; ++b)
        if (needed >> b & 1) bits.push_back(b);
      auto met = [&](int w) {
        std::uint32_t m = 0;
        if (!exact) return m;
        for (int i = 0; i < k; ++i)
          if (info[w].fulfils >> bits[i] & 1) m |= 1u << i;
        return m;
      };
      const std::uint32_t full = exact ? (k == 32 ? ~0u : (1u << k) - 1) : 0;
      int cover = 1;
      if (exact)
        for (int w : members[c]) cover = std::max(cover, std::popcount(met(w)));
      // Steps still needed from a state: the unmet sets (at most `cover` per node), then v.
      auto rest = [&](int w, std::uint32_t m) {
        const int unmet = std::popcount(full & ~m);
        return unmet > 0 ? (unmet + cover - 1) / cover + 1 : (w == v ? 0 : 1);
      };
      const std::size_t stride = exact ? (std::size_t{1} << k) : 1;
      if (stamp.size() < members[c].size() * stride) stamp.assign(members[c].size() * stride, 0);
      if (++search_id == 0) {
        std::fill(stamp.begin(), stamp.end(), 0);
        search_id = 1;
      }
      // Breadth first, only through nodes at least as deep as v: a cycle through a shallower
      // node was the search of that node (it came earlier, with a longer limit).
      frontier.assign(1, {v, met(v)});
      stamp[local[v] * stride + met(v)] = search_id;
      int found = -1;
      for (int d = 0; d < limit && found < 0 && !frontier.empty(); ++d) {
        next.clear();
        for (const auto& [x, mx] : frontier) {
          for (int w : adj[x]) {
            if (comp[w] != c || depth[w] < depth[v]) continue;
            const std::uint32_t m = mx | met(w);
            if (w == v && m == full) {
              found = d + 1;
              break;
            }
            if (d + 1 + rest(w, m) > limit) continue;
            std::uint32_t& seen = stamp[local[w] * stride + m];
            if (seen == search_id) continue;
            seen = search_id;
            if (++loop_states > opt.max_loop_states)
              throw TooLarge{"more than " + std::to_string(opt.max_loop_states) + " loop-search states"};
            next.push_back({w, m});
          }
          if (found >= 0) break;
        }
        frontier.swap(next);
        deadline.Check();
      }
      if (found > 0 && depth[v] + found < best) {
        best = depth[v] + found;
        best_attained = exact;
        best_lasso = true;
      }
    }
    res.status = ShortestRunResult::Status::kDone;
    std::ostringstream m;
    if (best <= cap) {
      res.at_least = best;
      res.attained = best_attained;
      res.lasso = best_lasso;
      m << "the shortest run of the abstraction that satisfies the formula has bound "
        << (best_attained ? "" : ">= ") << best << (best_lasso ? " (a lasso)" : " (a finite path)");
    } else if (opt.max_bound >= 0) {
      res.at_least = opt.max_bound + 1;
      m << "no run of the abstraction up to bound " << opt.max_bound << " satisfies the formula";
    } else {
      res.at_least = ShortestRunResult::kNoRun;
      m << "no run of the abstraction satisfies the formula";
    }
    m << " (shortest-run search: " << res.cells - 1 << " cells, " << res.product_nodes << " product nodes, "
      << checks << " Z3 checks)";
    res.message = m.str();
  } catch (const TooLarge& t) {
    res.status = ShortestRunResult::Status::kTooLarge;
    res.message = "shortest-run search gave up: " + t.what;
  } catch (const z3::exception& e) {
    ThrowIfStopRaised(opt.stop);  // canceled by the stop flag
    throw std::runtime_error(std::string("ShortestRunBound: z3 error: ") + e.msg());
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

}  // namespace idprtl
