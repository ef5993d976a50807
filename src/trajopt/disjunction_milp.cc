#include "trajopt/disjunction_milp.h"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

namespace idprtl::internal {
namespace {

using Kind = DisjunctionTree::Kind;

int Build(const Formula& f, int node, std::map<int, int>* memo, DisjunctionTree* tree) {
  if (auto it = memo->find(node); it != memo->end()) return it->second;
  const FormulaNode& fn = f.node(node);
  DisjunctionTree::Node out;
  switch (fn.kind) {
    case NodeKind::kTrue: out.kind = Kind::kTrue; break;
    case NodeKind::kFalse: out.kind = Kind::kFalse; break;
    case NodeKind::kLiteral:
      out.kind = Kind::kLiteral;
      out.literal = fn.literal;
      break;
    case NodeKind::kAnd:
    case NodeKind::kOr: {
      out.kind = fn.kind == NodeKind::kAnd ? Kind::kAnd : Kind::kOr;
      // Flatten chains of the same operator into one n-ary node.
      std::vector<int> stack{fn.right, fn.left};
      while (!stack.empty()) {
        const int c = stack.back();
        stack.pop_back();
        if (f.node(c).kind == fn.kind) {
          stack.push_back(f.node(c).right);
          stack.push_back(f.node(c).left);
        } else {
          out.children.push_back(Build(f, c, memo, tree));
        }
      }
      break;
    }
    default: throw std::invalid_argument("MakeDisjunctionTree: node " + std::to_string(node) + " is not propositional");
  }
  tree->nodes.push_back(std::move(out));
  return (*memo)[node] = static_cast<int>(tree->nodes.size()) - 1;
}

}  // namespace

DisjunctionTree MakeDisjunctionTree(const Formula& formula, int node) {
  DisjunctionTree tree;
  std::map<int, int> memo;
  tree.root = Build(formula, node, &memo, &tree);
  return tree;
}

std::vector<int> DisjunctionTree::Conjuncts() const {
  if (nodes[root].kind == Kind::kAnd) return nodes[root].children;
  return {root};
}

int DisjunctionTree::Binaries(int t) const {
  const Node& n = nodes[t];
  int b = n.kind == Kind::kOr ? static_cast<int>(n.children.size()) : 0;
  for (int c : n.children) b += Binaries(c);
  return b;
}

bool TreeHolds(const DisjunctionTree& tree, int t, const std::function<double(const Literal&)>& slack) {
  const DisjunctionTree::Node& n = tree.nodes[t];
  switch (n.kind) {
    case Kind::kTrue: return true;
    case Kind::kFalse: return false;
    case Kind::kLiteral: return slack(n.literal) >= 0.0;
    case Kind::kAnd:
      for (int c : n.children)
        if (!TreeHolds(tree, c, slack)) return false;
      return true;
    case Kind::kOr:
      for (int c : n.children)
        if (TreeHolds(tree, c, slack)) return true;
      return false;
  }
  return false;
}

bool EncodeTree(const DisjunctionTree& tree, int t, int z, const std::function<LiteralRow(const Literal&)>& row_of,
                SparseLp* lp, std::vector<int>* binaries, EncodedNode* out) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const DisjunctionTree::Node& n = tree.nodes[t];
  out->t = t;
  switch (n.kind) {
    case Kind::kTrue: return true;
    case Kind::kFalse: {
      // Never enforced: z = 0 (z < 0: an infeasible row).
      const int row = lp->AddRow(-kInf, z < 0 ? -1.0 : 0.0);
      if (z >= 0) lp->Add(row, z, 1.0);
      return true;
    }
    case Kind::kLiteral: {
      const LiteralRow r = row_of(n.literal);
      double big = 0.0;  // the largest left side over the column bounds
      for (std::size_t i = 0; i < r.cols.size(); ++i) {
        const double v = r.vals[i];
        big += std::max(v * lp->col_lower(r.cols[i]), v * lp->col_upper(r.cols[i]));
      }
      if (z >= 0 && !std::isfinite(big)) return false;
      const double M = z >= 0 ? std::max(0.0, big - r.rhs) : 0.0;
      // sum vals x + M z <= rhs + M: the literal's row when z = 1, slack when z = 0.
      const int row = lp->AddRow(-kInf, r.rhs + M);
      for (std::size_t i = 0; i < r.cols.size(); ++i) lp->Add(row, r.cols[i], r.vals[i]);
      if (z >= 0) lp->Add(row, z, M);
      return true;
    }
    case Kind::kAnd:
      out->kids.resize(n.children.size());
      for (std::size_t i = 0; i < n.children.size(); ++i)
        if (!EncodeTree(tree, n.children[i], z, row_of, lp, binaries, &out->kids[i])) return false;
      return true;
    case Kind::kOr: {
      // sum b_i = z (or 1): exactly one child enforced when the node is.
      const int first = lp->cols(), k = static_cast<int>(n.children.size());
      lp->objective.conservativeResize(first + k);
      lp->col_lower.conservativeResize(first + k);
      lp->col_upper.conservativeResize(first + k);
      const int row = z >= 0 ? lp->AddRow(0.0, 0.0) : lp->AddRow(1.0, 1.0);
      if (z >= 0) lp->Add(row, z, -1.0);
      for (int i = 0; i < k; ++i) {
        lp->objective(first + i) = 0.0;
        lp->col_lower(first + i) = 0.0;
        lp->col_upper(first + i) = 1.0;
        lp->Add(row, first + i, 1.0);
        binaries->push_back(first + i);
        out->binaries.push_back(first + i);
      }
      out->kids.resize(k);
      for (int i = 0; i < k; ++i)
        if (!EncodeTree(tree, n.children[i], first + i, row_of, lp, binaries, &out->kids[i])) return false;
      return true;
    }
  }
  return false;
}

void ChosenLiterals(const DisjunctionTree& tree, const EncodedNode& enc, const Eigen::VectorXd& x,
                    std::vector<Literal>* out) {
  const DisjunctionTree::Node& n = tree.nodes[enc.t];
  switch (n.kind) {
    case Kind::kLiteral: out->push_back(n.literal); return;
    case Kind::kAnd:
      for (const EncodedNode& k : enc.kids) ChosenLiterals(tree, k, x, out);
      return;
    case Kind::kOr: {
      std::size_t best = 0;
      for (std::size_t i = 1; i < enc.binaries.size(); ++i)
        if (x(enc.binaries[i]) > x(enc.binaries[best])) best = i;
      ChosenLiterals(tree, enc.kids[best], x, out);
      return;
    }
    default: return;
  }
}

}  // namespace idprtl::internal
