#include "sh/sh.hpp"

#include <cmath>

#include "core/math.hpp"

namespace prt {

namespace {
constexpr double kSqrt2 = 1.41421356237309504880;
}  // namespace

void sh_eval_unit(int order, double x, double y, double z, double* out) {
  double qmm = 1.0 / std::sqrt(4.0 * kPi);  // Q_m^m
  double re = 1.0, im = 0.0;                 // (x + i y)^m
  for (int m = 0; m <= order; ++m) {
    if (m > 0) {
      qmm *= -std::sqrt((2.0 * m + 1.0) / (2.0 * m));
      const double r = re * x - im * y;
      im = re * y + im * x;
      re = r;
    }
    const double cm = (m == 0) ? 1.0 : kSqrt2 * re;
    const double sm = kSqrt2 * im;
    double q2 = 0.0, q1 = qmm;  // Q_{l-2}^m, Q_{l-1}^m
    for (int l = m; l <= order; ++l) {
      double q;
      if (l == m) {
        q = qmm;
      } else if (l == m + 1) {
        q = std::sqrt(2.0 * m + 3.0) * z * qmm;
      } else {
        const double l2 = double(l) * l, m2 = double(m) * m, lm1 = double(l - 1) * (l - 1);
        const double a = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        const double b = std::sqrt((lm1 - m2) / (4.0 * lm1 - 1.0));
        q = a * (z * q1 - b * q2);
      }
      if (l > m) {
        q2 = q1;
        q1 = q;
      }
      out[sh_index(l, m)] = q * cm;
      if (m > 0) out[sh_index(l, -m)] = q * sm;
    }
  }
}

std::vector<double> sh_recurrence(int order) {
  std::vector<double> t(2 * size_t(sh_count(order)), 0.0);
  for (int m = 0; m <= order; ++m) {
    for (int l = m; l <= order; ++l) {
      const size_t k = size_t(sh_index(l, m));
      if (l == m) {
        t[2 * k] = (m == 0) ? 1.0 / std::sqrt(4.0 * kPi) : -std::sqrt((2.0 * m + 1.0) / (2.0 * m));
      } else if (l == m + 1) {
        t[2 * k] = std::sqrt(2.0 * m + 3.0);
      } else {
        const double l2 = double(l) * l, m2 = double(m) * m, lm1 = double(l - 1) * (l - 1);
        t[2 * k] = std::sqrt((4.0 * l2 - 1.0) / (l2 - m2));
        t[2 * k + 1] = std::sqrt((lm1 - m2) / (4.0 * lm1 - 1.0));
      }
    }
  }
  return t;
}

double clamped_cosine_band(int l) {
  if (l == 0) return kPi;
  if (l == 1) return 2.0 * kPi / 3.0;
  if (l % 2 == 1) return 0.0;
  // C(l, l/2) / 2^l by a product, so that no factorial overflows at high l.
  double c = 1.0;
  for (int i = 1; i <= l / 2; ++i) c *= double(l / 2 + i) / double(4 * i);
  const double sign = ((l / 2 - 1) % 2 == 0) ? 1.0 : -1.0;
  return 2.0 * kPi * sign / (double(l + 2) * double(l - 1)) * c;
}

}  // namespace prt
