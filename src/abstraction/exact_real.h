#pragma once
// Exact rationals from doubles for Z3 (private to the library; Z3 stays out of public
// headers). A finite double is mantissa * 2^exponent exactly; this writes it as the decimal
// fraction "p/q" so that Z3's real arithmetic sees the very number the spec gave.

#include <z3++.h>

#include <string>

namespace idprtl::internal {

/// The decimal text "p/q" (or "p") of a finite double, exactly. Throws std::invalid_argument
/// for NaN or infinity.
std::string ExactRationalText(double x);

/// The double as an exact Z3 real numeral.
inline z3::expr ExactReal(z3::context& ctx, double x) {
  return ctx.real_val(ExactRationalText(x).c_str());
}

}  // namespace idprtl::internal
