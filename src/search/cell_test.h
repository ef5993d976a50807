#pragma once
// A required set (a conjunction of propositional formula nodes) compiled for the search's
// inner loop: the same truth values as HoldsAtBelief / HoldsAtMean / LiteralHolds (belief.h),
// with the same floating-point arithmetic per literal, but without a std::function call per
// literal, and with the box faces' sparse h precomputed. A literal whose mean term is already
// not positive is false whatever its covariance (q >= 0, i.e. eps <= 0.5), so its variance is
// not computed then.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/problem.h"

namespace idprtl::internal {

class CellTest {
 public:
  CellTest() = default;
  CellTest(const Problem& pb, const std::vector<int>& nodes) {
    for (int node : nodes) roots_.push_back(Compile(pb, node));
  }

  /// R holds at N(mean, covariance) (chance atoms), as HoldsAtBelief for every node.
  bool Holds(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance) const {
    for (int r : roots_)
      if (!Eval(r, mean, &covariance)) return false;
    return true;
  }
  /// R holds at the mean with zero covariance, as HoldsAtMean for every node.
  bool HoldsAtMean(const Eigen::VectorXd& mean) const {
    for (int r : roots_)
      if (!Eval(r, mean, nullptr)) return false;
    return true;
  }

 private:
  struct Lit {
    const Eigen::VectorXd* h;
    std::vector<int> nonzero;  // indices with h_i != 0, in increasing order
    double a, q;
    bool negated;
  };
  struct Node {
    NodeKind kind;
    int left = -1, right = -1;  // children (kAnd, kOr), or the literal (kLiteral) in `left`
  };

  int Compile(const Problem& pb, int id) {
    const FormulaNode& f = pb.formula.node(id);
    Node n{f.kind};
    switch (f.kind) {
      case NodeKind::kLiteral: {
        const Atom& atom = pb.atoms[f.literal.atom];
        Lit lit{&atom.h, {}, atom.a, atom.q, f.literal.negated};
        for (Eigen::Index i = 0; i < atom.h.size(); ++i)
          if (atom.h(i) != 0.0) lit.nonzero.push_back(static_cast<int>(i));
        n.left = static_cast<int>(literals_.size());
        literals_.push_back(std::move(lit));
        break;
      }
      case NodeKind::kAnd:
      case NodeKind::kOr:
        n.left = Compile(pb, f.left);
        n.right = Compile(pb, f.right);
        break;
      case NodeKind::kTrue:
      case NodeKind::kFalse:
        break;
      default:
        n.kind = NodeKind::kFalse;  // not propositional: false, as EvaluatePropositional
        break;
    }
    nodes_.push_back(n);
    return static_cast<int>(nodes_.size()) - 1;
  }

  bool Eval(int id, const Eigen::VectorXd& mean, const Eigen::MatrixXd* covariance) const {
    const Node& n = nodes_[id];
    switch (n.kind) {
      case NodeKind::kTrue: return true;
      case NodeKind::kLiteral: return LiteralTrue(literals_[n.left], mean, covariance);
      case NodeKind::kAnd: return Eval(n.left, mean, covariance) && Eval(n.right, mean, covariance);
      case NodeKind::kOr: return Eval(n.left, mean, covariance) || Eval(n.right, mean, covariance);
      default: return false;
    }
  }

  // LiteralMargin(...) > 0 (belief.cc), term by term; HoldsAtMean's test without covariance.
  static bool LiteralTrue(const Lit& l, const Eigen::VectorXd& mean, const Eigen::MatrixXd* S) {
    const double hm = l.h->dot(mean);
    const double g = l.negated ? hm - l.a : l.a - hm;
    if (!S) return g > 0.0;
    if (l.q >= 0.0 && !(g > 0.0)) return false;  // g - q sd <= g <= 0
    const Eigen::VectorXd& h = *l.h;
    double var = 0.0;
    for (int i : l.nonzero) {
      double row = 0.0;
      for (int j : l.nonzero) row += (*S)(i, j) * h(j);
      var += h(i) * row;
    }
    const double sd = std::sqrt(std::max(0.0, var));
    return g - l.q * sd > 0.0;
  }

  std::vector<Node> nodes_;
  std::vector<Lit> literals_;
  std::vector<int> roots_;
};

}  // namespace idprtl::internal
