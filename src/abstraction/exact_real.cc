#include "abstraction/exact_real.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace idprtl::internal {
namespace {

// Decimal digits, least significant first.
using Digits = std::vector<int>;

Digits FromUint(std::uint64_t v) {
  Digits d;
  do {
    d.push_back(static_cast<int>(v % 10));
    v /= 10;
  } while (v != 0);
  return d;
}

void Double(Digits* d) {
  int carry = 0;
  for (int& x : *d) {
    x = 2 * x + carry;
    carry = x / 10;
    x %= 10;
  }
  if (carry) d->push_back(carry);
}

std::string ToText(const Digits& d) { return std::string(d.rbegin(), d.rend()); }

}  // namespace

std::string ExactRationalText(double x) {
  if (!std::isfinite(x)) throw std::invalid_argument("ExactRationalText: not a finite number");
  if (x == 0.0) return "0";
  const bool negative = x < 0;
  int exponent = 0;
  // |x| = fraction * 2^exponent with fraction in [0.5, 1); 2^53 * fraction is an integer.
  const double fraction = std::frexp(std::fabs(x), &exponent);
  std::uint64_t mantissa = static_cast<std::uint64_t>(std::ldexp(fraction, 53));
  exponent -= 53;
  while (exponent < 0 && (mantissa & 1u) == 0) {
    mantissa >>= 1;
    ++exponent;
  }
  Digits numerator = FromUint(mantissa);
  Digits denominator = FromUint(1);
  for (int i = 0; i < exponent; ++i) Double(&numerator);
  for (int i = 0; i < -exponent; ++i) Double(&denominator);
  for (int& c : numerator) c += '0';
  for (int& c : denominator) c += '0';
  std::string text;
  if (negative) text.push_back('-');
  text.append(ToText(numerator));
  if (exponent < 0) {
    text.push_back('/');
    text.append(ToText(denominator));
  }
  return text;
}

}  // namespace idprtl::internal
