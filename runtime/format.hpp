// Number and time formatting for text (reports, progress lines, labels, summary.json,
// the keystore's XML): the one set of helpers every cefc tool uses, so equal values
// print equally everywhere. Inputs: a double and a precision, or a time_t [s since the
// epoch]. Outputs: the text; never throws. Non-finite values print as printf prints them
// ("nan", "-nan", "inf", "-inf").
#pragma once

#include <ctime>
#include <string>

namespace cefc::runtime {

/// printf "%.<significant>g": 0.02 -> "0.02", 1e-7 -> "1e-07", 12345.6 (4) -> "1.235e+04".
std::string format_g(double v, int significant = 4);

/// printf "%.<decimals>f": 1.005 (2) -> "1.00" (binary rounding), 3 (1) -> "3.0".
std::string format_fixed(double v, int decimals = 2);

/// UTC "YYYY-MM-DDTHH:MM:SSZ" (ISO 8601, the xs:dateTime form): 0 -> "1970-01-01T00:00:00Z".
std::string format_utc(std::time_t t);

}  // namespace cefc::runtime
