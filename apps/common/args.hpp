// Option values shared by prt, prt-render and prt-view (apps/common): --albedo, x,y,z vectors
// and --device. Each parser throws std::runtime_error with the one-line message that
// run_reporting_errors (cli_main.hpp) prints after "NAME: error: ".
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <string>

namespace prt_apps {

// "R" or "R,G,B", each in [0, 1] (parsed as float); "R" is grey. The message names `option`:
// "--albedo 'TEXT': expected R or R,G,B with each in [0, 1]".
std::array<float, 3> parse_albedo(const std::string& text, const char* option = "--albedo");

// "X,Y,Z": three finite numbers separated by commas (spaces around a number are allowed):
// "OPTION 'TEXT': expected X,Y,Z (three numbers separated by commas)".
std::array<double, 3> parse_vec3(const std::string& text, const char* option);

// --device on `app` into `device`: cpu, gpu, P:D or part of its name; "" = the default.
CLI::Option* add_device_option(CLI::App* app, std::string& device, const std::string& help);

}  // namespace prt_apps
