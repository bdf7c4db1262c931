// Small text helpers the parsers and writers share: ASCII case and white space, whole-token
// number parsing and %.9g formatting, all locale-independent.
#pragma once

#include <charconv>
#include <string>

namespace prt {

// ASCII lower case (other bytes unchanged).
std::string to_lower(std::string s);

// The C locale's isspace: ' ', \t, \r, \n, \v, \f.
inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// s without leading and trailing is_space characters.
std::string trim(const std::string& s);

// "\"" + s + "\"", for messages.
std::string in_quotes(const std::string& s);

// Parses [b, e), the whole of it, as a double (a leading '+' is accepted, as strtod does).
// False when it is not entirely a number or is out of double's range.
bool parse_double(const char* b, const char* e, double* out);

// Writes v as printf("%.9g") would and returns the end; p must have 24 bytes of room.
inline char* put_g9(char* p, float v) {
  // 9 significant digits: at most "-1.23456789e-38" (15 chars).
  return std::to_chars(p, p + 24, v, std::chars_format::general, 9).ptr;
}
inline char* put_g9(char* p, double v) {
  // %.9g of a double: at most "-1.23456789e-308" (16 chars).
  return std::to_chars(p, p + 24, v, std::chars_format::general, 9).ptr;
}

}  // namespace prt
