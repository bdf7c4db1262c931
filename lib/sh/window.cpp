#include "sh/window.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "sh/sh.hpp"
#include "core/pmath.hpp"

namespace prt {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string percent(double ratio) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g%%", 100.0 * ratio);
  return b;
}

// The worst min_c / max_c over the channels whose max is positive (0 when none dips below 0),
// and that channel.
double worst_ratio(const LightRange& r, int* channel) {
  double worst = 0;
  for (int c = 0; c < 3; ++c)
    if (r.max[c] > 0 && r.min[c] / r.max[c] < worst) worst = r.min[c] / r.max[c], *channel = c;
  return worst;
}

bool nonnegative(const double* light, int order, double t) {
  std::vector<double> w(order + 1);
  for (int l = 0; l <= order; ++l) w[l] = pm::exp(-t * l * (l + 1.0));
  const LightRange r = light_range(light, order, w.data());
  for (int c = 0; c < 3; ++c)
    if (r.min[c] < -kNonnegTolerance * std::max(r.max[c], 0.0)) return false;
  return true;
}

}  // namespace

int window_grid_rows(int order) { return 8 * (order + 1); }

LightRange light_range(const double* light, int order, const double* weights) {
  const int n = order + 1, rows = window_grid_rows(order), cols = 2 * rows;
  // Per column, cos(m phi) and sin(m phi) for m = 0..order.
  std::vector<double> cs(size_t(cols) * n), sn(size_t(cols) * n);
  for (int j = 0; j < cols; ++j)
    for (int m = 0; m < n; ++m) {
      const double phi = 2.0 * kPi * j / cols;
      cs[size_t(j) * n + m] = pm::cos(m * phi);
      sn[size_t(j) * n + m] = pm::sin(m * phi);
    }
  LightRange r;
  for (int c = 0; c < 3; ++c) r.min[c] = INFINITY, r.max[c] = -INFINITY;
  std::vector<double> y(sh_count(order)), cm(3 * n), sm(3 * n);
  for (int i = 0; i < rows; ++i) {
    const double theta = kPi * i / (rows - 1);
    // Y_lm at phi = 0 is A_lm (m >= 0): Y_l,m = A_lm cos(m phi), Y_l,-m = A_lm sin(m phi).
    sh_eval_unit(order, pm::sin(theta), 0.0, pm::cos(theta), y.data());
    std::fill(cm.begin(), cm.end(), 0.0);
    std::fill(sm.begin(), sm.end(), 0.0);
    for (int l = 0; l <= order; ++l) {
      const double w = weights ? weights[l] : 1.0;
      for (int m = 0; m <= l; ++m) {
        const double a = w * y[sh_index(l, m)];
        for (int c = 0; c < 3; ++c) {
          cm[3 * m + c] += a * light[3 * sh_index(l, m) + c];
          if (m > 0) sm[3 * m + c] += a * light[3 * sh_index(l, -m) + c];
        }
      }
    }
    for (int j = 0; j < cols; ++j) {
      const double* cj = &cs[size_t(j) * n];
      const double* sj = &sn[size_t(j) * n];
      for (int c = 0; c < 3; ++c) {
        double v = 0;
        for (int m = 0; m < n; ++m) v += cm[3 * m + c] * cj[m] + sm[3 * m + c] * sj[m];
        r.min[c] = std::min(r.min[c], v);
        r.max[c] = std::max(r.max[c], v);
      }
    }
  }
  return r;
}

const char* window_name(prt_window w) {
  switch (w) {
    case PRT_WINDOW_NONE: return "none";
    case PRT_WINDOW_HANN: return "hann";
    case PRT_WINDOW_LANCZOS: return "lanczos";
    case PRT_WINDOW_NONNEG: return "nonneg";
  }
  return "?";
}

void check_window(prt_window window, double width, const std::string& what, const std::string& window_what) {
  if (window != PRT_WINDOW_NONE && window != PRT_WINDOW_HANN && window != PRT_WINDOW_LANCZOS &&
      window != PRT_WINDOW_NONNEG)
    fail(PRT_ERROR_INVALID_ARGUMENT, window_what + " " + std::to_string(int(window)) + " is not a prt_window");
  if (!std::isfinite(width) || width < 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, what + " is " + std::to_string(width) + " (expected a finite width >= 0; 0: the order)");
  if ((window == PRT_WINDOW_NONE || window == PRT_WINDOW_NONNEG) && width != 0)
    fail(PRT_ERROR_INVALID_ARGUMENT, what + " is " + std::to_string(width) + " but window " + window_name(window) +
                                         " takes no width (expected 0; only hann and lanczos have one)");
}

Window make_window(prt_window window, double width, int order, const double* light, const std::string& what) {
  check_window(window, width, what);
  Window out;
  out.weights.assign(order + 1, 1.0);
  if (window == PRT_WINDOW_HANN || window == PRT_WINDOW_LANCZOS) {
    const double W = width == 0 ? double(order) : width;
    out.parameter = W;
    for (int l = 1; l <= order; ++l) {
      const double x = kPi * l / (W + 1.0);
      out.weights[l] = l > W ? 0.0 : window == PRT_WINDOW_HANN ? 0.5 * (1.0 + pm::cos(x)) : pm::sin(x) / x;
    }
  } else if (window == PRT_WINDOW_NONNEG) {
    if (!light) fail(PRT_ERROR_INVALID_ARGUMENT, "window nonneg needs the light's coefficients (light is NULL)");
    double t = 0;
    if (!nonnegative(light, order, 0.0)) {
      double lo = 0, hi = 1e-4;
      while (!nonnegative(light, order, hi)) {
        lo = hi, hi *= 2;
        if (hi > 1e3)  // exp(-2000): only L00 is left; it is negative or zero in some channel
          fail(PRT_ERROR_BAD_INPUT, "window nonneg: no heat-kernel window makes this light non-negative "
                                    "(its L00 is not positive in every channel)");
      }
      while (hi - lo > 1e-7 * hi) {
        const double mid = lo > 0 ? std::sqrt(lo * hi) : 0.5 * hi;
        (nonnegative(light, order, mid) ? hi : lo) = mid;
      }
      t = hi;
    }
    out.parameter = t;
    for (int l = 0; l <= order; ++l) out.weights[l] = pm::exp(-t * l * (l + 1.0));
  }
  return out;
}

void apply_window(double* light, int order, const std::vector<double>& weights) {
  for (int l = 0; l <= order; ++l)
    for (int m = -l; m <= l; ++m)
      for (int c = 0; c < 3; ++c) light[3 * sh_index(l, m) + c] *= weights[l];
}

std::string ringing_warning(const double* light, int order) {
  if (order == 0) return {};
  int channel = 0;
  const double worst = worst_ratio(light_range(light, order, nullptr), &channel);
  if (worst >= -kRingingWarn) return {};
  const Window hann = make_window(PRT_WINDOW_HANN, 0, order, light);
  int hc = 0;
  const double hann_worst = worst_ratio(light_range(light, order, hann.weights.data()), &hc);
  const int rows = window_grid_rows(order);
  return "ringing: the order-" + std::to_string(order) + " SH light goes down to " + percent(worst) +
         " of its maximum (channel " + "RGB"[channel] + ", on a " + std::to_string(rows) + "x" +
         std::to_string(2 * rows) + " sphere grid): negative radiance around or opposite a bright source; window " +
         "nonneg removes it (hann " + (hann_worst >= -kNonnegTolerance ? std::string("removes it too")
                                                                       : "leaves " + percent(hann_worst)) +
         ")";
}

void light_bands(const double* light, int order, double* energy, double* irradiance) {
  for (int l = 0; l <= order; ++l) {
    const double a = clamped_cosine_band(l);
    for (int c = 0; c < 3; ++c) {
      double e = 0;
      for (int m = -l; m <= l; ++m) e += light[3 * sh_index(l, m) + c] * light[3 * sh_index(l, m) + c];
      if (energy) energy[3 * l + c] = e;
      if (irradiance) irradiance[3 * l + c] = a * a * e;
    }
  }
}

}  // namespace prt
