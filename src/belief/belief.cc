#include "idprtl/belief.h"

#include <boost/math/distributions/normal.hpp>
#include <cmath>

#include "idprtl/error.h"

namespace idprtl {

BeliefDynamics::BeliefDynamics(const Problem& problem) : BeliefDynamics(problem.system) {}
BeliefDynamics::BeliefDynamics(const LinearSystem& system) : system_(system) {}

void BeliefDynamics::CovarianceStep(const Eigen::MatrixXd& S, const Eigen::VectorXd& next_mean,
                                    Eigen::MatrixXd* out) const {
  const LinearSystem& s = system_;
  // Prediction G = A S A' + R.
  tmp_.noalias() = s.A * S;
  G_.noalias() = tmp_ * s.A.transpose();
  G_ += s.disturbance;
  // Innovation covariance C G C' + W(m'), factored by Cholesky; M = (C G C' + W)^-1 C G.
  s.noise.Evaluate(next_mean, &W_);
  CG_.noalias() = s.C * G_;
  Eigen::MatrixXd innovation = W_;
  innovation.noalias() += CG_ * s.C.transpose();
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (innovation + innovation.transpose()));
  if (llt.info() != Eigen::Success) {
    // W is validated positive, so this only happens with non-finite numbers upstream.
    throw SpecError("belief", "", "innovation covariance is not positive definite");
  }
  M_ = llt.solve(CG_);  // p x n, K' = M
  // Joseph form: (I - K C) G (I - K C)' + K W K'.
  const int n = s.n();
  IKC_.noalias() = -M_.transpose() * s.C;
  IKC_.diagonal().array() += 1.0;
  tmp_.noalias() = IKC_ * G_;
  out->noalias() = tmp_ * IKC_.transpose();
  tmp_.noalias() = M_.transpose() * W_;
  out->noalias() += tmp_ * M_;
  // Symmetrize.
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double v = 0.5 * ((*out)(i, j) + (*out)(j, i));
      (*out)(i, j) = v;
      (*out)(j, i) = v;
    }
}

void BeliefDynamics::Step(const Belief& b, const Eigen::VectorXd& u, Belief* out) const {
  Eigen::VectorXd next = system_.A * b.mean + system_.B * u;
  Eigen::MatrixXd S;
  CovarianceStep(b.covariance, next, &S);
  out->mean = std::move(next);
  out->covariance = std::move(S);
}

Belief BeliefDynamics::Step(const Belief& b, const Eigen::VectorXd& u) const {
  Belief out;
  Step(b, u, &out);
  return out;
}

double LiteralMargin(const Atom& atom, bool negated, const Eigen::VectorXd& mean,
                     const Eigen::MatrixXd& covariance) {
  const double hm = atom.h.dot(mean);
  const double var = atom.h.dot(covariance * atom.h);
  const double sd = std::sqrt(std::max(0.0, var));
  const double g = negated ? hm - atom.a : atom.a - hm;
  return g - atom.q * sd;
}

double ChanceQuantile(double eps) {
  boost::math::normal_distribution<double> normal(0.0, 1.0);
  return boost::math::quantile(boost::math::complement(normal, eps));
}

bool HoldsAtBelief(const Problem& problem, int node, const Belief& b) {
  return problem.formula.EvaluatePropositional(node, [&](const Literal& l) {
    return LiteralHolds(problem.atoms[l.atom], l.negated, b.mean, b.covariance);
  });
}

bool HoldsAtMean(const Problem& problem, int node, const Eigen::VectorXd& mean) {
  return problem.formula.EvaluatePropositional(node, [&](const Literal& l) {
    const Atom& a = problem.atoms[l.atom];
    const double hm = a.h.dot(mean);
    return l.negated ? hm - a.a > 0.0 : a.a - hm > 0.0;
  });
}

}  // namespace idprtl
