#!/bin/sh
# Installs the Debian 12 packages prt builds and tests with, when any is missing.
set -e
PKGS="build-essential cmake pkg-config pocl-opencl-icd ocl-icd-opencl-dev opencl-c-headers
      opencl-clhpp-headers clinfo libembree-dev libopenmesh-dev libopenexr-dev catch2
      libstb-dev libtinygltf-dev nlohmann-json3-dev gltfpack libpugixml-dev libcli11-dev libosmesa6-dev libgl-dev libglfw3-dev
      xvfb xauth clang libclang-rt-14-dev valgrind"
# libtinygltf-dev and nlohmann-json3-dev read glTF (lib/mesh/gltf.cpp); gltfpack remakes the
# glTF test files (tests/data/gltf/README.md). clang and libclang-rt-14-dev build the libFuzzer targets for scripts/fuzz-smoke.sh, valgrind
# runs scripts/valgrind.sh: CI runs both after make test.
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "Installing:$missing"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# The Python bindings' tests: numpy, cffi and pytest for the python3 on PATH (PyPI); trimesh
# for Scene.add_trimesh's tests (tests/python/test_albedo.py).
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
