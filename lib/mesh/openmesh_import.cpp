// Driving OpenMesh's readers: one read at a time, omerr/omlog captured (see the quirks in
// openmesh_import.hpp).
#include "mesh/openmesh_import.hpp"

#include <iostream>
#include <mutex>
#include <new>
#include <sstream>

#include <OpenMesh/Core/System/omstream.hh>

#include "core/error.hpp"

namespace prt::mesh_detail {
namespace {

// OpenMesh's readers keep global state; one read at a time.
std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

// Sends omerr/omlog into a buffer for the duration of a read (they go to std::cerr/std::clog by
// default) by swapping their stream buffers; mostream::connect/disconnect are not used, because
// OpenMesh's disconnect() leaks the target it removes.
class OpenMeshLogCapture {
 public:
  OpenMeshLogCapture() {
    omerr().flush();
    omlog().flush();
    old_err_ = omerr().rdbuf(&text_);
    old_log_ = omlog().rdbuf(&text_);
  }
  ~OpenMeshLogCapture() {
    omerr().rdbuf(old_err_);
    omlog().rdbuf(old_log_);
  }
  OpenMeshLogCapture(const OpenMeshLogCapture&) = delete;
  OpenMeshLogCapture& operator=(const OpenMeshLogCapture&) = delete;
  // The first non-empty line of what OpenMesh wrote, trimmed.
  std::string first_line() {
    std::istringstream in(text_.str());
    std::string line;
    while (std::getline(in, line)) {
      const size_t a = line.find_first_not_of(" \t\r");
      if (a == std::string::npos) continue;
      const size_t b = line.find_last_not_of(" \t\r");
      return line.substr(a, b - a + 1);
    }
    return "";
  }

 private:
  std::stringbuf text_;
  std::streambuf* old_err_ = nullptr;
  std::streambuf* old_log_ = nullptr;
};

}  // namespace

void read_with_openmesh(const std::string& path, Recorder& rec, OpenMesh::IO::Options opt,
                        size_t file_size) {
  rec.limit = file_size + 16;
  std::lock_guard<std::mutex> lock(openmesh_mutex());
  OpenMeshLogCapture capture;
  bool ok = false;
  try {
    ok = OpenMesh::IO::IOManager().read(path, rec, opt);
  } catch (const Recorder::TooMany&) {
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh failed): it reads more "
                                     "elements than the file has bytes (corrupt counts)");
  } catch (const std::bad_alloc&) {
    fail(PRT_ERROR_OUT_OF_MEMORY, path + ": cannot read mesh (OpenMesh ran out of memory)");
  } catch (const std::exception& e) {
    fail(PRT_ERROR_BAD_INPUT, path + ": cannot read mesh (OpenMesh failed): " + e.what());
  }
  if (!ok) {
    const std::string why = capture.first_line();
    // "Unsupported Index type for property list: uint" and the like: a valid file OpenMesh
    // does not handle.
    const prt_status status =
        why.compare(0, 11, "Unsupported") == 0 ? PRT_ERROR_UNSUPPORTED : PRT_ERROR_BAD_INPUT;
    fail(status, path + ": cannot read mesh (OpenMesh failed)" + (why.empty() ? "" : ": " + why));
  }
}

}  // namespace prt::mesh_detail
