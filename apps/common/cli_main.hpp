// The command-line contract shared by prt, prt-render and prt-view (apps/common): CLI11 parsing,
// --help and --version, and every failure as exit status 1 with one line "NAME: error: MESSAGE" on stderr.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

namespace prt_apps {

// Parses argv into app. Returns -1 when the program should go on, else its exit status: 0
// after --help or --version (CLI11 prints them), 1 after a parse error, which it reports on
// one line (CLI11's message may span several).
inline int parse_args(CLI::App& app, int argc, char** argv, const char* name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --help-all, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string msg = e.what();
    for (char& c : msg)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: error: %s (see %s --help)\n", name, msg.c_str(), name);
    return 1;
  }
  return -1;
}

// Returns body()'s exit status; an exception becomes one line "NAME: error: ..." (its first
// line: an OpenCL build log may follow the message) and exit status 1.
// Whatever went to stdout is checked too: a full disk or /dev/full is exit status 1 and one
// error line naming stdout, never a silent exit 0 after a partial write.
template <class Body>
int run_reporting_errors(const char* name, Body&& body) {
  int status = 1;
  try {
    status = body();
  } catch (const std::exception& e) {
    std::string msg = e.what();
    const size_t nl = msg.find('\n');
    if (nl != std::string::npos) msg.resize(nl);
    std::fprintf(stderr, "%s: error: %s\n", name, msg.c_str());
    return 1;
  }
  errno = 0;
  const bool failed = std::fflush(stdout) != 0 || std::ferror(stdout);
  const int err = errno;
  if (std::fclose(stdout) != 0 || failed) {
    std::fprintf(stderr, "%s: error: stdout: cannot write: %s\n", name, std::strerror(err ? err : errno ? errno : EIO));
    return 1;
  }
  return status;
}

}  // namespace prt_apps
