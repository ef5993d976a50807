// Unbounded emptiness of the belief abstraction: explicit product of the reachable cells
// (transitions decided exactly by Z3, inflated by the verifier's tolerances) with a tableau
// automaton of the NNF formula, then an SCC check. See emptiness.h and docs/discrete_layer.md.

#include "idprtl/emptiness.h"

#include <z3++.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

#include "abstraction/exact_real.h"
#include "abstraction/product_queries.h"
#include "idprtl/belief.h"
#include "idprtl/ltl.h"

namespace idprtl {
namespace {

using internal::Deadline;
using internal::Queries;
using internal::Scc;
using internal::Set;
using internal::TooLarge;


Set Union(const Set& a, const Set& b) {
  Set out;
  std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  return out;
}

// Keeps the subset-minimal sets (owing less is never harder), sorted.
void Minimize(std::vector<Set>* sets) {
  std::sort(sets->begin(), sets->end(), [](const Set& a, const Set& b) {
    return a.size() != b.size() ? a.size() < b.size() : a < b;
  });
  std::vector<Set> out;
  for (const Set& s : *sets) {
    bool dominated = false;
    for (const Set& t : out)
      if (std::includes(s.begin(), s.end(), t.begin(), t.end())) {
        dominated = true;
        break;
      }
    if (!dominated) out.push_back(s);
  }
  std::sort(out.begin(), out.end());
  *sets = std::move(out);
}


// The tableau: Expand(node, label) = the minimal sets of U/R subformulas owed from the next
// position for `node` to hold now, given the label (true state subformulas) of this position.
class Tableau {
 public:
  Tableau(const Formula& f, int max_alternatives) : f_(f), max_(max_alternatives) {}

  const std::vector<Set>& Expand(int node, int cell, const Set& label) {
    auto key = std::make_pair(node, cell);
    auto it = memo_.find(key);
    if (it != memo_.end()) return it->second;
    std::vector<Set> out;
    const FormulaNode& n = f_.node(node);
    if (f_.IsPropositional(node)) {
      const bool holds = n.kind == NodeKind::kTrue ||
                         (n.kind != NodeKind::kFalse && std::binary_search(label.begin(), label.end(), node));
      if (holds) out.push_back({});
    } else if (n.kind == NodeKind::kAnd) {
      out = Product(Expand(n.left, cell, label), Expand(n.right, cell, label));
    } else if (n.kind == NodeKind::kOr) {
      out = Expand(n.left, cell, label);
      const auto& r = Expand(n.right, cell, label);
      out.insert(out.end(), r.begin(), r.end());
      Minimize(&out);
    } else if (n.kind == NodeKind::kUntil) {  // g | (f & X(f U g))
      out = Expand(n.right, cell, label);
      for (const Set& s : Expand(n.left, cell, label)) out.push_back(Union(s, {node}));
      Minimize(&out);
    } else if (n.kind == NodeKind::kRelease) {  // g & (f | X(f R g))
      std::vector<Set> now = Expand(n.left, cell, label);
      now.push_back({node});
      Minimize(&now);
      out = Product(Expand(n.right, cell, label), now);
    }
    Check(out);
    return memo_[key] = std::move(out);
  }

  // Successors of an automaton state (a set owed from this position) on this cell.
  std::vector<Set> Step(const Set& owed, int cell, const Set& label) {
    std::vector<Set> out{{}};
    for (int node : owed) {
      out = Product(out, Expand(node, cell, label));
      if (out.empty()) break;
    }
    return out;
  }

 private:
  std::vector<Set> Product(const std::vector<Set>& a, const std::vector<Set>& b) {
    std::vector<Set> out;
    for (const Set& x : a)
      for (const Set& y : b) out.push_back(Union(x, y));
    Minimize(&out);
    Check(out);
    return out;
  }
  void Check(const std::vector<Set>& s) const {
    if (static_cast<int>(s.size()) > max_)
      throw TooLarge{"more than " + std::to_string(max_) + " automaton alternatives"};
  }
  const Formula& f_;
  int max_;
  std::map<std::pair<int, int>, std::vector<Set>> memo_;
};

// Shortest path inside the nodes allowed by `ok` from `from` to a node satisfying `goal`
// (at least one edge if `nonempty`); returns the nodes after `from`, ending at the goal.
std::optional<std::vector<int>> Bfs(const std::vector<std::vector<int>>& adj, int from,
                                    const std::function<bool(int)>& ok,
                                    const std::function<bool(int)>& goal, bool nonempty) {
  if (!nonempty && goal(from)) return std::vector<int>{};
  std::map<int, int> parent;
  std::deque<int> queue{from};
  parent[from] = -1;
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    for (int w : adj[v]) {
      if (!ok(w)) continue;
      if (goal(w)) {
        std::vector<int> path{w};
        for (int x = v; x != from; x = parent[x]) path.push_back(x);
        std::reverse(path.begin(), path.end());
        return path;
      }
      if (parent.count(w)) continue;
      parent[w] = v;
      queue.push_back(w);
    }
  }
  return std::nullopt;
}

// Destutters a lasso of labels (merges equal neighbours from position 1 on, across the wrap).
AbstractPath Canonical(std::vector<Set> seq, std::optional<int> loop) {
  std::vector<Set> out;
  std::optional<int> L;
  for (int k = 0; k < static_cast<int>(seq.size()); ++k) {
    const bool merge = k >= 2 && seq[k] == seq[k - 1];
    if (loop && *loop == k) {
      L = merge ? static_cast<int>(out.size()) - 1 : static_cast<int>(out.size());
      if (!merge) out.push_back(seq[k]);
      continue;
    }
    if (!merge) out.push_back(seq[k]);
  }
  if (L) {
    while (static_cast<int>(out.size()) - *L >= 2 && out.back() == out[*L]) out.pop_back();
  }
  AbstractPath p;
  p.labels = out;
  p.loop = L;
  p.bound = L ? static_cast<int>(out.size()) : static_cast<int>(out.size()) - 1;
  return p;
}

}  // namespace

namespace {

// The tightening of the atoms by position: position k >= 1 uses the sds of level
// level_of[min(k, kstar) - 1], kstar = level_of.size(); the product counts steps up to kstar.
// Without the step index: one level and kstar = 1 (the product of cells alone).
struct StepIndex {
  std::vector<std::vector<double>> levels;
  std::vector<int> level_of;
  int kstar() const { return static_cast<int>(level_of.size()); }
  static StepIndex Constant(std::vector<double> sd) {
    StepIndex s;
    s.levels.push_back(std::move(sd));
    s.level_of.push_back(0);
    return s;
  }
};

// The convex pieces of a refined run (Run with `terms`): term j is proposition formula.size() + j.
struct Terms {
  std::vector<std::vector<Literal>> literals;
  std::vector<int> owners;
};

// `terms` (refined runs only): the witness keeps the term ids in its labels and `required`,
// and the terms are returned there.
EmptinessResult Run(const Problem& pb, const EmptinessOptions& opt, const StepIndex& index, bool refine,
                    std::string* refined_text, const Deadline& deadline, Terms* terms = nullptr) {
  EmptinessResult res;
  const Formula& f = pb.formula;

  std::vector<int> untils;
  for (int node : f.Reachable())
    if (f.node(node).kind == NodeKind::kUntil) untils.push_back(node);

  try {
    Queries q(pb, opt, index.levels, refine, deadline);
    if (refine && q.refined().empty()) {
      res.message = "nothing to refine";
      return res;
    }
    if (terms) {
      terms->literals = q.term_literals();
      terms->owners = q.term_owners();
    }
    if (refined_text) {
      refined_text->clear();
      for (int node : q.refined()) {
        const std::vector<std::string> names = CellNames(pb, {node});
        *refined_text += (refined_text->empty() ? "`" : ", `") + (names.empty() ? "?" : names[0]) + "`";
      }
    }
    Tableau tableau(f, opt.max_alternatives);
    // Cells: index 0 is the initial state (label with the initial covariance, at m0 exactly);
    // the others are (level, label): the same label at another level is another region.
    // With the step index, a cell of step c < kstar is (c, label): its means also lie in the
    // set reachable from m0 in c steps; the cells of step kstar are (kstar, label).
    std::vector<Set> cell_label;
    std::vector<int> cell_step;
    std::map<int, std::vector<int>> cell_succ;
    std::map<std::pair<int, Set>, int> cell_index;
    const Set init_label = q.InitialLabel();
    cell_label.push_back(init_label);
    cell_step.push_back(0);
    int checks = 0;
    const int kstar = index.kstar();
    const int max_cells = opt.max_cells * kstar;
    auto successors = [&](int c) -> const std::vector<int>& {
      auto found = cell_succ.find(c);
      if (found == cell_succ.end()) {
        deadline.Check();
        const int step = cell_step[c], to_step = std::min(step + 1, kstar);
        const int from_level = c == 0 ? -1 : index.level_of[step - 1], to = index.level_of[to_step - 1];
        const int reach = c != 0 && step < kstar ? step : 0;
        std::vector<Set> labels = q.Successors(c == 0 ? nullptr : &cell_label[c], from_level, to, reach, &checks);
        std::vector<int> out;
        for (Set& l : labels) {
          auto key = std::make_pair(to_step, l);
          auto it = cell_index.find(key);
          int id;
          if (it == cell_index.end()) {
            if (static_cast<int>(cell_index.size()) >= max_cells)
              throw TooLarge{"more than " + std::to_string(max_cells) + " cells"};
            id = static_cast<int>(cell_label.size());
            cell_index[key] = id;
            cell_label.push_back(l);
            cell_step.push_back(to_step);
          } else {
            id = it->second;
          }
          out.push_back(id);
        }
        res.transitions += static_cast<long long>(out.size());
        found = cell_succ.emplace(c, std::move(out)).first;
      }
      return found->second;
    };

    // Product nodes (cell, owed set).
    std::map<Set, int> q_index;
    std::vector<Set> q_sets;
    auto intern_q = [&](Set s) {
      auto it = q_index.find(s);
      if (it != q_index.end()) return it->second;
      const int id = static_cast<int>(q_sets.size());
      q_index[s] = id;
      q_sets.push_back(std::move(s));
      return id;
    };
    struct Node {
      int step, cell, q;  // step: min(k, kstar)
      auto operator<=>(const Node&) const = default;
    };
    std::map<Node, int> node_index;
    std::vector<Node> nodes;
    std::vector<std::vector<int>> adj;
    std::vector<int> parent;
    std::deque<int> work;
    auto intern_node = [&](int step, int cell, int qs, int from) {
      const Node key{step, cell, qs};
      auto it = node_index.find(key);
      if (it != node_index.end()) return it->second;
      if ((nodes.size() & 1023) == 0) deadline.Check();
      if (static_cast<long long>(nodes.size()) >= opt.max_product_nodes)
        throw TooLarge{"more than " + std::to_string(opt.max_product_nodes) + " product nodes"};
      const int id = static_cast<int>(nodes.size());
      node_index[key] = id;
      nodes.push_back(key);
      adj.emplace_back();
      parent.push_back(from);
      work.push_back(id);
      return id;
    };
    for (const Set& s : tableau.Expand(f.root(), 0, init_label)) intern_node(0, 0, intern_q(s), -1);
    while (!work.empty()) {
      const int v = work.front();
      work.pop_front();
      const auto [step, cell, qs] = nodes[v];
      const int step2 = std::min(step + 1, kstar);
      const std::vector<int> succ = successors(cell);  // copy: successors() may grow the tables
      const Set owed = q_sets[qs];
      for (int c2 : succ) {
        for (Set& s : tableau.Step(owed, c2, cell_label[c2])) {
          const int w = intern_node(step2, c2, intern_q(std::move(s)), v);
          adj[v].push_back(w);
        }
      }
    }
    res.cells = static_cast<int>(cell_label.size());
    res.product_nodes = static_cast<long long>(nodes.size());

    // A finite plan: obligations that hold on the all-literals-false sink.
    auto sink_ok = [&](int v) {
      for (int node : q_sets[nodes[v].q])
        if (!f.HoldsWithAllLiteralsFalse(node)) return false;
      return true;
    };
    auto trace = [&](int v) {
      std::vector<int> path;
      for (int x = v; x >= 0; x = parent[x]) path.push_back(x);
      std::reverse(path.begin(), path.end());
      return path;
    };
    auto labels_of = [&](const std::vector<int>& path) {
      std::vector<Set> out;
      for (int v : path) out.push_back(cell_label[nodes[v].cell]);
      return out;
    };
    std::optional<AbstractPath> witness;
    for (int v = 0; v < static_cast<int>(nodes.size()) && !witness; ++v)
      if (sink_ok(v)) witness = Canonical(labels_of(trace(v)), std::nullopt);
    std::optional<AbstractPath> lasso;
    int ncomp = 0;
    const std::vector<int> comp = Scc(adj, &ncomp);
    {
      std::vector<char> nontrivial(ncomp, 0);
      std::vector<std::vector<char>> fulfils(ncomp, std::vector<char>(untils.size(), 0));
      for (int v = 0; v < static_cast<int>(nodes.size()); ++v) {
        for (int w : adj[v])
          if (comp[w] == comp[v]) nontrivial[comp[v]] = 1;
        const Set& owed = q_sets[nodes[v].q];
        for (size_t i = 0; i < untils.size(); ++i)
          if (!std::binary_search(owed.begin(), owed.end(), untils[i])) fulfils[comp[v]][i] = 1;
      }
      auto fair = [&](int c) {
        return nontrivial[c] && std::all_of(fulfils[c].begin(), fulfils[c].end(), [](char x) { return x != 0; });
      };
      // Entry: the fair-SCC node found first by the BFS (the shortest prefix).
      for (int v = 0; v < static_cast<int>(nodes.size()); ++v) {
        if (!fair(comp[v])) continue;
        const int c = comp[v];
        auto in = [&](int w) { return comp[w] == c; };
        std::vector<int> cycle;
        int at = v;
        for (size_t i = 0; i < untils.size(); ++i) {
          const int u = untils[i];
          auto p = Bfs(adj, at, in, [&](int w) {
            const Set& o = q_sets[nodes[w].q];
            return !std::binary_search(o.begin(), o.end(), u);
          }, false);
          if (!p) throw std::logic_error("CheckEmptiness: fair SCC without its fulfilling node");
          cycle.insert(cycle.end(), p->begin(), p->end());
          if (!p->empty()) at = p->back();
        }
        auto back = Bfs(adj, at, in, [&](int w) { return w == v; }, true);
        if (!back) throw std::logic_error("CheckEmptiness: SCC not strongly connected");
        cycle.insert(cycle.end(), back->begin(), back->end());
        std::vector<int> path = trace(v);
        const int L = static_cast<int>(path.size()) - 1;
        path.insert(path.end(), cycle.begin(), cycle.end() - 1);  // the last is v again
        lasso = Canonical(labels_of(path), L);
        break;
      }
    }
    if (lasso && (!witness || lasso->bound < witness->bound)) witness = lasso;
    std::ostringstream summary;
    summary << res.cells - 1 << " cells reached, " << res.transitions << " transitions, "
            << res.product_nodes << " product nodes (" << checks << " Z3 checks)";
    if (witness) {
      res.status = EmptinessResult::Status::kNonEmpty;
      if (!terms)
        for (Set& l : witness->labels) l.erase(std::lower_bound(l.begin(), l.end(), f.size()), l.end());
      for (const Set& l : witness->labels) {
        Set req;
        for (int node : l)
          if (node >= f.size() || f.node(node).kind != NodeKind::kTrue) req.push_back(node);
        witness->required.push_back(req);
      }
      res.witness = witness;
      res.message = "the abstraction has a path that satisfies the formula at bound " +
                    std::to_string(witness->bound) + "; " + summary.str();
    } else {
      res.status = EmptinessResult::Status::kEmpty;
      res.message = "no run of the abstraction satisfies the formula; " + summary.str();
    }
  } catch (const TooLarge& t) {
    res.status = EmptinessResult::Status::kTooLarge;
    res.message = "emptiness check gave up: " + t.what;
  } catch (const z3::exception& e) {
    ThrowIfStopRaised(opt.stop);  // canceled by the stop flag
    throw std::runtime_error(std::string("CheckEmptiness: z3 error: ") + e.msg());
  }
  return res;
}

// Levels of the step index (StepIndex) from the bound by step: consecutive steps whose bounds
// differ by less than a relative `tol` (for every atom) share a level, bounded by their
// minimum; from kstar on one level, bounded by the minimum over every later step. At most
// `max_levels` levels, kstar <= max_steps.
// smin[k] (k = 1..n+1, n = b.at.size()): the bound's minimum over steps k..infinity (smin[n+1] = rest).
std::vector<std::vector<double>> SuffixMinima(const CovarianceLowerBound& b) {
  const int n = static_cast<int>(b.at.size()), na = static_cast<int>(b.rest.size());
  std::vector<std::vector<double>> smin(n + 2, b.rest);
  for (int k = n; k >= 1; --k)
    for (int i = 0; i < na; ++i) smin[k][i] = std::min(smin[k + 1][i], b.at[k - 1][i]);
  return smin;
}

StepIndex BuildStepIndex(const CovarianceLowerBound& b, int max_levels, int max_steps, double tol) {
  const int n = static_cast<int>(b.at.size()), na = static_cast<int>(b.rest.size());
  auto value = [&](int k) -> const std::vector<double>& { return k <= n ? b.at[k - 1] : b.rest; };
  // Suffix minima and maxima over steps k..infinity.
  const std::vector<std::vector<double>> smin = SuffixMinima(b);
  std::vector<std::vector<double>> smax(n + 2, b.rest);
  for (int k = n; k >= 1; --k)
    for (int i = 0; i < na; ++i) smax[k][i] = std::max(smax[k + 1][i], value(k)[i]);
  auto flat = [&](const std::vector<double>& lo, const std::vector<double>& hi) {
    for (int i = 0; i < na; ++i)
      if (lo[i] < (1 - tol) * hi[i]) return false;
    return true;
  };
  StepIndex idx;
  int s = 1;
  while (true) {
    const int level = static_cast<int>(idx.levels.size());
    if (s > n || s >= max_steps || level + 1 >= max_levels || flat(smin[s], smax[s])) {
      idx.levels.push_back(smin[s]);
      idx.level_of.push_back(level);
      return idx;
    }
    std::vector<double> lo = value(s), hi = value(s);
    int e = s;
    while (e + 1 <= n && e + 1 < max_steps) {
      std::vector<double> lo2 = lo, hi2 = hi;
      for (int i = 0; i < na; ++i) lo2[i] = std::min(lo2[i], value(e + 1)[i]), hi2[i] = std::max(hi2[i], value(e + 1)[i]);
      if (!flat(lo2, hi2)) break;
      lo = lo2, hi = hi2, ++e;
    }
    idx.levels.push_back(lo);
    for (int k = s; k <= e; ++k) idx.level_of.push_back(level);
    s = e + 1;
  }
}

// The step index by thresholds: the steps at which some subformula or convex piece stops
// holding at any mean. With smin[k], the minimum of the bound over steps >= k (non-decreasing
// in k, and below the bound at every step >= k), whether a proposition holds somewhere is
// non-increasing in k, so each proposition's first step without a mean is found by bisection.
// Between two such steps every level is the smin of its first step (below the bound at each
// of its steps: sound); the last level holds for every later step. Few levels, and k* only as
// deep as the last threshold, where BuildStepIndex groups steps by 0.1% of the bound's value
// (up to 48 levels over 400 steps: the belief stepping stones' product did not end in 120 s).
StepIndex BuildThresholdIndex(const Problem& pb, const EmptinessOptions& opt, const CovarianceLowerBound& b,
                              int max_steps, const Deadline& deadline) {
  const int n = static_cast<int>(b.at.size()), na = static_cast<int>(b.rest.size());
  const int last = std::min(n + 1, max_steps);  // smin[last] bounds every step >= last
  const std::vector<std::vector<double>> smin = SuffixMinima(b);
  StepIndex idx;
  bool varies = false;  // a constant bound has no thresholds (and needs no queries)
  for (int i = 0; i < na; ++i) varies = varies || smin[1][i] < smin[last][i];
  if (!varies) {
    idx.levels.push_back(smin[1]);
    idx.level_of.push_back(0);
    return idx;
  }
  std::vector<std::vector<double>> levels(smin.begin() + 1, smin.begin() + last + 1);  // level k - 1: smin[k]
  Queries q(pb, opt, levels, true, deadline);
  const Formula& f = pb.formula;
  std::vector<int> thresholds;
  for (int id : q.props()) {
    if (id < f.size() && (f.node(id).kind == NodeKind::kTrue || f.node(id).kind == NodeKind::kFalse)) continue;
    if (!q.Realizable(id, 1.0, 0) || q.Realizable(id, 1.0, last - 1)) continue;
    int lo = 1, hi = last;  // holds somewhere at lo, nowhere at hi
    while (hi - lo > 1) {
      const int mid = (lo + hi) / 2;
      (q.Realizable(id, 1.0, mid - 1) ? lo : hi) = mid;
    }
    thresholds.push_back(hi);
  }
  std::sort(thresholds.begin(), thresholds.end());
  thresholds.erase(std::unique(thresholds.begin(), thresholds.end()), thresholds.end());
  int start = 1;
  for (int t : thresholds) {
    const int level = static_cast<int>(idx.levels.size());
    idx.levels.push_back(smin[start]);
    for (int k = start; k < t; ++k) idx.level_of.push_back(level);
    start = t;
  }
  idx.levels.push_back(smin[start]);
  idx.level_of.push_back(static_cast<int>(idx.levels.size()) - 1);
  return idx;
}

// The step index can only exclude more runs than its smallest level does; it is worth a
// product when some subformula or convex piece holds at some mean under the smallest bound
// but under no mean at the largest one (e.g. a target that only the first, most certain
// steps can satisfy).
bool StepIndexMatters(const Problem& pb, const EmptinessOptions& opt, const StepIndex& idx,
                      const std::vector<double>& all) {
  std::vector<double> most = all;
  for (const auto& l : idx.levels)
    for (size_t i = 0; i < most.size(); ++i) most[i] = std::max(most[i], l[i]);
  Queries q(pb, opt, {all, most}, true, Deadline::StopOnly(opt.stop));
  const Formula& f = pb.formula;
  for (int id : q.props()) {
    if (id < f.size() && (f.node(id).kind == NodeKind::kTrue || f.node(id).kind == NodeKind::kFalse)) continue;
    if (q.Realizable(id, 1.0, 0) && !q.Realizable(id, 1.0, 1)) return true;
  }
  return false;
}

// Subformulas (and convex pieces) that hold somewhere in the bounds without the tightening but
// nowhere with it from some step on, with the largest fraction of the shifts they tolerate
// there (bisection).
std::string CovarianceDetail(const Problem& pb, const EmptinessOptions& opt, const StepIndex& idx) {
  const Formula& f = pb.formula;
  const int L = static_cast<int>(idx.levels.size());
  std::vector<int> first_step(L, 0);
  for (int k = idx.kstar(); k >= 1; --k) first_step[idx.level_of[k - 1]] = k;
  // Levels: the index's (0..L-1), zero shifts (L), the minimum over levels >= j (L + 1 + j).
  std::vector<std::vector<double>> levels = idx.levels;
  levels.push_back(std::vector<double>(pb.atoms.size(), 0.0));
  for (int j = 0; j < L; ++j) {
    std::vector<double> m = idx.levels[j];
    for (int j2 = j; j2 < L; ++j2)
      for (size_t i = 0; i < m.size(); ++i) m[i] = std::min(m[i], idx.levels[j2][i]);
    levels.push_back(m);
  }
  Queries q(pb, opt, levels, true, Deadline::StopOnly(opt.stop));  // subformulas and the convex pieces of the disjunctive ones
  std::ostringstream d;
  d.precision(6);
  int named = 0;
  for (int id : q.props()) {
    if (id < f.size() && (f.node(id).kind == NodeKind::kTrue || f.node(id).kind == NodeKind::kFalse)) continue;
    if (q.Realizable(id, 1.0, L - 1) || !q.Realizable(id, 0.0, L)) continue;
    int j = L - 1;  // the first level from which on it holds nowhere
    while (j > 0 && !q.Realizable(id, 1.0, j - 1)) --j;
    if (++named > 8) {
      d << "; ...";
      break;
    }
    const int level = L + 1 + j;
    const std::vector<double>& sd = levels[level];
    double lo = 0.0, hi = 1.0;  // the largest fraction of the shifts it tolerates
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (q.Realizable(id, mid, level) ? lo : hi) = mid;
    }
    const int k = first_step[j];
    d << "; `" << q.PropName(id) << "` holds at no belief "
      << (k <= 1 ? std::string("after step 0") : "from step " + std::to_string(k) + " on") << " (";
    bool first = true;
    for (const Literal& lit : q.PropLiterals(id)) {
      const Atom& a = pb.atoms[lit.atom];
      if (sd[lit.atom] <= 0) continue;
      d << (first ? "" : ", ") << (lit.negated ? "!" : "") << a.name << ": best sd "
        << (k <= 1 ? "" : "from step " + std::to_string(k) + " on ") << sd[lit.atom] << ", needs sd < "
        << lo * sd[lit.atom];
      first = false;
    }
    d << ")";
  }
  return d.str();
}

}  // namespace

EmptinessResult CheckEmptiness(const Problem& pb, const EmptinessOptions& opt) {
  RequireUntimed(pb, "the emptiness check");
  const auto start = std::chrono::steady_clock::now();
  const Deadline deadline = Deadline::Make(opt.time_budget_seconds, opt.cpu_budget_seconds, opt.stop);
  using S = EmptinessResult::Status;
  const CovarianceLowerBound bound = ComputeCovarianceLowerBound(pb);
  const std::vector<double>& sd = bound.all;
  const std::string& how = bound.how;
  const bool tighten = opt.covariance_tightening && std::any_of(sd.begin(), sd.end(), [](double v) { return v > 0; });
  const StepIndex plain = StepIndex::Constant(std::vector<double>(pb.atoms.size(), 0.0));
  const StepIndex coarse = tighten ? StepIndex::Constant(sd) : plain;
  std::string refined;
  bool refine = false;
  EmptinessResult res = Run(pb, opt, coarse, false, nullptr, deadline);
  if (res.status == S::kNonEmpty && opt.refine) {
    // Lazy refinement: only when the coarse labels leave a run, split the non-convex state
    // subformulas into their convex DNF terms and ask again.
    EmptinessResult fine = Run(pb, opt, coarse, true, &refined, deadline);
    if (fine.status == S::kEmpty) {
      res = fine;
      refine = true;
    } else if (fine.status == S::kTooLarge && deadline.Expired()) {
      res.complete = false;
    }
  }
  std::optional<StepIndex> indexed;
  try {
    if (res.status == S::kNonEmpty && opt.covariance_tightening && opt.index_by_step) {
      // The bound indexed by the step: a product that also counts steps up to kstar, each
      // step's atoms tightened by that step's bound. Its witness (if any) is not used: the
      // coarse one above stays the answer; only its emptiness counts, as a proof.
      // First the index by thresholds (few levels, shallow), then the finer one by value.
      std::vector<StepIndex> tries;
      tries.push_back(BuildThresholdIndex(pb, opt, bound, opt.max_indexed_steps, deadline));
      tries.push_back(BuildStepIndex(bound, opt.max_step_levels, opt.max_indexed_steps, 1e-3));
      for (StepIndex& idx : tries) {
        if (indexed) break;
        if (idx.levels.size() > 1 && StepIndexMatters(pb, opt, idx, sd)) {
          for (bool r : {false, true}) {
            if (r && !opt.refine) break;
            std::string pieces;
            const EmptinessResult e = Run(pb, opt, idx, r, &pieces, deadline);
            if (e.status == S::kEmpty) {
              res = e;
              refine = r;
              refined = pieces;
              indexed = std::move(idx);
              break;
            }
            if (e.status == S::kTooLarge) {  // out of time or too large, or nothing to refine
              if (deadline.Expired()) res.complete = false;
              break;
            }
          }
        }
      }
    }
    if (res.status == S::kEmpty) {
      const std::string pieces = refine ? "; refined into convex pieces: " + refined : "";
      // Out of time here, the tightened run's emptiness is still the (covariance) proof. (The
      // indexed product is only tried when the untightened one has a run.)
      const bool plain_empty =
          !indexed && (!tighten || Run(pb, opt, plain, refine, nullptr, deadline).status == S::kEmpty);
      if (plain_empty) {
        res.proof = "abstraction-empty";
        res.proof_detail = "the product of the abstraction (" + res.message.substr(res.message.find("; ") + 2) +
                           pieces + ") with the formula's tableau automaton has no accepting run: no finite or "
                           "lasso-shaped run of cells, of any length, satisfies the formula";
      } else if (indexed) {
        res.proof = "covariance-lower-bound";
        res.proof_detail = "with the atoms of every step k >= 1 tightened by the covariance lower bound of step k (" +
                           how + "; the product counts steps up to " + std::to_string(indexed->kstar()) + " in " +
                           std::to_string(indexed->levels.size()) + " levels, the last bounded by the minimum over "
                           "every later step), no run of the abstraction satisfies the formula (" +
                           res.message.substr(res.message.find("; ") + 2) + pieces + ")" +
                           CovarianceDetail(pb, opt, *indexed);
        res.message += " (covariance bound indexed by the step)";
      } else {
        res.proof = "covariance-lower-bound";
        res.proof_detail = "with every atom after step 0 tightened by the covariance lower bound (" + how +
                           "), no run of the abstraction satisfies the formula (" +
                           res.message.substr(res.message.find("; ") + 2) + pieces + ")" +
                           CovarianceDetail(pb, opt, coarse);
      }
    }
  } catch (const TooLarge&) {
    // Out of time while building or checking the step index: no proof from it (yet).
    res.complete = false;
  } catch (const z3::exception& e) {
    ThrowIfStopRaised(opt.stop);  // canceled by the stop flag
    throw std::runtime_error(std::string("CheckEmptiness: z3 error: ") + e.msg());
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return res;
}

std::vector<std::vector<Literal>> RefinementPieces(const Formula& formula, int node) {
  std::vector<std::vector<Literal>> dnf;
  if (!formula.Dnf(node, 64, &dnf) || dnf.size() < 2) return {};
  return dnf;
}

RefinedWitness FindRefinedWitness(const Problem& pb, Formula* formula, const EmptinessOptions& opt) {
  RequireUntimed(pb, "the refined emptiness check");
  if (formula->size() < pb.formula.size() || formula->root() != pb.formula.root())
    throw std::invalid_argument("FindRefinedWitness: `formula` is not a copy of the problem's formula");
  const Deadline deadline = Deadline::Make(opt.time_budget_seconds, opt.cpu_budget_seconds, opt.stop);
  const CovarianceLowerBound bound = ComputeCovarianceLowerBound(pb);
  const bool tighten = opt.covariance_tightening &&
                       std::any_of(bound.all.begin(), bound.all.end(), [](double v) { return v > 0; });
  const StepIndex index = StepIndex::Constant(tighten ? bound.all : std::vector<double>(pb.atoms.size(), 0.0));
  Terms terms;
  RefinedWitness out;
  const EmptinessResult run = Run(pb, opt, index, true, nullptr, deadline, &terms);
  out.status = run.status;
  out.message = run.message;
  out.pieces = static_cast<int>(terms.literals.size());
  if (run.status == EmptinessResult::Status::kEmpty) {
    // A proof, as in CheckEmptiness: the refined product over-approximates every plan's run
    // (each piece is an extra proposition; the transitions keep the verifier's tolerances).
    Set owners = terms.owners;
    std::sort(owners.begin(), owners.end());
    owners.erase(std::unique(owners.begin(), owners.end()), owners.end());
    std::string split;
    for (int node : owners) {
      const std::vector<std::string> names = CellNames(pb, {node});
      split += (split.empty() ? "`" : ", `") + (names.empty() ? std::string("?") : names[0]) + "`";
    }
    const std::string summary = run.message.substr(run.message.find("; ") + 2) + "; refined into convex pieces: " + split;
    const bool plain_empty =
        !tighten || Run(pb, opt, StepIndex::Constant(std::vector<double>(pb.atoms.size(), 0.0)), true, nullptr,
                        deadline).status == EmptinessResult::Status::kEmpty;
    if (plain_empty) {
      out.proof = "abstraction-empty";
      out.proof_detail = "the product of the abstraction (" + summary +
                         ") with the formula's tableau automaton has no accepting run: no finite or lasso-shaped "
                         "run of cells, of any length, satisfies the formula";
    } else {
      out.proof = "covariance-lower-bound";
      out.proof_detail = "with every atom after step 0 tightened by the covariance lower bound (" + bound.how +
                         "), no run of the abstraction satisfies the formula (" + summary + ")" +
                         CovarianceDetail(pb, opt, index);
    }
    return out;
  }
  if (run.status != EmptinessResult::Status::kNonEmpty) {
    if (out.message.empty()) out.message = "no refined run";
    return out;
  }
  const Formula& f = pb.formula;
  const int base = f.size();
  std::map<int, int> piece_node;  // term index -> And node in *formula
  auto node_of = [&](int j) {
    auto it = piece_node.find(j);
    if (it != piece_node.end()) return it->second;
    int node = formula->True();
    for (const Literal& lit : terms.literals[j]) node = formula->And(node, formula->Lit(lit));
    return piece_node[j] = node;
  };
  auto add_owner = [&](int node, int owner) {
    std::vector<int>& o = out.piece_owners[node];
    if (std::find(o.begin(), o.end(), owner) == o.end()) o.insert(std::upper_bound(o.begin(), o.end(), owner), owner);
  };
  const AbstractPath& w = *run.witness;
  AbstractPath refined, coarse;
  refined.loop = coarse.loop = w.loop;
  refined.bound = coarse.bound = w.bound;
  for (const Set& label : w.labels) {
    Set split;  // subformulas of this label that a piece of it replaces
    for (int id : label)
      if (id >= base) split.push_back(terms.owners[id - base]);
    std::sort(split.begin(), split.end());
    Set fine, rough;
    for (int id : label) {
      if (id >= base) {
        fine.push_back(node_of(id - base));
        add_owner(fine.back(), terms.owners[id - base]);
        continue;
      }
      rough.push_back(id);
      if (f.node(id).kind == NodeKind::kTrue) continue;
      if (!std::binary_search(split.begin(), split.end(), id)) fine.push_back(id);
    }
    std::sort(fine.begin(), fine.end());
    fine.erase(std::unique(fine.begin(), fine.end()), fine.end());
    Set rough_required;
    for (int id : rough)
      if (f.node(id).kind != NodeKind::kTrue) rough_required.push_back(id);
    refined.labels.push_back(fine);
    refined.required.push_back(fine);
    coarse.labels.push_back(rough);
    coarse.required.push_back(rough_required);
  }
  out.refined = std::move(refined);
  out.coarse = std::move(coarse);
  out.message = "refined run at bound " + std::to_string(w.bound) + " over " + std::to_string(out.pieces) +
                " convex pieces; " + run.message.substr(run.message.find("; ") + 2);
  return out;
}

}  // namespace idprtl
