#include "compute/opencl/runtime.hpp"

#include <unistd.h>

#include <cstdlib>
#include <string>

#include "compute/opencl/kernel_files.hpp"
#include "core/error.hpp"

namespace prt::cl {

const char* error_name(cl_int code) {
  switch (code) {
#define PRT_CL_CASE(c) \
  case c:              \
    return #c;
    PRT_CL_CASE(CL_SUCCESS)
    PRT_CL_CASE(CL_DEVICE_NOT_FOUND)
    PRT_CL_CASE(CL_DEVICE_NOT_AVAILABLE)
    PRT_CL_CASE(CL_COMPILER_NOT_AVAILABLE)
    PRT_CL_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
    PRT_CL_CASE(CL_OUT_OF_RESOURCES)
    PRT_CL_CASE(CL_OUT_OF_HOST_MEMORY)
    PRT_CL_CASE(CL_PROFILING_INFO_NOT_AVAILABLE)
    PRT_CL_CASE(CL_MEM_COPY_OVERLAP)
    PRT_CL_CASE(CL_IMAGE_FORMAT_MISMATCH)
    PRT_CL_CASE(CL_IMAGE_FORMAT_NOT_SUPPORTED)
    PRT_CL_CASE(CL_BUILD_PROGRAM_FAILURE)
    PRT_CL_CASE(CL_MAP_FAILURE)
    PRT_CL_CASE(CL_INVALID_VALUE)
    PRT_CL_CASE(CL_INVALID_DEVICE_TYPE)
    PRT_CL_CASE(CL_INVALID_PLATFORM)
    PRT_CL_CASE(CL_INVALID_DEVICE)
    PRT_CL_CASE(CL_INVALID_CONTEXT)
    PRT_CL_CASE(CL_INVALID_QUEUE_PROPERTIES)
    PRT_CL_CASE(CL_INVALID_COMMAND_QUEUE)
    PRT_CL_CASE(CL_INVALID_HOST_PTR)
    PRT_CL_CASE(CL_INVALID_MEM_OBJECT)
    PRT_CL_CASE(CL_INVALID_BINARY)
    PRT_CL_CASE(CL_INVALID_BUILD_OPTIONS)
    PRT_CL_CASE(CL_INVALID_PROGRAM)
    PRT_CL_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
    PRT_CL_CASE(CL_INVALID_KERNEL_NAME)
    PRT_CL_CASE(CL_INVALID_KERNEL_DEFINITION)
    PRT_CL_CASE(CL_INVALID_KERNEL)
    PRT_CL_CASE(CL_INVALID_ARG_INDEX)
    PRT_CL_CASE(CL_INVALID_ARG_VALUE)
    PRT_CL_CASE(CL_INVALID_ARG_SIZE)
    PRT_CL_CASE(CL_INVALID_KERNEL_ARGS)
    PRT_CL_CASE(CL_INVALID_WORK_DIMENSION)
    PRT_CL_CASE(CL_INVALID_WORK_GROUP_SIZE)
    PRT_CL_CASE(CL_INVALID_WORK_ITEM_SIZE)
    PRT_CL_CASE(CL_INVALID_GLOBAL_OFFSET)
    PRT_CL_CASE(CL_INVALID_EVENT_WAIT_LIST)
    PRT_CL_CASE(CL_INVALID_EVENT)
    PRT_CL_CASE(CL_INVALID_OPERATION)
    PRT_CL_CASE(CL_INVALID_BUFFER_SIZE)
    PRT_CL_CASE(CL_INVALID_GLOBAL_WORK_SIZE)
#undef PRT_CL_CASE
    default:
      return "CL_UNKNOWN_ERROR";
  }
}

void check(cl_int code, const char* call) {
  if (code == CL_SUCCESS) return;
  const prt_status s = (code == CL_MEM_OBJECT_ALLOCATION_FAILURE || code == CL_OUT_OF_HOST_MEMORY)
                           ? PRT_ERROR_OUT_OF_MEMORY
                           : PRT_ERROR_DEVICE;
  fail(s, std::string(call) + " failed: " + error_name(code) + " (" + std::to_string(code) + ")");
}

namespace {

std::string build_log(cl_program program, cl_device_id device) {
  size_t n = 0;
  clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
  std::string log(n, '\0');
  if (n) clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log;
}

// An executable `name` in a folder of PATH (or of COMPILER_PATH, where clang's driver also looks).
bool on_path(const std::string& name) {
  for (const char* var : {"COMPILER_PATH", "PATH"}) {
    const char* v = std::getenv(var);
    if (!v) continue;
    std::string list = v;
    size_t start = 0;
    while (start <= list.size()) {
      size_t end = list.find(':', start);
      if (end == std::string::npos) end = list.size();
      const std::string dir = end > start ? list.substr(start, end - start) : ".";
      if (::access((dir + "/" + name).c_str(), X_OK) == 0) return true;
      start = end + 1;
    }
  }
  return false;
}

}  // namespace

Runtime::Runtime(const DeviceRef& device, bool use_fp64) : device_(device) {
  prt_device_info info = {sizeof info};
  describe(device, &info);
  // PoCL links each kernel with the system linker when it first runs it, through clang's driver,
  // and aborts the whole process when there is none: found out here instead.
  if (std::string(info.platform_name).find("Portable Computing Language") != std::string::npos && !on_path("ld"))
    fail(PRT_ERROR_DEVICE, std::string("the OpenCL platform ") + info.platform_name +
                               " (PoCL) links kernels with the linker ld, and there is none on PATH "
                               "(install binutils: apt-get install binutils)");
  has_fp64_ = use_fp64 && info.has_fp64 != 0;
  is_cpu_ = info.is_cpu != 0;

  cl_int err = CL_SUCCESS;
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                         cl_context_properties(device.platform), 0};
  context_ = Context(clCreateContext(props, 1, &device.device, nullptr, nullptr, &err));
  check(err, "clCreateContext");
  queue_ = Queue(clCreateCommandQueue(context_.get(), device.device, 0, &err));
  check(err, "clCreateCommandQueue");

  program_ = build("");
}

Program Runtime::build(const std::string& defines) const {
  // REAL-generic files are instantiated for float (_f) and, on fp64 devices, for double (_d).
  const std::string generic =
      kernel_text("sh.cl") + kernel_text("project.cl") + kernel_text("transport.cl");
  std::string source = kernel_text("common.cl") +
                       "#define REAL float\n#define SUF(name) name##_f\n" + generic +
                       "#undef REAL\n#undef SUF\n";
  if (has_fp64_) source += "#define REAL double\n#define SUF(name) name##_d\n" + generic;
  source += kernel_text("gather.cl");
  const char* src = source.c_str();
  const size_t len = source.size();
  cl_int err = CL_SUCCESS;
  Program program(clCreateProgramWithSource(context_.get(), 1, &src, &len, &err));
  check(err, "clCreateProgramWithSource");
  const std::string options =
      std::string("-cl-std=CL1.2") + (has_fp64_ ? " -DPRT_HAS_FP64=1" : "") + defines;
  err = clBuildProgram(program.get(), 1, &device_.device, options.c_str(), nullptr, nullptr);
  if (err != CL_SUCCESS) {
    prt_device_info info = {sizeof info};
    describe(device_, &info);
    const std::string log = build_log(program.get(), device_.device);
    fail(PRT_ERROR_KERNEL_BUILD, std::string("clBuildProgram failed: ") + error_name(err) + " (" +
                                     std::to_string(err) + ") on " + info.device_name +
                                     " with options '" + options + "'; build log:\n" + log);
  }
  return program;
}

Kernel Runtime::kernel(const char* name, int order) const {
  if (order < 0 || order > kMaxSpecialisedOrder) return kernel(name);
  cl_program program = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = specialised_.find(order);
    if (it == specialised_.end())
      it = specialised_.emplace(order, build(" -DPRT_FIXED_ORDER=" + std::to_string(order))).first;
    program = it->second.get();
  }
  cl_int err = CL_SUCCESS;
  Kernel k(clCreateKernel(program, name, &err));
  check(err, (std::string("clCreateKernel(") + name + ")").c_str());
  return k;
}

Kernel Runtime::kernel(const char* name) const {
  cl_int err = CL_SUCCESS;
  Kernel k(clCreateKernel(program_.get(), name, &err));
  check(err, (std::string("clCreateKernel(") + name + ")").c_str());
  return k;
}

Mem Runtime::buffer(cl_mem_flags flags, size_t bytes, const void* host) const {
  cl_int err = CL_SUCCESS;
  if (host) flags |= CL_MEM_COPY_HOST_PTR;
  Mem m(clCreateBuffer(context_.get(), flags, bytes ? bytes : 1, const_cast<void*>(host), &err));
  check(err, "clCreateBuffer");
  return m;
}

void Runtime::write(const Mem& mem, size_t bytes, const void* src) const {
  check(clEnqueueWriteBuffer(queue_.get(), mem.get(), CL_TRUE, 0, bytes, src, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void Runtime::read(const Mem& mem, size_t bytes, void* dst) const {
  check(clEnqueueReadBuffer(queue_.get(), mem.get(), CL_TRUE, 0, bytes, dst, 0, nullptr, nullptr),
        "clEnqueueReadBuffer");
}

void* Runtime::map_write(const Mem& mem, size_t bytes) const {
  cl_int err = CL_SUCCESS;
  void* p = clEnqueueMapBuffer(queue_.get(), mem.get(), CL_TRUE, CL_MAP_WRITE, 0, bytes ? bytes : 1, 0, nullptr,
                               nullptr, &err);
  check(err, "clEnqueueMapBuffer");
  return p;
}

void Runtime::unmap(const Mem& mem, void* mapped) const {
  check(clEnqueueUnmapMemObject(queue_.get(), mem.get(), mapped, 0, nullptr, nullptr), "clEnqueueUnmapMemObject");
  finish();
}

void Runtime::run(const Kernel& k, size_t global, size_t local) const {
  check(clEnqueueNDRangeKernel(queue_.get(), k.get(), 1, nullptr, &global, local ? &local : nullptr,
                               0, nullptr, nullptr),
        "clEnqueueNDRangeKernel");
}

void Runtime::finish() const { check(clFinish(queue_.get()), "clFinish"); }

}  // namespace prt::cl
