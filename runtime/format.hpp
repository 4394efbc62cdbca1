// Number formatting for text meant for people (reports, progress lines, labels): the
// one pair of helpers every cefc tool uses, so equal values print equally everywhere.
// Inputs: a double and a precision. Outputs: the text; never throws.
// Non-finite values print as printf prints them ("nan", "-nan", "inf", "-inf").
#pragma once

#include <string>

namespace cefc::runtime {

/// printf "%.<significant>g": 0.02 -> "0.02", 1e-7 -> "1e-07", 12345.6 (4) -> "1.235e+04".
std::string format_g(double v, int significant = 4);

/// printf "%.<decimals>f": 1.005 (2) -> "1.00" (binary rounding), 3 (1) -> "3.0".
std::string format_fixed(double v, int decimals = 2);

}  // namespace cefc::runtime
