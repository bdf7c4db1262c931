// Band windows for SH lights (docs/lighting.md): a weight w_l per band, L_lm -> w_l L_lm, applied
// after projection, so the projection sums are untouched and window none is the identity.
//   hann     w_l = (1 + cos(pi l / (W+1))) / 2  for l <= W, else 0
//   lanczos  w_l = sinc(pi l / (W+1)) = sin(x)/x for l <= W, else 0   (sigma factors, Sloan 2008)
//   nonneg   w_l = exp(-t l (l+1)), the heat kernel: the smallest t whose reconstruction is
//            non-negative on the check grid (below), found by bisection. Heat flow obeys the
//            minimum principle, so the minimum over the sphere does not decrease as t grows and
//            the bisection finds the weakest such window of this family (the search Sloan,
//            "Deringing Spherical Harmonics", SIGGRAPH Asia 2017 Technical Briefs, does over
//            a window family, here over this one parameter).
// w_0 = 1 for every window: L00 (the light's mean) never changes.
#pragma once

#include <string>
#include <vector>

#include "prt.h"

namespace prt {

// The check grid for order L: R = 8(L+1) rows of polar angle theta_i = pi i / (R-1) (both poles
// included) times C = 2R columns phi_j = 2 pi j / C.
int window_grid_rows(int order);

// Relative tolerance of nonneg: min_c >= -kNonnegTolerance * max_c on the grid, per channel.
constexpr double kNonnegTolerance = 1e-6;
// The ringing warning fires (window none) when min_c < -kRingingWarn * max_c for a channel.
constexpr double kRingingWarn = 0.01;

// Min and max of the reconstruction sum_k w_l(k) L_k Y_k over the grid, per channel; light has
// 3(order+1)^2 values rgb[3k+c], weights order+1 values (NULL: all 1).
struct LightRange {
  double min[3], max[3];
};
LightRange light_range(const double* light, int order, const double* weights);

struct Window {
  std::vector<double> weights;  // w_0..w_order
  double parameter = 0;         // W (hann, lanczos), t (nonneg), 0 (none)
};
// The window for this light (nonneg needs it; the others ignore it). width: W for hann and
// lanczos (0: the order), must be 0 for none and nonneg. Errors name "what" (a field name).
Window make_window(prt_window window, double width, int order, const double* light,
                   const std::string& what = "window_width");

// Checks a window and its width (as make_window) without building it.
void check_window(prt_window window, double width, const std::string& what = "window_width",
                  const std::string& window_what = "window");

// Multiplies band l of light (3(order+1)^2 values) by weights[l].
void apply_window(double* light, int order, const std::vector<double>& weights);

// "" unless the reconstruction of light (unwindowed) dips below -1% of its maximum in a channel;
// else the warning, naming how deep and the window that removes it.
std::string ringing_warning(const double* light, int order);

// Per band l and channel c: energy[3l+c] = sum_m L_lm^2, irradiance[3l+c] = sum_m (A_l L_lm)^2
// with A_l the clamped-cosine weights (sh.hpp). Either may be NULL.
void light_bands(const double* light, int order, double* energy, double* irradiance);

const char* window_name(prt_window w);

}  // namespace prt
