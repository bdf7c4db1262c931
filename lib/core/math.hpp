// Constants shared by the numerical code.
#pragma once

namespace prt {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace prt
