// Numbers as text, for messages, CSV cells and reports: the one formatter of the tree.
// std::to_chars throughout: no locale (a daemon under a de_DE locale still writes "1.5"),
// no allocation beyond the returned string. Non-finite values are written "nan", "inf",
// "-inf".
// Pure: the standard library only.
#pragma once

#include <string>

namespace physiod::text {

// The shortest text that reads back to exactly v (std::to_chars without a precision):
// for stored and exported numbers, and for messages that quote an input value.
std::string shortest(double v);
// printf's "%.Nf": `decimals` digits after the point (0 to 17).
std::string fixed(double v, int decimals);
// printf's "%.Ng": `digits` significant digits, trailing zeros dropped (1 to 17).
std::string significant(double v, int digits = 6);

}  // namespace physiod::text
