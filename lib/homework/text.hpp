// The few text helpers the homework's parsers need (lib/homework includes nothing of prt's
// internals, lib/common included).
#pragma once

#include <string>

namespace prt::homework {

// Space, tab, CR, LF, FF or VT.
bool is_space(char c);

// s without leading and trailing blanks (space, tab, CR, LF, FF, VT).
std::string trim(const std::string& s);

// "\"" + s + "\"", for messages.
std::string in_quotes(const std::string& s);

// The whole of [b, e) as a double (a leading '+' accepted); false when it is not all a number or
// is out of double's range.
bool parse_double(const char* b, const char* e, double* out);

// The whole file; Failure PRT_ERROR_IO "<path>: cannot open: <reason>" or "cannot read".
std::string read_file(const std::string& path);

}  // namespace prt::homework
