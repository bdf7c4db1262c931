// Elementary functions whose bits do not depend on the CPU: SLEEF's pure-C scalar functions
// (libsleef-dev; Sleef_*d1_u10purec, within 1.0 ULP, no FMA and no dispatch). glibc's libm picks
// an implementation per CPU at load time (__sin_fma, __sin_sse2, ...), and those differ in the
// last bit: 50 M random inputs through sincos, exp, log, pow, atan2 and acos hashed differently
// with glibc.cpu.hwcaps=-AVX2,-FMA than without, and the golden table's double-precision cube
// projections (their texels' solid angles, atan2) changed bytes on a CPU without FMA. Every
// elementary function whose result reaches an output goes through here; sqrt, floor and
// nearbyint are exact in IEEE arithmetic and stay std::.
#pragma once

#include <sleef.h>

namespace prt::pm {

inline double sin(double x) { return Sleef_sind1_u10purec(x); }
inline double cos(double x) { return Sleef_cosd1_u10purec(x); }
inline void sincos(double x, double* s, double* c) {
  const Sleef_double_2 r = Sleef_sincosd1_u10purec(x);
  *s = r.x, *c = r.y;
}
inline double atan2(double y, double x) { return Sleef_atan2d1_u10purec(y, x); }
inline double exp(double x) { return Sleef_expd1_u10purec(x); }
inline double log(double x) { return Sleef_logd1_u10purec(x); }
inline double pow(double x, double y) { return Sleef_powd1_u10purec(x, y); }

}  // namespace prt::pm
