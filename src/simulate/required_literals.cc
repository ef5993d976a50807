// The literals a nominal plan needs and where (include/idprtl/simulate.h, RequiredLiterals):
// the plan's discrete-path cells, or a witness of the formula on the nominal run.

#include <algorithm>
#include <limits>
#include <map>
#include <tuple>

#include "idprtl/belief.h"
#include "idprtl/ltl.h"
#include "idprtl/simulate.h"
#include "simulate/engine.h"
#include "simulate/truth_table.h"

namespace idprtl {
namespace {

using internal::Layout;
using internal::TruthTable;

// A witness of the formula on a lasso: the (literal, position) pairs a proof uses.
class Witness {
 public:
  Witness(const Problem& pb, const std::vector<Belief>& run, const LassoEvaluation& ev)
      : pb_(pb), run_(run), ev_(ev), P_(ev.length()) {
    seen_.assign(static_cast<size_t>(pb.formula.size()) * (P_ + 1), 0);
  }
  void Collect(int node, int pos) {
    if (pos >= P_) return;  // the sink: only the constant true can hold there
    char& s = seen_[static_cast<size_t>(node) * (P_ + 1) + pos];
    if (s) return;
    s = 1;
    const FormulaNode& n = pb_.formula.node(node);
    switch (n.kind) {
      case NodeKind::kTrue:
      case NodeKind::kFalse:
        return;
      case NodeKind::kLiteral:
        out_.push_back({n.literal, pos});
        return;
      case NodeKind::kAnd:
        Collect(n.left, pos);
        Collect(n.right, pos);
        return;
      case NodeKind::kOr: {
        const bool l = ev_.Holds(n.left, pos), r = ev_.Holds(n.right, pos);
        if (l && r && pb_.formula.IsPropositional(node)) {
          const Belief& b = run_[pos];
          Collect(RobustnessAtBelief(pb_, n.left, b) >= RobustnessAtBelief(pb_, n.right, b) ? n.left : n.right,
                  pos);
        } else {
          Collect(l ? n.left : n.right, pos);
        }
        return;
      }
      case NodeKind::kUntil:
      case NodeKind::kRelease:
        if (n.timed()) {
          // The window walked along the run (spec v1.2): U up to its witness, R up to its
          // release or the window's end (a loop repeats: two laps past the window's start).
          const long long last = std::min<long long>(n.hi, static_cast<long long>(n.lo) + 2LL * P_ + 2);
          int q = pos;
          for (long long j = 0; j <= last && q < P_; ++j, q = ev_.Next(q)) {
            if (n.kind == NodeKind::kUntil) {
              if (j >= n.lo && ev_.Holds(n.right, q)) {
                Collect(n.right, q);
                return;
              }
              Collect(n.left, q);
            } else {
              if (j >= n.lo) Collect(n.right, q);
              if (j < n.hi && ev_.Holds(n.left, q)) {
                Collect(n.left, q);
                return;
              }
            }
          }
          return;
        }
        {
          std::vector<char> visited(P_ + 1, 0);
          if (n.kind == NodeKind::kUntil) {
            for (int q = pos; q < P_ && !visited[q]; q = ev_.Next(q)) {
              visited[q] = 1;
              if (ev_.Holds(n.right, q)) {
                Collect(n.right, q);
                return;
              }
              Collect(n.left, q);
            }
            return;
          }
          for (int q = pos; q < P_ && !visited[q]; q = ev_.Next(q)) {
            visited[q] = 1;
            Collect(n.right, q);
            if (ev_.Holds(n.left, q)) {
              Collect(n.left, q);
              return;
            }
          }
          return;
        }
    }
  }
  std::vector<RequiredLiteral> Take() {
    std::sort(out_.begin(), out_.end(), [](const RequiredLiteral& a, const RequiredLiteral& b) {
      return std::tie(a.literal, a.position) < std::tie(b.literal, b.position);
    });
    return std::move(out_);
  }

 private:
  const Problem& pb_;
  const std::vector<Belief>& run_;
  const LassoEvaluation& ev_;
  int P_;
  std::vector<char> seen_;
  std::vector<RequiredLiteral> out_;
};

}  // namespace

std::vector<RequiredLiteral> RequiredLiterals(const Problem& pb, const Plan& plan,
                                              const std::vector<std::vector<std::string>>& cells,
                                              const std::vector<Belief>& run,
                                              std::optional<int> loop_position,
                                              std::string* source) {
  const int P = static_cast<int>(run.size());
  std::vector<RequiredLiteral> out;
  TruthTable table(pb, P);
  for (int pos = 0; pos < P; ++pos) table.SetBelief(pb, pos, run[pos].mean, run[pos].covariance);
  LassoEvaluation ev(pb.formula, P, loop_position, LeafLevel::kLiterals, [&](int node, int pos) {
    return table.at(pos, pb.formula.node(node).literal) != 0;
  });
  auto sorted = [](std::vector<RequiredLiteral> v) {
    std::sort(v.begin(), v.end(), [](const RequiredLiteral& a, const RequiredLiteral& b) {
      return std::tie(a.literal, a.position) < std::tie(b.literal, b.position);
    });
    v.erase(std::unique(v.begin(), v.end(),
                        [](const RequiredLiteral& a, const RequiredLiteral& b) {
                          return a.literal == b.literal && a.position == b.position;
                        }),
            v.end());
    return v;
  };
  if (!cells.empty() && static_cast<int>(plan.cells.size()) == plan.steps() + 1) {
    // The plan's own certificate: at each position, what its discrete-path cell requires. A
    // cell names atoms' literals or propositional subformulas (the solver's `!line`, `pole1`,
    // `pole1 | pline`); a subformula gives its literals at that position as in a witness (both
    // sides of a conjunction, the more robust side of a disjunction that holds).
    std::map<std::string, Literal> by_name;
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      by_name[pb.atoms[a].name] = {a, false};
      by_name["!" + pb.atoms[a].name] = {a, true};
    }
    std::map<std::string, int> node_by_name;
    for (int node = 0; node < pb.formula.size(); ++node)
      if (pb.formula.IsPropositional(node)) node_by_name.emplace(pb.NodeString(node), node);
    Witness w(pb, run, ev);
    bool complete = true;
    Layout lay;
    lay.loop = plan.loop_start;
    lay.period = plan.loop_start ? plan.steps() - *plan.loop_start : 0;
    for (int pos = 0; pos < P && complete; ++pos) {
      const int cell = plan.cells[lay.StepOf(pos).first];
      if (cell < 0 || cell >= static_cast<int>(cells.size())) continue;
      for (const std::string& name : cells[cell]) {
        if (auto it = by_name.find(name); it != by_name.end()) {
          out.push_back({it->second, pos});
        } else if (auto nt = node_by_name.find(name); nt != node_by_name.end()) {
          if (!ev.Holds(nt->second, pos)) {
            complete = false;  // the run does not hold its cell here: no certificate to follow
            break;
          }
          w.Collect(nt->second, pos);
        }  // a name that is neither is skipped
      }
    }
    if (complete) {
      std::vector<RequiredLiteral> taken = w.Take();
      out.insert(out.end(), taken.begin(), taken.end());
      out = sorted(std::move(out));
      if (!out.empty()) {
        if (source) *source = "the literals of the plan's discrete-path cells";
        return out;
      }
    }
    out.clear();
  }
  if (!ev.Holds()) {
    // No witness: every formula literal wherever it holds on the nominal run.
    for (const Literal& l : pb.formula.LiteralsUnder(pb.formula.root()))
      for (int pos = 0; pos < P; ++pos)
        if (table.at(pos, l)) out.push_back({l, pos});
    if (source)
      *source = "the formula fails on the nominal run: every formula literal where it holds there";
    return out;
  }
  Witness w(pb, run, ev);
  w.Collect(pb.formula.root(), 0);
  if (source) *source = "a witness of the formula on the nominal MLO run";
  return w.Take();
}

}  // namespace idprtl
