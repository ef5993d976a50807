// Decomposition of independent robots: the block detection and the group sub-problems
// (synthesis/decomposition.h). The combination in time and the solve are in
// decomposition_solve.cc.

#include "synthesis/decomposition.h"

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <numeric>
#include <set>
#include <string>
#include <vector>

#include "idprtl/control.h"

namespace idprtl::internal {
namespace {

// Union-find over the states.
struct Groups {
  std::vector<int> parent;
  explicit Groups(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int i) { return parent[i] == i ? i : parent[i] = Find(parent[i]); }
  void Join(int a, int b) {
    a = Find(a), b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  void JoinAll(const std::vector<int>& states) {
    for (size_t k = 1; k < states.size(); ++k) Join(states[0], states[k]);
  }
};

std::vector<int> Support(const Eigen::VectorXd& v) {
  std::vector<int> out;
  for (int i = 0; i < v.size(); ++i)
    if (v(i) != 0.0) out.push_back(i);
  return out;
}

// Joins the states i and j wherever M(i, j) != 0 (M: n x n over the states).
void JoinMatrix(const Eigen::MatrixXd& M, Groups* g) {
  for (int i = 0; i < M.rows(); ++i)
    for (int j = 0; j < M.cols(); ++j)
      if (i != j && M(i, j) != 0.0) g->Join(i, j);
}

bool IsG(const Formula& f, int node) {
  const FormulaNode& x = f.node(node);
  return x.kind == NodeKind::kRelease && f.node(x.left).kind == NodeKind::kFalse;
}

}  // namespace

int Decomposition::coupling() const {
  int c = 0;
  for (const Conjunct& x : conjuncts) c += x.group < 0;
  return c;
}

Decomposition DetectDecomposition(const Problem& pb) {
  Decomposition d;
  const LinearSystem& s = pb.system;
  const int n = s.n(), m = s.m(), p = s.p();
  Groups g(n);
  JoinMatrix(s.A, &g);
  JoinMatrix(s.disturbance, &g);
  JoinMatrix(pb.initial.covariance, &g);
  if (pb.execution.closed_loop()) JoinMatrix(pb.execution.state_weight, &g);
  // Inputs: the states each input moves; a polytope row (or an input weight entry) joins the
  // states of all its inputs.
  std::vector<std::vector<int>> input_states(m);
  for (int j = 0; j < m; ++j) {
    input_states[j] = Support(s.B.col(j));
    if (input_states[j].empty()) {
      d.why_not = "input '" + s.input_names[j] + "' moves no state";
      return d;
    }
    g.JoinAll(input_states[j]);
  }
  auto join_inputs = [&](const std::vector<int>& inputs) {
    for (size_t k = 1; k < inputs.size(); ++k) g.Join(input_states[inputs[0]][0], input_states[inputs[k]][0]);
  };
  for (int r = 0; r < pb.input_bounds.H.rows(); ++r) join_inputs(Support(pb.input_bounds.H.row(r).transpose()));
  if (pb.execution.closed_loop())
    for (int j = 0; j < m; ++j) join_inputs(Support(pb.execution.input_weight.row(j).transpose()));
  // Outputs: the states a row of C measures, and the states its noise expression reads; a
  // constant W's off-diagonal entry joins two outputs.
  std::vector<std::vector<int>> output_states(p);
  for (int r = 0; r < p; ++r) {
    output_states[r] = Support(s.C.row(r).transpose());
    if (s.noise.state_dependent()) {
      std::vector<int> read = s.noise.ExpressionStates(r);
      output_states[r].insert(output_states[r].end(), read.begin(), read.end());
    }
    if (output_states[r].empty()) {
      d.why_not = "output " + std::to_string(r) + " measures no state";
      return d;
    }
    g.JoinAll(output_states[r]);
  }
  if (!s.noise.state_dependent()) {
    const Eigen::MatrixXd W = s.noise.Evaluate(pb.initial.mean);
    for (int r = 0; r < p; ++r)
      for (int q = 0; q < p; ++q)
        if (r != q && W(r, q) != 0.0) g.Join(output_states[r][0], output_states[q][0]);
  }
  // A box predicate is a region of one body: its faces' states are one group (so a robot's x
  // and y, independent in the dynamics, are not planned apart). A half-space over several groups
  // stays an atom over several groups: a coupling.
  for (const Predicate& pred : pb.predicates) {
    if (pred.kind != Predicate::Kind::kBox) continue;
    std::vector<int> states;
    for (int a : pred.atoms)
      for (int i : Support(pb.atoms[a].h)) states.push_back(i);
    g.JoinAll(states);
  }
  // The groups, ordered by their first state.
  std::map<int, int> root_to_group;
  std::vector<int> group_of(n);
  for (int i = 0; i < n; ++i) {
    const int r = g.Find(i);
    auto [it, fresh] = root_to_group.try_emplace(r, static_cast<int>(d.states.size()));
    if (fresh) d.states.emplace_back();
    d.states[it->second].push_back(i);
    group_of[i] = it->second;
  }
  const int k = d.groups();
  if (k < 2) {
    d.why_not = "the dynamics, noise and initial covariance form one block";
    return d;
  }
  d.inputs.assign(k, {});
  d.outputs.assign(k, {});
  for (int j = 0; j < m; ++j) d.inputs[group_of[input_states[j][0]]].push_back(j);
  for (int r = 0; r < p; ++r) d.outputs[group_of[output_states[r][0]]].push_back(r);
  for (int grp = 0; grp < k; ++grp)
    if (d.inputs[grp].empty()) {
      d.why_not = "group of state '" + s.state_names[d.states[grp][0]] + "' has no input";
      return d;
    }

  // The formula: its top-level conjuncts, split further under G where they span groups.
  const Formula& f = pb.formula;
  auto groups_of = [&](int node) {
    std::set<int> out;
    for (const Literal& l : f.LiteralsUnder(node))
      for (int i : Support(pb.atoms[l.atom].h)) out.insert(group_of[i]);
    return out;
  };
  std::function<void(int, bool)> split = [&](int node, bool under_g) {
    const FormulaNode& x = f.node(node);
    if (x.kind == NodeKind::kTrue) return;
    const std::set<int> gs = groups_of(node);
    if (gs.size() > 1 && x.kind == NodeKind::kAnd) {
      split(x.left, under_g);
      split(x.right, under_g);
      return;
    }
    if (gs.size() > 1 && IsG(f, node)) {
      split(x.right, true);
      return;
    }
    Conjunct c;
    c.node = node;
    c.under_g = under_g;
    // A constant `false` (no literals) goes to the first group, whose sub-problem then has no plan.
    c.group = gs.empty() ? 0 : gs.size() == 1 ? *gs.begin() : -1;
    d.conjuncts.push_back(c);
  };
  split(f.root(), false);
  return d;
}

Problem GroupProblem(const Problem& pb, const Decomposition& d, int grp) {
  const std::vector<int>& S = d.states[grp];
  const std::vector<int>& U = d.inputs[grp];
  const std::vector<int>& Y = d.outputs[grp];
  const int n = static_cast<int>(S.size()), m = static_cast<int>(U.size());
  auto sub = [](const Eigen::MatrixXd& M, const std::vector<int>& rows, const std::vector<int>& cols) {
    Eigen::MatrixXd out(rows.size(), cols.size());
    for (size_t i = 0; i < rows.size(); ++i)
      for (size_t j = 0; j < cols.size(); ++j) out(i, j) = M(rows[i], cols[j]);
    return out;
  };
  auto subv = [](const Eigen::VectorXd& v, const std::vector<int>& idx) {
    Eigen::VectorXd out(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) out(i) = v(idx[i]);
    return out;
  };
  std::vector<int> state_index(pb.system.n(), -1), input_index(pb.system.m(), -1);
  for (int i = 0; i < n; ++i) state_index[S[i]] = i;
  for (int j = 0; j < m; ++j) input_index[U[j]] = j;

  Problem out;
  out.source = pb.source;
  out.name = pb.name + " [group " + std::to_string(grp + 1) + "]";
  out.description = pb.description;
  LinearSystem& s = out.system;
  for (int i : S) s.state_names.push_back(pb.system.state_names[i]);
  for (int j : U) s.input_names.push_back(pb.system.input_names[j]);
  s.dt = pb.system.dt;
  s.A = sub(pb.system.A, S, S);
  s.B = sub(pb.system.B, S, U);
  s.C = sub(pb.system.C, Y, S);
  s.disturbance = sub(pb.system.disturbance, S, S);
  if (pb.system.noise.state_dependent()) {
    std::vector<std::string> expressions;
    for (int r : Y) expressions.push_back(pb.system.noise.expressions()[r]);
    s.noise = NoiseModel(expressions, s.state_names, pb.source, "system.noise");
  } else {
    s.noise = NoiseModel(sub(pb.system.noise.Evaluate(pb.initial.mean), Y, Y));
  }
  // Input bounds: the rows over this group's inputs (every row is over one group's inputs).
  InputBounds& ib = out.input_bounds;
  ib.is_box = pb.input_bounds.is_box;
  if (ib.is_box) {
    ib = InputBounds::Box(subv(pb.input_bounds.lower, U), subv(pb.input_bounds.upper, U));
  } else {
    std::vector<int> rows;
    for (int r = 0; r < pb.input_bounds.H.rows(); ++r) {
      bool mine = false;
      for (int j : U) mine = mine || pb.input_bounds.H(r, j) != 0.0;
      if (mine) rows.push_back(r);
    }
    ib.H = sub(pb.input_bounds.H, rows, U);
    ib.c = subv(pb.input_bounds.c, rows);
  }
  out.state_bounds.lower = subv(pb.state_bounds.lower, S);
  out.state_bounds.upper = subv(pb.state_bounds.upper, S);
  out.initial.mean = subv(pb.initial.mean, S);
  out.initial.covariance = sub(pb.initial.covariance, S, S);
  out.eps = pb.eps;
  out.solver = pb.solver;
  out.execution = pb.execution;
  out.execution.state_weight = sub(pb.execution.state_weight, S, S);
  out.execution.input_weight = sub(pb.execution.input_weight, U, U);
  out.execution.gain.reset();
  if (std::optional<LqrController> lqr = SolveLqr(s.A, s.B, out.execution.state_weight, out.execution.input_weight))
    out.execution.gain = lqr->gain;

  // Predicates used by the group's conjuncts, in the original order, with their atoms.
  const Formula& f = pb.formula;
  std::set<int> used_atoms;
  for (const Conjunct& c : d.conjuncts)
    if (c.group == grp)
      for (const Literal& l : f.LiteralsUnder(c.node)) used_atoms.insert(l.atom);
  std::vector<int> atom_map(pb.atoms.size(), -1);
  for (size_t pi = 0; pi < pb.predicates.size(); ++pi) {
    const Predicate& src = pb.predicates[pi];
    bool used = false;
    for (int a : src.atoms) used = used || used_atoms.count(a);
    if (!used) continue;
    Predicate pred;
    pred.name = src.name;
    pred.kind = src.kind;
    pred.eps = src.eps;
    const int index = static_cast<int>(out.predicates.size());
    for (int a : src.atoms) {
      Atom atom = pb.atoms[a];
      atom.h = subv(pb.atoms[a].h, S);
      atom.predicate = index;
      atom_map[a] = static_cast<int>(out.atoms.size());
      pred.atoms.push_back(atom_map[a]);
      out.atoms.push_back(std::move(atom));
    }
    if (src.kind == Predicate::Kind::kBox) {
      pred.box_lower = subv(src.box_lower, S);
      pred.box_upper = subv(src.box_upper, S);
    }
    // As the loader builds them (spec_loader.cc, BuildPredicateNodes).
    int pos = out.formula.True(), neg = out.formula.False();
    for (int a : pred.atoms) {
      pos = out.formula.And(pos, out.formula.Lit({a, false}));
      neg = out.formula.Or(neg, out.formula.Lit({a, true}));
    }
    pred.node = pos;
    pred.negated_node = neg;
    out.predicates.push_back(std::move(pred));
  }
  // The group's formula: its conjuncts' text parsed as the loader parses a spec's formula (so
  // the sub-problem is the spec of the group alone, node for node, when the text is the
  // predicates' names); where the text is not parseable (a conjunct split below a predicate),
  // the conjuncts copied node by node.
  std::vector<std::string> texts;
  for (const Conjunct& c : d.conjuncts)
    if (c.group == grp) texts.push_back(c.under_g ? "G (" + pb.NodeString(c.node) + ")" : pb.NodeString(c.node));
  for (size_t i = 0; i < texts.size(); ++i)
    out.formula_text += texts.size() == 1 ? texts[i] : (i ? " & (" : "(") + texts[i] + ")";
  if (texts.empty()) out.formula_text = "true";
  Formula parsed = out.formula;
  FormulaParseError error;
  auto lookup = [&out](const std::string& name, bool negated, Formula&) {
    const int i = out.PredicateIndex(name);
    if (i < 0) return -1;
    return negated ? out.predicates[i].negated_node : out.predicates[i].node;
  };
  if (ParseFormula(out.formula_text, lookup, &parsed, &error)) {
    out.formula = std::move(parsed);
    return out;
  }
  Formula& sf = out.formula;
  std::map<int, int> copied;
  std::function<int(int)> copy = [&](int node) -> int {
    if (auto it = copied.find(node); it != copied.end()) return it->second;
    const FormulaNode& x = f.node(node);
    int r = -1;
    switch (x.kind) {
      case NodeKind::kTrue: r = sf.True(); break;
      case NodeKind::kFalse: r = sf.False(); break;
      case NodeKind::kLiteral: r = sf.Lit({atom_map.at(x.literal.atom), x.literal.negated}); break;
      case NodeKind::kAnd: r = sf.And(copy(x.left), copy(x.right)); break;
      case NodeKind::kOr: r = sf.Or(copy(x.left), copy(x.right)); break;
      case NodeKind::kUntil: r = sf.Until(copy(x.left), copy(x.right)); break;
      case NodeKind::kRelease: r = sf.Release(copy(x.left), copy(x.right)); break;
    }
    copied[node] = r;
    return r;
  };
  int root = sf.True();
  for (const Conjunct& c : d.conjuncts) {
    if (c.group != grp) continue;
    int node = copy(c.node);
    if (c.under_g) node = sf.Release(sf.False(), node);
    root = sf.And(root, node);
  }
  sf.set_root(root);
  out.formula_text = out.FormulaString();
  return out;
}

}  // namespace idprtl::internal
