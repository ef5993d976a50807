#pragma once
// Truth of every literal at every position of one run (the simulate engine and the required
// literals): on a belief (the chance atoms) or on a state (deterministic atoms).

#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <vector>

#include "idprtl/ltl.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

// Truth of every literal at every position: [pos * 2 * atoms + 2 * atom + negated].
class TruthTable {
 public:
  TruthTable(const Problem& pb, int positions)
      : lits_(2 * static_cast<int>(pb.atoms.size())), t_(lits_ * positions, 0) {
    // Box faces have h = +-e_i: their variance h'Sh is S(i, i).
    for (const Atom& a : pb.atoms) {
      Eigen::Index i = 0;
      const bool unit = a.h.cwiseAbs().maxCoeff(&i) == 1.0 && a.h.cwiseAbs().sum() == 1.0;
      axis_.push_back(unit ? static_cast<int>(i) : -1);
    }
  }
  char at(int pos, const Literal& l) const {
    return t_[pos * lits_ + 2 * l.atom + (l.negated ? 1 : 0)];
  }
  template <typename Vec, typename Mat>
  void SetBelief(const Problem& pb, int pos, const Vec& m, const Mat& S) {
    const bool finite = m.allFinite();
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      const Atom& atom = pb.atoms[a];
      double hm, var;
      if (axis_[a] >= 0) {  // a box face: h'm is +-m_i exactly (for finite m), h'Sh is S_ii
        hm = finite ? atom.h(axis_[a]) * m(axis_[a]) : atom.h.dot(m);
        var = S(axis_[a], axis_[a]);
      } else {
        hm = atom.h.dot(m);
        Sh_.noalias() = S * atom.h;
        var = atom.h.dot(Sh_);
      }
      const double sd = std::sqrt(std::max(0.0, var));
      // As LiteralMargin: s (a - h'm) - q sd > 0.
      t_[pos * lits_ + 2 * a] = (atom.a - hm) - atom.q * sd > 0.0;
      t_[pos * lits_ + 2 * a + 1] = (hm - atom.a) - atom.q * sd > 0.0;
    }
  }
  // Deterministic atoms: the chance literal at zero covariance. A box face (h = +-e_i) reads
  // its coordinate: h'x is then that +-x_i exactly (the other terms are zeros), for finite x.
  template <typename Vec>
  void SetState(const Problem& pb, int pos, const Vec& x) {
    const bool finite = x.allFinite();
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      const Atom& atom = pb.atoms[a];
      const double hx = finite && axis_[a] >= 0 ? atom.h(axis_[a]) * x(axis_[a]) : atom.h.dot(x);
      t_[pos * lits_ + 2 * a] = atom.a - hx > 0.0;
      t_[pos * lits_ + 2 * a + 1] = hx - atom.a > 0.0;
    }
  }
  // Truth at position 0 of each node in `nodes` (the root first).
  void Evaluate(const Problem& pb, int positions, std::optional<int> loop,
                const std::vector<int>& nodes, std::vector<char>* holds) const {
    LassoEvaluation ev(pb.formula, positions, loop, LeafLevel::kLiterals, [&](int node, int pos) {
      return at(pos, pb.formula.node(node).literal) != 0;
    });
    holds->resize(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) (*holds)[i] = ev.Holds(nodes[i], 0);
  }

 private:
  int lits_;
  std::vector<char> t_;
  std::vector<int> axis_;
  Eigen::VectorXd Sh_;
};

}  // namespace idprtl::internal
