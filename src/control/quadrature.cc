#include "control/quadrature.h"

#include <Eigen/Dense>
#include <array>
#include <cmath>

namespace idprtl::internal {
namespace {

constexpr std::array<int, 6> kOrders = {3, 5, 9, 17, 33, 65};

// The first `count` primes.
const std::vector<int>& Primes(int count) {
  thread_local std::vector<int> primes;
  for (int c = primes.empty() ? 2 : primes.back() + 1; static_cast<int>(primes.size()) < count; ++c) {
    bool prime = true;
    for (int p : primes) {
      if (p * p > c) break;
      if (c % p == 0) {
        prime = false;
        break;
      }
    }
    if (prime) primes.push_back(c);
  }
  return primes;
}

double RadicalInverse(long index, int base) {
  const double inv = 1.0 / base;
  double f = inv, r = 0.0;
  while (index > 0) {
    r += f * static_cast<double>(index % base);
    index /= base;
    f *= inv;
  }
  return r;
}

}  // namespace

HermiteRule MakeGaussHermite(int q) {
  HermiteRule rule;
  if (q == 3) {
    const double node = std::sqrt(3.0);
    rule.nodes = {-node, 0.0, node};
    rule.weights = {1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0};
    return rule;
  }
  // Golub-Welsch: the Jacobi matrix of the probabilists' Hermite polynomials has off-diagonal
  // sqrt(i); its eigenvalues are the nodes, the squared first components the weights.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(q, q);
  for (int i = 1; i < q; ++i) J(i, i - 1) = J(i - 1, i) = std::sqrt(static_cast<double>(i));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  rule.nodes.resize(q);
  rule.weights.resize(q);
  double total = 0.0;
  for (int i = 0; i < q; ++i) {
    rule.nodes[i] = es.eigenvalues()(i);
    rule.weights[i] = es.eigenvectors()(0, i) * es.eigenvectors()(0, i);
    total += rule.weights[i];
  }
  for (double& w : rule.weights) w /= total;
  // Symmetric by construction; make it exactly so (odd moments vanish to rounding).
  for (int i = 0; i < q / 2; ++i) {
    const double x = 0.5 * (rule.nodes[q - 1 - i] - rule.nodes[i]);
    const double w = 0.5 * (rule.weights[i] + rule.weights[q - 1 - i]);
    rule.nodes[i] = -x, rule.nodes[q - 1 - i] = x;
    rule.weights[i] = rule.weights[q - 1 - i] = w;
  }
  if (q % 2 == 1) rule.nodes[q / 2] = 0.0;
  return rule;
}

const HermiteRule& GaussHermite(int q) {
  static const std::array<HermiteRule, kOrders.size()> cached = [] {
    std::array<HermiteRule, kOrders.size()> out;
    for (size_t i = 0; i < kOrders.size(); ++i) out[i] = MakeGaussHermite(kOrders[i]);
    return out;
  }();
  for (size_t i = 0; i < kOrders.size(); ++i)
    if (kOrders[i] == q) return cached[i];
  thread_local HermiteRule other;
  other = MakeGaussHermite(q);
  return other;
}

const std::vector<int>& GaussHermiteOrders() {
  static const std::vector<int> orders(kOrders.begin(), kOrders.end());
  return orders;
}

int ExactGaussHermiteOrder(int degree) {
  for (int q : kOrders)
    if (2 * q - 1 >= degree) return q;
  return 0;
}

double InverseNormalCdf(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double x;
  if (p < kLow || p > 1.0 - kLow) {
    const double q = std::sqrt(-2.0 * std::log(p < kLow ? p : 1.0 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    if (p > 1.0 - kLow) x = -x;
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  // One Halley step on Phi(x) - p.
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * x * x);
  return x - u / (1.0 + 0.5 * x * u);
}

void HaltonNormal(long index, int dims, std::vector<double>* z) {
  const std::vector<int>& primes = Primes(dims);
  z->resize(dims);
  for (int i = 0; i < dims; ++i) (*z)[i] = InverseNormalCdf(RadicalInverse(index, primes[i]));
}

}  // namespace idprtl::internal
