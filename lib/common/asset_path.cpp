#include "common/asset_path.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "core/error.hpp"

namespace prt {

namespace fs = std::filesystem;

namespace {

// The folder of a path as the OS sees it: "." for a bare file name.
std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string canonical_or_fail(const std::string& dir, const std::string& what) {
  char* real = ::realpath(dir.c_str(), nullptr);
  if (!real) fail(PRT_ERROR_IO, what + "'" + dir + "': " + std::strerror(errno));
  std::string s(real);
  std::free(real);
  return s;
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 3986 scheme: ALPHA *( ALPHA / DIGIT / "+" / "-" / "." ) ":" before any '/', '?' or '#'.
// Empty when the reference has none (a relative reference's first segment has no ':').
std::string scheme_of(const std::string& uri) {
  if (uri.empty() || !std::isalpha(static_cast<unsigned char>(uri[0]))) return std::string();
  for (size_t i = 1; i < uri.size(); ++i) {
    const char c = uri[i];
    if (c == ':') return uri.substr(0, i + 1);
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '+' && c != '-' && c != '.') break;
  }
  return std::string();
}

}  // namespace

bool is_data_uri(const std::string& uri) {
  const std::string s = scheme_of(uri);
  return s.size() == 5 && (s[0] | 0x20) == 'd' && (s[1] | 0x20) == 'a' && (s[2] | 0x20) == 't' &&
         (s[3] | 0x20) == 'a';
}

AssetRoot asset_root(const std::string& asset_path, const std::string& root) {
  AssetRoot r;
  r.given = !root.empty();
  r.folder = r.given ? canonical_or_fail(root, "asset_root ") : canonical_or_fail(folder_of(asset_path), asset_path + ": its folder ");
  return r;
}

std::string resolve_asset_ref(const std::string& asset_path, const AssetRoot& root, const std::string& what,
                              const std::string& ref, RefKind kind) {
  const std::string head = asset_path + ": " + what + " '" + ref + "' ";
  std::string rel = ref;
  if (kind == RefKind::uri) {
    const std::string scheme = scheme_of(ref);
    if (!scheme.empty())
      fail(PRT_ERROR_BAD_INPUT, head + "has scheme '" + scheme +
                                    "' (only data: URIs and paths relative to the asset are read)");
    // glTF URIs are URI-encoded (%20 for a space); '+' is itself (this is not a form).
    rel.clear();
    for (size_t i = 0; i < ref.size(); ++i) {
      if (ref[i] != '%') {
        rel += ref[i];
        continue;
      }
      const int a = i + 2 < ref.size() ? hex(ref[i + 1]) : -1, b = a >= 0 ? hex(ref[i + 2]) : -1;
      if (b < 0) fail(PRT_ERROR_BAD_INPUT, head + "has a bad percent escape at character " + std::to_string(i + 1));
      rel += char(a * 16 + b);
      i += 2;
    }
  }
  if (rel.empty()) fail(PRT_ERROR_BAD_INPUT, head + "is empty");
  if (rel.find('\0') != std::string::npos) fail(PRT_ERROR_BAD_INPUT, head + "has a NUL character");
  if (rel[0] == '/')
    fail(PRT_ERROR_BAD_INPUT, head + "is an absolute path (only paths relative to the asset are read)");
  // Joined to the asset's folder as the OS would (through its symlinks), then every existing
  // part resolved through symlinks and the rest normalised: the file the OS would open.
  std::error_code ec;
  const fs::path joined = fs::path(folder_of(asset_path)) / rel;
  fs::path real = fs::weakly_canonical(fs::absolute(joined, ec), ec);
  if (ec) fail(PRT_ERROR_BAD_INPUT, head + "cannot be resolved: " + ec.message());
  const std::string file = real.string();
  const std::string& top = root.folder;
  const bool inside = top == "/" || (file.size() > top.size() && file.compare(0, top.size(), top) == 0 &&
                                     file[top.size()] == '/');
  if (!inside)
    fail(PRT_ERROR_BAD_INPUT,
         head + "resolves outside " +
             (root.given ? "the asset root " + top
                         : "the asset's folder " + top + " (set asset_root to allow a wider folder)") +
             ": not read");
  return file;
}

}  // namespace prt
