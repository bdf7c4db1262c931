# The two commands of the README: `make demo` and `make test`. Both install what is missing
# (Debian 12, as root or through sudo), configure and build with CMake into build/, then run.
BUILD ?= build
JOBS ?= $(shell nproc)
export POCL_CACHE_DIR ?= $(CURDIR)/$(BUILD)/pocl-cache

.PHONY: all build deps test demo bench clean

all: build

deps:
	@scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

test: deps
	@$(MAKE) --no-print-directory build
	@mkdir -p $(POCL_CACHE_DIR)
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

demo: deps
	@$(MAKE) --no-print-directory build
	@mkdir -p $(POCL_CACHE_DIR)
	@scripts/demo.sh $(BUILD)

bench: deps
	@$(MAKE) --no-print-directory build
	@mkdir -p $(POCL_CACHE_DIR)
	$(BUILD)/bin/bench_project | tee bench/results/project.md
	$(BUILD)/bin/bench_bake | tee bench/results/bake.md
	$(BUILD)/bin/bench_rotate | tee bench/results/rotate.md
	$(BUILD)/bin/bench_exact | tee bench/results/exact.md
	cd $(BUILD) && bin/bench_adaptive | tee $(CURDIR)/bench/results/adaptive.md
	-python3 bench/plot_adaptive.py bench/results/adaptive.csv bench/results/adaptive.png
	-python3 bench/plot_trade.py bench/results/bake_trade.csv bench/results/bake_trade.png
	-python3 bench/window_cost.py | tee bench/results/window_cost.md
	-python3 bench/texels.py | tee bench/results/texels.md

clean:
	rm -rf $(BUILD)
