#pragma once
// The one way a double becomes text in a file or a message, independent of the process locale
// (std::to_chars). exact_text is for every value that is read again or quoted (checkpoints, genome
// files, scenes written back, CSV tables, error messages): 17 significant digits, which read back
// to the same bits, so a value printed is the value that ran, and a range such as [0, DBL_MAX]
// prints as "1.7976931348623157e+308", never as 309 digits. rounded_text is for the documented
// shorter columns (trace.csv, grid values as typed). It lives in the ga library because that is
// the lowest std-only library every writer links.
#include <string>

namespace animat::ga {

// The text of printf's "%.17g" in the C locale: "0.5", "0.10000000000000001", "1.0000000000000001e-05",
// "-0", "1.7976931348623157e+308", "inf", "-inf", "nan" (or "-nan"). std::from_chars (or strtod in
// the C locale) reads it back to v bit for bit, the sign of zero included.
std::string exact_text(double v);

// v with `significant_digits` (1-17) significant digits, as "%.<digits>g" in the C locale: "0.5"
// for 0.2 + 3 · 0.1 at 12 digits. Not exact below 17.
std::string rounded_text(double v, int significant_digits);
// The same, appended to `out` (no temporary string: trace.csv writes one per value).
void append_rounded_text(std::string& out, double v, int significant_digits);

}  // namespace animat::ga
