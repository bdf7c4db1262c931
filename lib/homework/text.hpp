// The few text helpers the homework's parsers need (lib/homework includes nothing of prt's
// internals, lib/common included).
#pragma once

#include <string>
#include <utility>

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

// The folder and file name of a path ("report.json" is ./report.json, "/x" is / and x).
std::pair<std::string, std::string> split_path(const std::string& path);

// The whole file; Failure PRT_ERROR_IO "<path>: cannot open: <reason>" or "cannot read".
std::string read_file(const std::string& path);

}  // namespace prt::homework
