#include "args.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace prt_apps {

namespace {

bool only_spaces(const char* p) {
  while (*p == ' ' || *p == '\t') ++p;
  return *p == '\0';
}

// The comma-separated items of text; an empty item (or a trailing comma) is one that fails.
std::vector<std::string> items(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!text.empty() && text.back() == ',') out.emplace_back();
  return out;
}

}  // namespace

std::array<float, 3> parse_albedo(const std::string& text, const char* option) {
  const std::string expected = std::string(option) + " '" + text + "': expected R or R,G,B with each in [0, 1]";
  std::vector<float> v;
  for (const std::string& item : items(text)) {
    char* end = nullptr;
    const float f = std::strtof(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || !only_spaces(end) || !(f >= 0.0f && f <= 1.0f))
      throw std::runtime_error(expected);
    v.push_back(f);
  }
  if (v.size() == 1) v = {v[0], v[0], v[0]};
  if (v.size() != 3) throw std::runtime_error(expected);
  return {v[0], v[1], v[2]};
}

std::array<double, 3> parse_vec3(const std::string& text, const char* option) {
  const std::string expected = std::string(option) + " '" + text + "': expected X,Y,Z (three numbers separated by commas)";
  std::vector<double> v;
  for (const std::string& item : items(text)) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || !only_spaces(end) || !std::isfinite(x)) throw std::runtime_error(expected);
    v.push_back(x);
  }
  if (v.size() != 3) throw std::runtime_error(expected);
  return {v[0], v[1], v[2]};
}

CLI::Option* add_device_option(CLI::App* app, std::string& device, const std::string& help) {
  return app->add_option("--device", device, help);
}

}  // namespace prt_apps
