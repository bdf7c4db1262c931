// OpenCL device enumeration and the selection rule of prt_context_desc::device / PRT_DEVICE
// (after compute::select_backend has taken "host").
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "compute/opencl/runtime.hpp"
#include "core/error.hpp"
#include "common/text.hpp"

namespace prt::cl {

namespace {

std::string device_string(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  if (clGetDeviceInfo(d, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return {};
  std::string s(n, '\0');
  clGetDeviceInfo(d, what, n, s.data(), nullptr);
  s.resize(std::strlen(s.c_str()));
  return s;
}

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  size_t n = 0;
  if (clGetPlatformInfo(p, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return {};
  std::string s(n, '\0');
  clGetPlatformInfo(p, what, n, s.data(), nullptr);
  s.resize(std::strlen(s.c_str()));
  return s;
}

bool is_cpu(cl_device_id d) {
  cl_device_type t = 0;
  clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof t, &t, nullptr);
  return (t & CL_DEVICE_TYPE_CPU) != 0;
}

bool is_gpu(cl_device_id d) {
  cl_device_type t = 0;
  clGetDeviceInfo(d, CL_DEVICE_TYPE, sizeof t, &t, nullptr);
  return (t & CL_DEVICE_TYPE_GPU) != 0;
}

std::string lower(std::string s) {
  s = to_lower(s);
  return s;
}

void copy_field(char* dst, size_t cap, const std::string& src) {
  std::snprintf(dst, cap, "%s", src.c_str());
}

// mkdir -p, then a probe file: "" when `dir` can hold files, else why not.
std::string folder_problem(const std::string& dir) {
  std::string prefix;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/') prefix = "/";
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    prefix += part;
    struct stat st;
    if (::stat(prefix.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) return prefix + " is not a folder";
    } else if (::mkdir(prefix.c_str(), 0777) != 0 && errno != EEXIST) {
      return "cannot create " + prefix + ": " + std::strerror(errno);
    }
    prefix += "/";
  }
  const std::string probe = dir + "/.prt-probe." + std::to_string(long(getpid()));
  std::ofstream f(probe);
  if (!f) return "cannot create files in it: " + std::string(std::strerror(errno));
  f.close();
  std::remove(probe.c_str());
  return {};
}

// Why clGetPlatformIDs found nothing, as far as can be told from outside the ICD loader.
std::string explain_no_device() {
  const char* vendors_env = std::getenv("OCL_ICD_VENDORS");
  const std::string vendors = vendors_env && *vendors_env ? vendors_env : "/etc/OpenCL/vendors";
  bool any_icd = false, pocl = false;
  struct stat vst;
  if (::stat(vendors.c_str(), &vst) == 0 && S_ISREG(vst.st_mode)) {
    any_icd = true;
    pocl = vendors.find("pocl") != std::string::npos;
  } else if (DIR* d = ::opendir(vendors.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".icd") == 0) {
        any_icd = true;
        std::ifstream f(vendors + "/" + name);
        std::string lib;
        std::getline(f, lib);
        if (lower(name + lib).find("pocl") != std::string::npos) pocl = true;
      }
    }
    ::closedir(d);
  }
  if (!any_icd)
    return "no OpenCL device found: no OpenCL driver (ICD) is registered in " + vendors +
           " (install pocl-opencl-icd for the CPU)";
  if (pocl) {
    // PoCL refuses to start without its kernel cache folder (POCL_DEBUG: "Could not create top
    // directory ... for cache").
    const char* env = std::getenv("POCL_CACHE_DIR");
    std::string dir, source;
    if (env && *env) {
      dir = env, source = "POCL_CACHE_DIR";
    } else if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) {
      dir = std::string(xdg) + "/pocl/kcache", source = "$XDG_CACHE_HOME/pocl/kcache";
    } else if (const char* home = std::getenv("HOME"); home && *home) {
      dir = std::string(home) + "/.cache/pocl/kcache", source = "$HOME/.cache/pocl/kcache";
    }
    if (!dir.empty()) {
      const std::string why = folder_problem(dir);
      if (!why.empty())
        return "no OpenCL device found: PoCL cannot use its kernel cache folder " + dir + " (" + source +
               "): " + why + "; set POCL_CACHE_DIR to a writable folder";
    }
  }
  return "no OpenCL device found: the ICDs in " + vendors +
         " report no platform (run clinfo, or set POCL_DEBUG=all for PoCL's reason)";
}

}  // namespace

std::vector<DeviceRef> list_devices() {
  std::vector<DeviceRef> out;
  cl_uint np = 0;
  // No ICD or no platform: an empty list, not an error (CL_PLATFORM_NOT_FOUND_KHR = -1001).
  if (clGetPlatformIDs(0, nullptr, &np) != CL_SUCCESS || np == 0) return out;
  std::vector<cl_platform_id> platforms(np);
  check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");
  for (cl_uint p = 0; p < np; ++p) {
    cl_uint nd = 0;
    if (clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS) continue;
    std::vector<cl_device_id> devices(nd);
    check(clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr),
          "clGetDeviceIDs");
    for (cl_uint d = 0; d < nd; ++d) out.push_back({platforms[p], devices[d], int(p), int(d)});
  }
  return out;
}

void describe(const DeviceRef& ref, prt_device_info* info) {
  info->platform_index = ref.platform_index;
  info->device_index = ref.device_index;
  info->is_cpu = is_cpu(ref.device) ? 1 : 0;
  const std::string ext = device_string(ref.device, CL_DEVICE_EXTENSIONS);
  info->has_fp64 = ext.find("cl_khr_fp64") != std::string::npos ? 1 : 0;
  cl_uint cu = 0;
  clGetDeviceInfo(ref.device, CL_DEVICE_MAX_COMPUTE_UNITS, sizeof cu, &cu, nullptr);
  info->compute_units = int(cu);
  copy_field(info->platform_name, sizeof info->platform_name,
             platform_string(ref.platform, CL_PLATFORM_NAME));
  copy_field(info->device_name, sizeof info->device_name, device_string(ref.device, CL_DEVICE_NAME));
  copy_field(info->device_version, sizeof info->device_version,
             device_string(ref.device, CL_DEVICE_VERSION));
}

DeviceRef select_device(const std::string& spec, const std::string& source) {
  const std::vector<DeviceRef> all = list_devices();
  // The host engine needs no driver: say so, without choosing it silently.
  if (all.empty()) fail(PRT_ERROR_DEVICE, explain_no_device() + " (or set PRT_DEVICE=host to compute on the host)");
  if (spec.empty()) {
    for (const auto& d : all)
      if (is_cpu(d.device)) return d;
    return all.front();
  }
  const std::string want = lower(spec);
  if (want == "cpu" || want == "gpu") {
    for (const auto& d : all)
      if (want == "cpu" ? is_cpu(d.device) : is_gpu(d.device)) return d;
    fail(PRT_ERROR_DEVICE, source + " '" + spec + "': no " + want + " OpenCL device");
  }
  int p = -1, d = -1;
  char tail = 0;
  if (std::sscanf(spec.c_str(), "%d:%d%c", &p, &d, &tail) == 2) {
    for (const auto& r : all)
      if (r.platform_index == p && r.device_index == d) return r;
    fail(PRT_ERROR_DEVICE, source + " '" + spec + "': no OpenCL device " + std::to_string(p) +
                               ":" + std::to_string(d) + " (see `prt info`)");
  }
  for (const auto& r : all) {
    const std::string name = lower(platform_string(r.platform, CL_PLATFORM_NAME) + " / " +
                                   device_string(r.device, CL_DEVICE_NAME));
    if (name.find(want) != std::string::npos) return r;
  }
  fail(PRT_ERROR_DEVICE, source + " '" + spec +
                             "': matches no OpenCL device (use cpu, gpu, P:D or part of a name; "
                             "see `prt info`)");
}

}  // namespace prt::cl
