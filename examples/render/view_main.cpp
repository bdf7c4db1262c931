// prt-view: an interactive GLFW window drawing a bake with the same shaders as prt-render.
// Left drag orbits the camera, the scroll wheel zooms, right drag or the arrow keys turn the
// environment about +y, B toggles the background, +/- change the exposure, space animates the
// environment, R resets, Esc or Q quits. --screenshot FILE draws one frame, saves it and exits.
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "bake.hpp"
#include "cli_main.hpp"  // apps/common
#include "gl.hpp"
#include "image_io.hpp"
#include "options.hpp"
#include "prt.h"
#include "renderer.hpp"

using namespace prt_render;

namespace {

std::string g_glfw_error;
void on_glfw_error(int, const char* msg) { g_glfw_error = msg ? msg : ""; }

GLProc glfw_proc(const char* name) { return reinterpret_cast<GLProc>(glfwGetProcAddress(name)); }

struct Args {
  CommonOptions common;
  std::string screenshot;
};

// An orbit around the target: yaw about +y, pitch above the horizon, distance.
struct Orbit {
  Vec3 target;
  double yaw = 0, pitch = 0, distance = 1;
  Camera base;
  void from(const Camera& c) {
    base = c;
    target = c.target;
    const Vec3 d = c.eye - c.target;
    distance = length(d);
    yaw = std::atan2(d.x, d.z);
    pitch = std::asin(std::clamp(d.y / distance, -1.0, 1.0));
  }
  Camera camera() const {
    Camera c = base;
    c.target = target;
    c.eye = target + Vec3{std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw)} * distance;
    c.up = {0, 1, 0};
    return c;
  }
};

struct State {
  Orbit orbit, initial;
  double env_angle = 0, initial_angle = 0;
  bool background = false, initial_background = false;
  double exposure = 0, initial_exposure = 0;
  bool animate = false;
  bool light_dirty = true;
  bool left = false, right = false;
  double mx = 0, my = 0;
};

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(w, 1); break;
    case GLFW_KEY_LEFT: s.env_angle -= 5; s.light_dirty = true; break;
    case GLFW_KEY_RIGHT: s.env_angle += 5; s.light_dirty = true; break;
    case GLFW_KEY_UP: s.orbit.pitch = std::min(s.orbit.pitch + 0.05, 1.55); break;
    case GLFW_KEY_DOWN: s.orbit.pitch = std::max(s.orbit.pitch - 0.05, -1.55); break;
    case GLFW_KEY_B: s.background = !s.background; break;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD: s.exposure += 0.5; break;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT: s.exposure -= 0.5; break;
    case GLFW_KEY_SPACE: s.animate = !s.animate; break;
    case GLFW_KEY_R:
      s.orbit = s.initial;
      s.env_angle = s.initial_angle;
      s.background = s.initial_background;
      s.exposure = s.initial_exposure;
      s.animate = false;
      s.light_dirty = true;
      break;
    default: break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int) {
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  if (button == GLFW_MOUSE_BUTTON_LEFT) s.left = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_RIGHT) s.right = action == GLFW_PRESS;
  glfwGetCursorPos(w, &s.mx, &s.my);
}

void on_cursor(GLFWwindow* w, double x, double y) {
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  const double dx = x - s.mx, dy = y - s.my;
  s.mx = x;
  s.my = y;
  if (s.left) {
    s.orbit.yaw -= dx * 0.01;
    s.orbit.pitch = std::clamp(s.orbit.pitch + dy * 0.01, -1.55, 1.55);
  }
  if (s.right) {
    s.env_angle += dx * 0.5;
    s.light_dirty = true;
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  State& s = *static_cast<State*>(glfwGetWindowUserPointer(w));
  s.orbit.distance *= std::pow(0.9, dy);
}

struct Glfw {
  GLFWwindow* window = nullptr;
  Glfw(int w, int h, bool visible) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) throw std::runtime_error("cannot open a window: " + g_glfw_error);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 4);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    window = glfwCreateWindow(w, h, "prt-view", nullptr, nullptr);
    if (!window) {
      glfwTerminate();
      throw std::runtime_error("cannot open an OpenGL 3.3 core window: " + g_glfw_error);
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(1);
    load_gl(glfw_proc);
  }
  ~Glfw() {
    if (window) glfwDestroyWindow(window);
#ifndef __SANITIZE_ADDRESS__
    glfwTerminate();
#endif
    // (Under AddressSanitizer the OpenGL driver stays loaded, so that LeakSanitizer can name it
    // in its stacks and the suppressions in gl.cpp apply: glfwTerminate unloads it.)
  }
};

int run(Args& a) {
  finish_inputs(a.common);
  default_size(a.common);
  const Bake bake = load_bake(a.common.inputs);
  for (const std::string& w : bake.warnings) std::fprintf(stderr, "prt-view: warning: %s\n", w.c_str());
  const Camera camera = make_camera(a.common, bake, a.common.width, a.common.height);

  Glfw glfw(a.common.width, a.common.height, a.screenshot.empty());
  State s;
  s.orbit.from(camera);
  s.initial = s.orbit;
  s.env_angle = s.initial_angle = a.common.rotate;
  s.background = s.initial_background = a.common.background;
  s.exposure = s.initial_exposure = a.common.exposure;
  glfwSetWindowUserPointer(glfw.window, &s);
  glfwSetKeyCallback(glfw.window, on_key);
  glfwSetMouseButtonCallback(glfw.window, on_button);
  glfwSetCursorPosCallback(glfw.window, on_cursor);
  glfwSetScrollCallback(glfw.window, on_scroll);

  Renderer renderer(bake, a.common.force_buffer);
  // With --screenshot and the camera given on the command line, draw exactly that camera.
  const bool exact = !a.screenshot.empty();
  double last = glfwGetTime();
  std::string title;
  while (!glfwWindowShouldClose(glfw.window)) {
    const double now = glfwGetTime();
    if (s.animate) {
      s.env_angle += 45.0 * (now - last);
      s.light_dirty = true;
    }
    last = now;
    if (s.light_dirty) {
      s.env_angle = std::fmod(s.env_angle, 360.0);
      renderer.set_light(s.env_angle == 0 ? bake.light : rotate_light_y(bake.light, bake.light_order, s.env_angle));
      s.light_dirty = false;
    }
    int fw = 0, fh = 0;
    glfwGetFramebufferSize(glfw.window, &fw, &fh);
    if (fw > 0 && fh > 0) {
      gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
      DrawOptions o;
      o.background = s.background;
      o.exposure = float(std::pow(2.0, s.exposure));
      o.encode_srgb = true;
      renderer.draw(exact ? camera : s.orbit.camera(), fw, fh, o);
    }
    if (!a.screenshot.empty()) {
      gl.Finish();
      std::vector<uint8_t> bottom_up(size_t(fw) * fh * 3), rgb(bottom_up.size());
      gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
      gl.ReadBuffer(GL_BACK);
      gl.ReadPixels(0, 0, fw, fh, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
      check_gl("reading the window back");
      for (int y = 0; y < fh; ++y)
        std::memcpy(&rgb[size_t(y) * fw * 3], &bottom_up[size_t(fh - 1 - y) * fw * 3], size_t(fw) * 3);
      PendingFiles files;
      files.add(a.screenshot, encode_png(rgb, fw, fh));
      files.commit();
      return 0;
    }
    glfwSwapBuffers(glfw.window);
    char t[160];
    std::snprintf(t, sizeof t, "prt-view: environment %.0f deg, exposure %+.1f EV, order %d%s", s.env_angle,
                  s.exposure, bake.order, renderer.uses_mat3() ? " (mat3)" : "");
    if (title != t) {
      title = t;
      glfwSetWindowTitle(glfw.window, t);
    }
    if (s.animate) glfwPollEvents();
    else glfwWaitEventsTimeout(0.5);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"prt-view: an interactive window drawing a PRT bake (left drag: orbit; scroll: zoom; right drag or "
               "left/right keys: turn the environment; B: background; +/-: exposure; space: animate; R: reset; "
               "Esc/Q: quit)",
               "prt-view"};
  app.set_version_flag("--version", prt_version());
  Args a;
  add_common_options(app, a.common);
  app.add_option("--screenshot", a.screenshot, "Draw one frame into a hidden window, save it as PNG and exit");
  if (const int status = prt_apps::parse_args(app, argc, argv, "prt-view"); status >= 0) return status;
  return prt_apps::run_reporting_errors("prt-view", [&] { return run(a); });
}
