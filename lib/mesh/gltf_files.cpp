// The files tinygltf may read for a glTF asset (gltf_files.hpp).
#include "mesh/gltf_files.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include "common/read_file.hpp"

namespace prt::mesh_detail {
namespace {

// tinygltf 2.7's decoding of a URI before it looks for the file (its dlib::urldecode: '+' is a
// space, a bad escape a NUL), and its JoinPath: the path it will ask the callbacks for.
std::string tinygltf_path(const std::string& base, const std::string& uri) {
  auto hex = [](unsigned char c) -> unsigned char {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  };
  std::string d;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      d += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      d += char((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      d += uri[i];
    }
  }
  if (base.empty()) return d;
  return base.back() == '/' ? base + d : base + "/" + d;
}

const std::string* checked(const std::string& path, void* user) {
  const GltfFiles& f = *static_cast<const GltfFiles*>(user);
  const auto it = f.allowed.find(path);
  return it == f.allowed.end() ? nullptr : &it->second;
}

bool file_exists(const std::string& path, void* user) {
  const std::string* file = checked(path, user);
  struct stat st;
  return file && ::stat(file->c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string expand_file_path(const std::string& path, void*) { return path; }

bool read_whole(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const std::string* file = checked(path, user);
  if (!file) {
    // Only a URI checked beforehand reaches here; anything else (tinygltf's look in ".") is
    // not read.
    if (err) *err = "not one of the asset's checked references";
    return false;
  }
  std::FILE* fp = std::fopen(file->c_str(), "rb");
  if (!fp) {
    if (err) *err = std::strerror(errno);
    return false;
  }
  std::string bytes;
  const bool ok = read_to_end(fp, bytes);
  const int e = errno;
  std::fclose(fp);
  if (!ok) {
    if (err) *err = std::strerror(e);
    return false;
  }
  out->assign(bytes.begin(), bytes.end());
  return true;
}

bool write_whole(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "prt's glTF reader writes no files";
  return false;
}

}  // namespace

std::string guard_gltf_reads(tinygltf::TinyGLTF& reader, GltfFiles& files, const std::string& path,
                             const std::string& text, const AssetRoot& root) {
  const size_t slash = path.find_last_of('/');
  files.base = slash == std::string::npos ? std::string(".") : slash == 0 ? std::string("/") : path.substr(0, slash);
  files.allowed.clear();
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_object()) {  // else tinygltf reports the JSON error, reading nothing
    for (const char* key : {"buffers", "images"}) {
      const auto list = j.find(key);
      if (list == j.end() || !list->is_array()) continue;
      for (size_t i = 0; i < list->size(); ++i) {
        const nlohmann::json& e = (*list)[i];
        if (!e.is_object()) continue;
        const auto u = e.find("uri");
        if (u == e.end() || !u->is_string()) continue;
        const std::string uri = u->get<std::string>();
        if (is_data_uri(uri)) continue;  // decoded by tinygltf; one it does not know is no file here
        const std::string what = std::string(key).substr(0, std::strlen(key) - 1) + " " + std::to_string(i) + " uri";
        files.allowed[tinygltf_path(files.base, uri)] = resolve_asset_ref(path, root, what, uri, RefKind::uri);
      }
    }
  }
  tinygltf::FsCallbacks cb;
  cb.FileExists = file_exists;
  cb.ExpandFilePath = expand_file_path;
  cb.ReadWholeFile = read_whole;
  cb.WriteWholeFile = write_whole;
  cb.user_data = &files;
  reader.SetFsCallbacks(cb);
  return files.base;
}

}  // namespace prt::mesh_detail
