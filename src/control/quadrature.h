#pragma once
// Rules for expectations over a standard normal z ~ N(0, I_k), used by the expected-noise
// recursion (src/control/noise_margin.cc, NoiseMargin::ExpectedNoise; docs/closed_loop.md,
// "How E[W] is taken"):
//
// - Gauss-Hermite rules of order q (probabilists' weight, normalised to 1): exact for
//   polynomials of degree <= 2q - 1 in one variable, and, as a tensor product over k variables,
//   for every polynomial of total degree <= 2q - 1 in any rotation of them. Slow and erratic
//   on a kink (min, max, abs): successive orders can agree while both are 10% off.
// - Halton points mapped through the inverse normal CDF (a quasi-Monte Carlo rule): not exact
//   for anything, but its error falls like about 1/N for any bounded-variation integrand, kinks
//   included, and its points are nested, so doubling N reuses them.

#include <vector>

namespace idprtl::internal {

/// Gauss-Hermite nodes and weights for N(0, 1) (weights sum to 1).
struct HermiteRule {
  std::vector<double> nodes, weights;
};

/// The rule of order q >= 1 (Golub-Welsch; q = 3 is written out: -sqrt 3, 0, sqrt 3 with
/// 1/6, 2/3, 1/6). Orders 3, 5, 9, 17, 33 and 65 are built once and shared (thread-safe);
/// others are built per call.
const HermiteRule& GaussHermite(int q);
HermiteRule MakeGaussHermite(int q);

/// The orders NoiseMargin raises through, in order: 3, 5, 9, 17, 33, 65.
const std::vector<int>& GaussHermiteOrders();

/// The smallest order of GaussHermiteOrders() exact for a polynomial of total degree `degree`
/// (2q - 1 >= degree), or 0 if there is none.
int ExactGaussHermiteOrder(int degree);

/// The inverse of the standard normal CDF on (0, 1) (Acklam's rational approximation and one
/// Halley step: relative error below 1e-13).
double InverseNormalCdf(double p);

/// Point `index` (>= 1) of the Halton sequence in `dims` dimensions (bases: the first `dims`
/// primes), mapped to N(0, I) by InverseNormalCdf: `z` gets `dims` values.
void HaltonNormal(long index, int dims, std::vector<double>* z);

}  // namespace idprtl::internal
