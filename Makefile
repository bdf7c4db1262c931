# The two commands of the README: `make demo` and `make test`. Both install what is missing
# (Debian 12, as root or through sudo), configure and build with CMake into build/, then run.
# `make demo` installs and builds only what scripts/demo.sh runs (scripts/install-deps.sh demo);
# `make test` adds the tests, the sanitizer, valgrind and fuzz tools and the Python test packages.
BUILD ?= build
JOBS ?= $(shell nproc)
export POCL_CACHE_DIR ?= $(CURDIR)/$(BUILD)/pocl-cache
# What scripts/demo.sh runs: the tool (bin/prt) and the headless renderer (bin/prt-render), with
# libprt under them; not the tests, the benchmarks or prt-view (CMake's target prt_demo).
DEMO_TARGETS = prt_demo

.PHONY: all build deps test demo bench clean

all: build

deps:
	@scripts/install-deps.sh test

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Configured again every time: a build/ that `make demo` configured first had no Catch2 (so no
# tests) and no GLFW (so no prt-view); CMake looks again for what it did not find. No build type
# is given: a new build/ is Release (CMakeLists.txt), an existing one keeps its own.
test: deps
	cmake -S . -B $(BUILD) -DPRT_BUILD_TESTS=ON
	@$(MAKE) --no-print-directory build
	@mkdir -p $(POCL_CACHE_DIR)
	cd $(BUILD) && ctest --output-on-failure --no-tests=error -j $(JOBS)

# Says how long each part took (install, build, run) and the load average it ran under. Configured
# every time too, so that a build/ from before prt_demo existed learns it.
demo:
	@set -e; t0=$$(date +%s); \
	scripts/install-deps.sh demo; t1=$$(date +%s); \
	cmake -S . -B $(BUILD); \
	cmake --build $(BUILD) -j $(JOBS) --target $(DEMO_TARGETS); t2=$$(date +%s); \
	mkdir -p $(POCL_CACHE_DIR); \
	scripts/demo.sh $(BUILD); t3=$$(date +%s); \
	echo "make demo: $$((t3 - t0)) s: install $$((t1 - t0)) s, build $$((t2 - t1)) s, run $$((t3 - t2)) s" \
	     "(load average $$(cut -d' ' -f1-3 /proc/loadavg), $$(nproc) cores)"

bench: deps
	@$(MAKE) --no-print-directory build
	@mkdir -p $(POCL_CACHE_DIR)
	$(BUILD)/bin/bench_project | tee bench/results/project.md
	$(BUILD)/bin/bench_bake | tee bench/results/bake.md
	$(BUILD)/bin/bench_rotate | tee bench/results/rotate.md
	$(BUILD)/bin/bench_exact | tee bench/results/exact.md
	$(BUILD)/bin/bench_interreflect | tee bench/results/interreflect.md
	$(BUILD)/bin/bench_enclosure | tee bench/results/enclosure_latest.md
	-PYTHONPATH=bindings/python PRT_BUILD_DIR=$(CURDIR)/$(BUILD) python3 bench/enclosure_reference.py | tee bench/results/enclosure_reference.md
	cd $(BUILD) && bin/bench_adaptive | tee $(CURDIR)/bench/results/adaptive.md
	cd $(BUILD) && bin/bench_passes $(CURDIR)/tests/data/meshes/teapot_1k.obj $(CURDIR)/tests/data/meshes/bunny_5k.obj $(CURDIR)/tests/data/games202/mary.obj --repeat 3 | tee -a $(CURDIR)/bench/results/adaptive.md
	cd $(BUILD) && bin/bench_passes $(CURDIR)/tests/data/meshes/teapot_1k.obj $(CURDIR)/tests/data/meshes/bunny_5k.obj --bias 40 | tee -a $(CURDIR)/bench/results/adaptive.md
	-python3 bench/plot_adaptive.py bench/results/adaptive.csv bench/results/adaptive.png
	-python3 bench/plot_trade.py bench/results/bake_trade.csv bench/results/bake_trade.png
	-python3 bench/window_cost.py | tee bench/results/window_cost.md
	-python3 bench/texels.py | tee bench/results/texels_vs_vertex.md
	-PYTHONPATH=bindings/python PRT_BUILD_DIR=$(CURDIR)/$(BUILD) python3 bench/seams.py 512 1024 | tee bench/results/seams.md
	-PYTHONPATH=bindings/python PRT_BUILD_DIR=$(CURDIR)/$(BUILD) python3 bench/denoise.py | tee bench/results/denoise.md
	-PYTHONPATH=bindings/python PRT_BUILD_DIR=$(CURDIR)/$(BUILD) python3 bench/denoise_heldout.py | tee bench/results/denoise_heldout.md

clean:
	rm -rf $(BUILD)
