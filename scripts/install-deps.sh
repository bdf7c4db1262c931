#!/bin/sh
# Installs the Debian 12 packages prt needs, when any is missing. One argument says for what:
#   demo  what `make demo` builds and runs: libprt, the `prt` tool and prt-render (headless
#         OSMesa); nothing for the tests.
#   test  (the default) the demo's set plus what `make test` and CI's later steps need: the
#         tests, the sanitizer, valgrind and fuzz scripts, prt-view, and the Python test packages.
set -e
WHAT=${1:-test}
# The library and the tool: the compiler and CMake; OpenCL (the ICD loader, its headers and
# PoCL's CPU runtime, which brings its own clang-15 and LLVM 15 to compile kernels); Embree for
# rays; OpenMesh, OpenEXR and stb for meshes and images; tinygltf with nlohmann-json3-dev for
# glTF (lib/mesh/gltf.cpp); pugixml for the homework's prt.xml; CLI11 for the tools' options.
# prt-render draws offscreen through OSMesa (libosmesa6-dev) with OpenGL 3.3's glcorearb.h
# (libgl-dev): no display, so no X server. libsleef-dev: elementary functions (sin, atan2, exp,
# ...) with the same bits on every x86-64 CPU, where glibc picks one per CPU (lib/core/pmath.hpp).
DEMO_PKGS="build-essential cmake pkg-config pocl-opencl-icd ocl-icd-opencl-dev opencl-c-headers
      libembree-dev libopenmesh-dev libopenexr-dev libstb-dev libtinygltf-dev nlohmann-json3-dev
      libpugixml-dev libcli11-dev libosmesa6-dev libgl-dev libsleef-dev"
# catch2: the test binary (tests/CMakeLists.txt). libglfw3-dev builds prt-view, whose window
# tests/test_render.cpp opens under xvfb-run (xvfb, xauth). clang and libclang-rt-14-dev build
# the libFuzzer targets for scripts/fuzz-smoke.sh, valgrind runs scripts/valgrind.sh: CI runs
# both after make test. gltfpack remakes the glTF test files (tests/data/gltf/README.md); clinfo
# and opencl-clhpp-headers are for working on the OpenCL side (prt's code includes neither).
# python3 and python3-pip for the Python bindings' tests below (CTest's python_* entries).
# chromium draws prt-render --html's WebGL page headless (WebGL2 on SwiftShader, no GPU, no
# display) for CTest's webgl_page, which is skipped without it; `make demo` writes the page
# without a browser.
TEST_PKGS="catch2 libglfw3-dev xvfb xauth clang libclang-rt-14-dev valgrind gltfpack clinfo
      opencl-clhpp-headers python3 python3-pip chromium"
case "$WHAT" in
  demo) PKGS=$DEMO_PKGS ;;
  test) PKGS="$DEMO_PKGS $TEST_PKGS" ;;
  *) echo "usage: $0 [demo|test]" >&2; exit 2 ;;
esac
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
# dpkg's --force-unsafe-io: no fsync per unpacked file. On a fresh machine the demo's ~380
# packages took 140 s to install with it off and 63 s with it on (13-18 s of that is download),
# the largest part of `make demo`. The cost: a crash or power cut during the install can leave
# zero-length files in the packages being installed (reinstall them). PRT_APT_SAFE_IO=1 keeps
# dpkg's safe default.
UNSAFE_IO="-o Dpkg::Options::=--force-unsafe-io"
[ "${PRT_APT_SAFE_IO:-0}" = 1 ] && UNSAFE_IO=""
if [ -n "$missing" ]; then
  echo "Installing:$missing"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get $UNSAFE_IO install -y -qq --no-install-recommends $missing
fi
[ "$WHAT" = demo ] && exit 0

# The Python bindings' tests: numpy, cffi and pytest for the python3 on PATH (PyPI); trimesh
# for Scene.add_trimesh's and the glTF writer's tests (tests/python/test_albedo.py,
# test_gltf_write.py). The same list as the package's [test] extra (bindings/python/pyproject.toml).
if command -v python3 >/dev/null 2>&1 && ! python3 -c "import numpy, cffi, pytest, trimesh" >/dev/null 2>&1; then
  echo "Installing numpy cffi pytest trimesh for $(command -v python3)"
  python3 -m pip install -q numpy cffi pytest trimesh || PIP_BREAK_SYSTEM_PACKAGES=1 python3 -m pip install -q numpy cffi pytest trimesh
fi
# dask[distributed] for prt.distributed and its tests (tests/python/test_distributed.py: a
# `dask scheduler` and `dask worker` processes on 127.0.0.1).
if command -v python3 >/dev/null 2>&1 && ! python3 -c "import distributed" >/dev/null 2>&1; then
  echo "Installing dask[distributed] for $(command -v python3)"
  python3 -m pip install -q "dask[distributed]" || PIP_BREAK_SYSTEM_PACKAGES=1 python3 -m pip install -q "dask[distributed]"
fi
