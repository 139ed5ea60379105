#pragma once
// The one way a double becomes text in a file or a message: the shortest decimal that reads back
// to the same bits (std::to_chars), independent of the process locale. Every writer of a value
// that is read again (checkpoints, genome files, scenes written back, CSV tables) and every error
// message that quotes a value uses it, so a value printed is the value that ran, and a range such
// as [0, DBL_MAX] prints as "1.7976931348623157e+308", never as 309 digits. It lives in the ga
// library because that is the lowest std-only library every writer links.
#include <string>

namespace animat::ga {

// "0.1", "1e-05", "-2.5", "1.7976931348623157e+308", "inf", "-inf", "nan" (or "-nan"). Reading
// the text back with std::from_chars (or strtod in the C locale) gives v bit for bit, the sign of
// zero included.
std::string exact_text(double v);

}  // namespace animat::ga
