// Issue 14 sections 1 and 2 for bakes: prt_homework_bake's PRT_ORDER_AUTO (the smallest order
// whose truncation leaves the exit radiance of a sample of vertices within target_error of
// max_order's), the truncation error of a fixed order, and the light's window (`prt bake
// --order auto --target-error E`, `--max-order`, `--window`). docs/lighting.md section 4.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "prt.hpp"
#include "support.hpp"

namespace {

const std::string kStudio = prt_test::source_path("data/env/studio.exr");
const std::string kCornell = prt_test::data_path("meshes/cornell_box.obj");  // 76 vertices: all sampled
const std::string kBunny = prt_test::data_path("meshes/bunny_5k.obj");       // 2501: 16 runs of 16

struct Messages {
  std::vector<std::pair<prt_homework_message, std::string>> got;
  static void on(void* user, prt_homework_message kind, const char* text) {
    static_cast<Messages*>(user)->got.emplace_back(kind, text);
  }
  size_t count(prt_homework_message kind, const std::string& start) const {
    size_t n = 0;
    for (const auto& [k, t] : got) n += k == kind && t.rfind(start, 0) == 0;
    return n;
  }
};

// The relative RMS truncation error of the exit radiance sum_k L_kc T_vk over `vertices` (all
// when empty) at every order n <= max, against order max: the metric of prt_homework.h, computed
// here from a whole bake at order max and the light at order max.
std::vector<double> truncation(const std::vector<float>& T, int channels, const std::vector<double>& L, int max,
                               const std::vector<size_t>& vertices) {
  const size_t coeffs = size_t(prt_sh_count(max)), count = T.size() / (coeffs * size_t(channels));
  std::vector<double> num(size_t(max) + 1, 0.0), partial(num.size());
  double den = 0;
  auto add = [&](size_t v) {
    for (int c = 0; c < 3; ++c) {
      const float* t = T.data() + (v * size_t(channels) + size_t(std::min(c, channels - 1))) * coeffs;
      double sum = 0;
      for (int l = 0; l <= max; ++l) {
        for (int k = l * l; k < (l + 1) * (l + 1); ++k) sum += L[3 * size_t(k) + size_t(c)] * double(t[k]);
        partial[size_t(l)] = sum;
      }
      for (int n = 0; n <= max; ++n) num[size_t(n)] += (partial[size_t(n)] - sum) * (partial[size_t(n)] - sum);
      den += sum * sum;
    }
  };
  if (vertices.empty())
    for (size_t v = 0; v < count; ++v) add(v);
  else
    for (size_t v : vertices) add(v);
  std::vector<double> e(num.size());
  for (size_t n = 0; n < e.size(); ++n) e[n] = std::sqrt(num[n] / den);
  return e;
}

std::vector<double> project(prt::Context& ctx, int order) {
  prt_project_desc p = {sizeof p};
  p.order = order;
  std::vector<double> L(3 * size_t(prt_sh_count(order)));
  prt::check(prt_env_project_file(ctx.get(), kStudio.c_str(), &p, L.data()), ctx.get());
  return L;
}

prt_homework_bake_desc mesh_desc(const std::string& mesh, const prt_test::TempDir& dir, Messages& m) {
  prt_homework_bake_desc d = {sizeof d};
  d.mesh = mesh.c_str();
  d.env = kStudio.c_str();
  d.output_dir = dir.path.c_str();
  d.message = Messages::on;
  d.message_user = &m;
  d.keep = 1;
  return d;
}

}  // namespace

TEST_CASE("An automatic bake order is the smallest whose radiance truncation meets the target", "[order]") {
  prt::Context ctx;
  prt_test::TempDir dir("order-auto");
  const double target = 3e-2;
  for (prt_transport_type type : {PRT_TRANSPORT_UNSHADOWED, PRT_TRANSPORT_SHADOWED}) {
    INFO("type " << type);
    Messages m;
    prt_homework_bake_desc d = mesh_desc(kCornell, dir, m);
    d.order = PRT_ORDER_AUTO;
    d.set = PRT_HOMEWORK_SET_TYPE | PRT_HOMEWORK_SET_TARGET_ERROR;
    d.type = type;
    d.target_error = target;
    std::vector<double> light(3 * size_t(prt_sh_count(16)), NAN);
    d.light = light.data();
    prt::HomeworkBake b = prt::homework_bake(ctx.get(), d);
    const int order = b.result.order;
    REQUIRE(order >= 0);
    REQUIRE(order <= 16);
    CHECK(b.result.truncation_vertices == 76);  // <= 256 vertices: all of them
    CHECK(b.transport.info().order == order);
    CHECK(m.count(PRT_HOMEWORK_MESSAGE_NOTE, "order " + std::to_string(order) + " (auto): ") == 1);
    // The light written is the projection at the chosen order; the rest of the buffer is untouched.
    const std::vector<double> at_order = project(ctx, order);
    for (size_t i = 0; i < at_order.size(); ++i) CHECK(light[i] == at_order[i]);
    for (size_t i = at_order.size(); i < light.size(); ++i) CHECK(std::isnan(light[i]));

    // The oracle: the whole mesh at order 16 with the sample's settings (shadowed: 4096
    // directions, the default sampler and seed 0, so the same numbers; prt_bake_desc's vertex
    // ranges give the rows of the whole bake).
    prt_bake_desc o = {sizeof o};
    o.order = 16;
    o.type = type;
    o.units = PRT_UNITS_GEOMETRIC;
    if (type == PRT_TRANSPORT_SHADOWED) o.samples = 4096;
    int channels = 0;
    const std::vector<float> T = prt_test::bake_floats(ctx.get(), b.scene.get(), o, &channels);
    const std::vector<double> e = truncation(T, channels, project(ctx, 16), 16, {});
    // The same sums in another order: equal to double rounding (1e-9 of an error of ~1e-2).
    CHECK(std::abs(b.result.truncation_error - e[size_t(order)]) <= 1e-9);
    CHECK(e[size_t(order)] <= target);
    if (order > 0) CHECK(e[size_t(order - 1)] > target);  // and no lower order would do
    // The report's metric is a lower bound of the truncation against the infinite series: a
    // smaller order errs more, the reference itself 0.
    CHECK(e[16] == 0);
  }
}

TEST_CASE("The truncation error of a fixed bake order from a 256-vertex sample is the mesh's", "[order]") {
  prt::Context ctx;
  prt_test::TempDir dir("order-sample");
  const std::vector<double> L = project(ctx, 16);
  std::vector<double> full;
  for (int order : {2, 4, 8}) {
    INFO("order " << order);
    Messages m;
    prt_homework_bake_desc d = mesh_desc(kBunny, dir, m);
    d.order = order;
    d.set = PRT_HOMEWORK_SET_TYPE;
    d.type = PRT_TRANSPORT_UNSHADOWED;
    d.max_order = 16;
    prt::HomeworkBake b = prt::homework_bake(ctx.get(), d);
    CHECK(b.result.order == order);
    REQUIRE(b.result.truncation_vertices == 256);
    if (full.empty()) {
      prt_bake_desc o = {sizeof o};
      o.order = 16;
      o.units = PRT_UNITS_GEOMETRIC;
      int channels = 0;
      const std::vector<float> T = prt_test::bake_floats(ctx.get(), b.scene.get(), o, &channels);
      full = truncation(T, channels, L, 16, {});
    }
    INFO("sample " << b.result.truncation_error << ", all 2501 vertices " << full[size_t(order)]);
    // 256 of 2501 vertices in 16 spread runs, a sample of a ratio of sums: measured 9-13% above
    // the whole mesh's at these orders; other samples of 256 (64 runs of 4, 256 single vertices)
    // gave -5% to +14% at order 4 (docs/lighting.md section 4). 20% bounds that spread.
    CHECK(std::abs(b.result.truncation_error / full[size_t(order)] - 1) <= 0.2);
    CHECK(m.count(PRT_HOMEWORK_MESSAGE_NOTE, "order " + std::to_string(order) + ": ") == 1);
  }
  // Not measured at or above max_order, nor without one.
  Messages m;
  prt_homework_bake_desc d = mesh_desc(kCornell, dir, m);
  d.order = 4;
  d.max_order = 4;
  d.set = PRT_HOMEWORK_SET_TYPE;
  d.type = PRT_TRANSPORT_UNSHADOWED;
  prt::HomeworkBake b = prt::homework_bake(ctx.get(), d);
  CHECK(b.result.truncation_error == -1);
  CHECK(b.result.truncation_vertices == 0);
  d.max_order = 0;
  b = prt::homework_bake(ctx.get(), d);
  CHECK(b.result.truncation_error == -1);
  CHECK(m.count(PRT_HOMEWORK_MESSAGE_NOTE, "order 4") == 0);
}

TEST_CASE("A bake's window is the light's: prt bake --window writes prt light --window's light.txt", "[order]") {
  prt_test::TempDir dir("bake-window");
  for (const char* window : {"none", "hann", "lanczos", "nonneg"}) {
    INFO(window);
    const std::string out = dir.file(window);
    const prt_test::RunResult bake = prt_test::run_cli({"bake", "--mesh", kCornell, "--env", kStudio, "--type",
                                                        "unshadowed", "--order", "6", "--window", window, "-o", out,
                                                        "--report", out + "/report.json"});
    INFO(bake.err);
    REQUIRE(bake.exit_code == 0);
    const prt_test::RunResult light =
        prt_test::run_cli({"light", kStudio, "--order", "6", "--window", window, "-o", out + "/expected.txt"});
    REQUIRE(light.exit_code == 0);
    CHECK(prt_test::read_file(out + "/light.txt") == prt_test::read_file(out + "/expected.txt"));
    // studio.exr's sun rings at order 6 (-21% of the maximum): warned with none, which names the
    // option that fixes it; a window chosen is not warned about (prt.h, prt_light_window).
    const bool rings = bake.err.find("prt: warning: ringing: ") != std::string::npos;
    CHECK(rings == (std::string(window) == "none"));
    // No truncation error is measured for a fixed order without --max-order (no note, no cost).
    CHECK(bake.err.find("prt: note: order") == std::string::npos);
    if (std::string(window) == "none") CHECK(bake.err.find("window nonneg removes it") != std::string::npos);
    if (std::string(window) == "none") CHECK(bake.err.find("prt bake --window") != std::string::npos);
    const std::string report = prt_test::read_file(out + "/report.json");
    CHECK(report.find("\"window\": \"" + std::string(window) + "\"") != std::string::npos);
    if (std::string(window) == "hann") CHECK(report.find("\"window_width\": 6,") != std::string::npos);
    if (std::string(window) == "nonneg") CHECK(report.find("\"window_t\": null") == std::string::npos);
  }
}

TEST_CASE("prt bake --order auto reports its order and truncation error, and refuses what it cannot use", "[order][cli]") {
  prt_test::TempDir dir("bake-order-cli");
  const prt_test::RunResult r =
      prt_test::run_cli({"bake", "--mesh", kCornell, "--env", kStudio, "--type", "unshadowed", "--order", "auto",
                         "--target-error", "0.05", "-o", dir.path, "--report", dir.file("report.json")});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string report = prt_test::read_file(dir.file("report.json"));
  CHECK(report.find("\"order_mode\": \"auto\"") != std::string::npos);
  CHECK(report.find("\"truncation_vertices\": 76") != std::string::npos);
  const size_t at = report.find("\"order\": ");
  REQUIRE(at != std::string::npos);
  const int order = std::stoi(report.substr(at + 9));
  CHECK(prt_test::lines_of(prt_test::read_file(dir.file("light.txt"))).size() == size_t((order + 1) * (order + 1)));
  const size_t te = report.find("\"truncation_error\": ");
  REQUIRE(te != std::string::npos);
  CHECK(std::stod(report.substr(te + 20)) <= 0.05);
  CHECK(r.err.find("prt: note: order " + std::to_string(order) + " (auto): ") != std::string::npos);
  CHECK(r.err.find("prt: unshadowed order " + std::to_string(order) + ":") != std::string::npos);

  struct Bad {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Bad> bad = {
      {{"--order", "auto"}, "--order auto needs --target-error"},
      {{"--order", "x"}, "--order: x is neither 0..64 nor auto"},
      {{"--order", "65"}, "--order: 65 is neither 0..64 nor auto"},
      {{"--window", "nonneg", "--window-width", "3"}, "--window-width is for --window hann or lanczos"},
      {{"--window", "box"}, "--window"},
      {{"--max-order", "0"}, "--max-order"},
      {{"--target-error", "0.1"}, "--target-error does not apply to unshadowed transport"},
  };
  for (const Bad& b : bad) {
    std::vector<std::string> args = {"bake", "--mesh", kCornell, "--env", kStudio, "--type", "unshadowed", "-o",
                                     dir.file("bad")};
    args.insert(args.end(), b.args.begin(), b.args.end());
    const prt_test::RunResult e = prt_test::run_cli(args);
    INFO(e.err);
    CHECK(e.exit_code != 0);
    CHECK(e.err.find(b.message) != std::string::npos);
  }
}

TEST_CASE("prt_homework_bake_desc's order, max_order and window are checked, naming the field", "[order]") {
  prt::Context ctx;
  prt_test::TempDir dir("order-desc");
  struct Bad {
    int order, max_order, window;
    double width;
    uint32_t set;
    const char* message;
  };
  const Bad bad[] = {
      {PRT_ORDER_AUTO, 0, 0, 0, 0, "prt_homework_bake_desc.order PRT_ORDER_AUTO needs a target_error"},
      {-2, 0, 0, 0, 0, "prt_homework_bake_desc.order -2 is outside 0..64"},
      {2, 65, 0, 0, 0, "prt_homework_bake_desc.max_order 65 is outside 0..64"},
      {2, 0, 7, 0, 0, "prt_homework_bake_desc.window 7 is not a prt_window"},
      {2, 0, PRT_WINDOW_NONNEG, 2, 0, "prt_homework_bake_desc.window_width is 2.000000 but window nonneg takes no width"},
      {2, 0, PRT_WINDOW_HANN, -1, 0, "prt_homework_bake_desc.window_width is -1.000000 (expected a finite width >= 0"},
      {2, 0, PRT_WINDOW_HANN, NAN, 0, "prt_homework_bake_desc.window_width is nan (expected a finite width >= 0"},
  };
  for (const Bad& b : bad) {
    Messages m;
    prt_homework_bake_desc d = mesh_desc(kCornell, dir, m);
    d.keep = 0;
    d.order = b.order;
    d.max_order = b.max_order;
    std::memcpy(&d.window, &b.window, sizeof d.window);
    d.window_width = b.width;
    d.set = b.set;
    prt_homework_bake_result r = {sizeof r};
    CHECK(prt_homework_bake(ctx.get(), &d, &r) == PRT_ERROR_INVALID_ARGUMENT);
    const std::string e = prt_last_error(ctx.get());
    INFO(e);
    CHECK(e.find(b.message) != std::string::npos);
  }
}
