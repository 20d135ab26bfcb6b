# kinedyn — the front door.  `make demo` runs the main job, `make test` runs every test.
# Both bootstrap a fresh machine: Debian packages (apt-get, when root), the Python venv
# (.venv, pinned requirements.txt), the CMake + Ninja build.  Re-running is incremental.

SHELL        := /bin/bash
PYTHON       ?= python3
VENV         := .venv
PY           := $(VENV)/bin/python
BUILD        ?= build
BUILD_TYPE   ?= RelWithDebInfo
ASAN_BUILD   ?= build-asan
JOBS         ?= $(shell nproc)
CTEST_ARGS   ?=
PYTEST_ARGS  ?=

# ccache (when installed): one cache for every build directory and worktree of the checkout.
export CCACHE_BASEDIR := $(CURDIR)
export CCACHE_NOHASHDIR := 1

APT_PACKAGES := cmake ninja-build g++ pkg-config libglm-dev libeigen3-dev libgtest-dev \
                libbenchmark-dev libprotobuf-dev protobuf-compiler libgrpc++-dev \
                protobuf-compiler-grpc nlohmann-json3-dev python3-venv python3-dev ccache

.PHONY: all deps venv configure build test test-cpp test-python test-asan bench bench-compare \
        demo run lint format clean help web fuzz fuzz-build

all: build

help:
	@echo "make demo         a scripted fight against a local server (out/fight.gif, out/events.jsonl), the kick and squat renderings"
	@echo "make test         build and run every C++ (ctest) and Python (pytest) test"
	@echo "make test-asan    C++ tests under AddressSanitizer + UBSan"
	@echo "make bench        Google Benchmark binaries, JSON under $(BUILD)/bench/"
	@echo "make bench-compare  ours vs Pinocchio (rnea, crba)"
	@echo "make web          build the live viewer's page (clients/web/dist) for kinedyn view"
	@echo "make run          the animation server on 127.0.0.1:50051 (SERVER_ARGS=... for more flags)"
	@echo "make lint / format  clang-format + ruff"
	@echo "make soak         the long impulse storm, then SOAK_MINUTES (30) of 500 characters + 16 subscribers"
	@echo "make fuzz         libFuzzer targets (clang, ASan + UBSan) in $(FUZZ_BUILD), FUZZ_SECONDS=N each"

# ---- bootstrap ---------------------------------------------------------------------------
.stamp:
	@mkdir -p .stamp

.stamp/apt: | .stamp
	@missing=$$(for p in $(APT_PACKAGES); do dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q "install ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "[deps] installing Debian packages:" $$missing; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null || exit 1; \
	  else \
	    echo "[deps] missing Debian packages; run:"; echo "  sudo apt-get install -y $$missing"; exit 1; \
	  fi; \
	fi
	@touch $@

deps: .stamp/apt

$(VENV)/.installed: requirements.txt clients/python/pyproject.toml .stamp/apt
	@test -x $(PY) || { echo "[venv] creating $(VENV)"; $(PYTHON) -m venv $(VENV); }
	@echo "[venv] installing pinned requirements"
	@$(PY) -m pip install -q --upgrade pip >/dev/null
	@$(PY) -m pip install -q -r requirements.txt
	@$(PY) -m pip install -q --no-deps -e clients/python
	@touch $@

venv: $(VENV)/.installed

# ---- build -------------------------------------------------------------------------------
$(BUILD)/build.ninja: $(VENV)/.installed CMakeLists.txt
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DPython_EXECUTABLE=$(abspath $(PY)) -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null

configure: $(BUILD)/build.ninja

build: $(BUILD)/build.ninja
	@cmake --build $(BUILD) -j $(JOBS)

# ---- tests -------------------------------------------------------------------------------
# The C++ tests run a second time under ASan + UBSan (ASAN=0 skips that pass).
ASAN         ?= 1
test: build web .stamp/chromium
	@$(MAKE) --no-print-directory test-cpp test-python $(if $(filter 1,$(ASAN)),test-asan)

test-cpp:
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

test-python:
	@KINEDYN_BUILD_DIR=$(abspath $(BUILD)) $(PY) -m pytest -q tests/python $(PYTEST_ARGS)

$(ASAN_BUILD)/build.ninja: $(VENV)/.installed CMakeLists.txt
	@cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DKINEDYN_SANITIZE=ON \
	  -DKINEDYN_PYTHON=OFF -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null

test-asan: $(ASAN_BUILD)/build.ninja
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	@cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) $(CTEST_ARGS)

# ---- the live viewer (kinedyn view): clients/web built with npm + vite -------------------
# node and npm come with the machine (Debian's nodejs + npm are installed when root if absent);
# Chromium (Debian's) is for the viewer's browser test, which is skipped only when it is absent.
WEB          := clients/web
WEB_SOURCES  := $(WEB)/index.html $(WEB)/vite.config.js $(wildcard $(WEB)/src/*)

.stamp/node: | .stamp
	@command -v npm >/dev/null || { \
	  if [ "$$(id -u)" = 0 ]; then echo "[deps] installing nodejs npm"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nodejs npm >/dev/null || exit 1; \
	  else echo "[deps] npm is missing; run:"; echo "  sudo apt-get install -y nodejs npm"; exit 1; fi; }
	@touch $@

$(WEB)/node_modules/.installed: $(WEB)/package.json $(WEB)/package-lock.json .stamp/node
	@echo "[web] npm ci"
	@cd $(WEB) && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

$(WEB)/dist/index.html: $(WEB)/node_modules/.installed $(WEB_SOURCES)
	@echo "[web] vite build"
	@cd $(WEB) && npx vite build --logLevel warn

web: $(WEB)/dist/index.html

.stamp/chromium: | .stamp
	@if [ -x /usr/bin/chromium ]; then touch $@; \
	elif [ "$$(id -u)" = 0 ]; then echo "[deps] installing chromium (the viewer's browser test)"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null && touch $@; \
	else echo "[deps] no chromium: the viewer's browser test will be skipped (sudo apt-get install -y chromium)"; fi

# ---- benchmarks --------------------------------------------------------------------------
bench: build
	@mkdir -p $(BUILD)/bench
	@for b in $(BUILD)/bench_*; do \
	  [ -x "$$b" ] || continue; name=$$(basename $$b); echo "== $$name"; \
	  $$b --benchmark_out=$(BUILD)/bench/$$name.json --benchmark_out_format=json \
	      --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true \
	      --benchmark_report_aggregates_only=true || exit 1; \
	done

bench-compare: build
	@$(PY) tools/bench_compare.py

# ---- the main job ------------------------------------------------------------------------
demo: build
	@KINEDYN_BUILD_DIR=$(abspath $(BUILD)) $(PY) -m kinedyn.demo --out out

run: build
	@exec $(BUILD)/kinedyn-server --listen 127.0.0.1:50051 $(SERVER_ARGS)

# ---- reliability (docs/RELIABILITY.md): the long impulse storm, then the soak ----------------
# The storm: 100 characters, 10,000 random impulses, forces and loads over a minute.  The soak:
# SOAK_MINUTES (30) at 500 characters, 16 subscribers, random commands (tools/soak.py).
SOAK_MINUTES ?= 30
.PHONY: soak
soak: build
	@mkdir -p out/soak
	@KINEDYN_STORM_CHARACTERS=100 KINEDYN_STORM_COMMANDS=10000 KINEDYN_STORM_SECONDS=60 \
	  KINEDYN_STORM_REPORT=$(abspath out/soak/storm.json) nice -n 10 $(BUILD)/test_impulse_storm
	@KINEDYN_BUILD_DIR=$(abspath $(BUILD)) SOAK_MINUTES=$(SOAK_MINUTES) nice -n 10 $(PY) tools/soak.py --out out/soak
# ---- fuzzing (fuzz/README.md) -------------------------------------------------------------
# clang (Debian's, with libFuzzer) only for this target; build-fuzz holds only the libraries the
# targets link.  Each target runs FUZZ_SECONDS on its corpus: seeds from the shipped files
# (tools/fuzz_seeds.py) plus fuzz/regressions/TARGET, the inputs that once failed.
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_PARSERS := bvh deepmimic_character deepmimic_motion model_json keyframed_action clip_json \
                obj_garment retarget_map
FUZZ_TARGETS ?= $(FUZZ_PARSERS) requests

.stamp/clang: | .stamp
	@command -v clang++ >/dev/null || { \
	  if [ "$$(id -u)" = 0 ]; then echo "[deps] installing clang (make fuzz)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null || exit 1; \
	  else echo "[deps] clang is missing; run:"; echo "  sudo apt-get install -y clang"; exit 1; fi; }
	@touch $@

$(FUZZ_BUILD)/build.ninja: .stamp/apt .stamp/clang CMakeLists.txt fuzz/CMakeLists.txt
	@CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -G Ninja -DKINEDYN_FUZZ=ON -DKINEDYN_PYTHON=OFF \
	  -DKINEDYN_BENCH=OFF -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS_FUZZ="-O1 -gline-tables-only" >/dev/null

fuzz-build: $(FUZZ_BUILD)/build.ninja
	@$(if $(filter-out requests,$(FUZZ_TARGETS)),cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(filter-out fuzz_requests,$(FUZZ_TARGETS:%=fuzz_%)))
	@$(if $(filter requests,$(FUZZ_TARGETS)),cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_requests fuzz_request_seeds)

fuzz: fuzz-build
	@$(PYTHON) tools/fuzz_seeds.py --out $(FUZZ_BUILD)/corpus \
	  $(if $(filter requests,$(FUZZ_TARGETS)),--request-seeds $(FUZZ_BUILD)/fuzz_request_seeds)
	@mkdir -p $(FUZZ_BUILD)/artifacts
	@n=0; for t in $(FUZZ_TARGETS); do \
	  mkdir -p fuzz/regressions/$$t; echo "== fuzz_$$t ($(FUZZ_SECONDS) s)"; \
	  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  $(FUZZ_BUILD)/fuzz_$$t $(FUZZ_BUILD)/corpus/$$t fuzz/regressions/$$t -max_total_time=$(FUZZ_SECONDS) \
	    -timeout=20 -rss_limit_mb=2560 -max_len=65536 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- 2>$(FUZZ_BUILD)/fuzz_$$t.log \
	    || { tail -n 60 $(FUZZ_BUILD)/fuzz_$$t.log; echo "fuzz_$$t FAILED: input in $(FUZZ_BUILD)/artifacts/"; exit 1; }; \
	  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec" $(FUZZ_BUILD)/fuzz_$$t.log | tr '\n' ' '; echo; \
	  n=$$((n + 1)); \
	done; echo "fuzz: $$n passed, 0 failed"

# ---- hygiene -----------------------------------------------------------------------------
# clang-format is a developer tool, not a build or test dependency: Debian's package clang-format.
CLANG_FORMAT_CHECK = command -v clang-format >/dev/null || { echo "[lint] no clang-format; run:"; \
  echo "  sudo apt-get install -y clang-format"; exit 1; }

CXX_SOURCES = $$(git ls-files '*.cpp' '*.hpp' '*.h')

lint: $(VENV)/.installed
	@$(VENV)/bin/ruff check clients tests tools
	@$(CLANG_FORMAT_CHECK)
	@clang-format --dry-run --Werror $(CXX_SOURCES)

format: $(VENV)/.installed
	@$(VENV)/bin/ruff format clients tests tools
	@$(CLANG_FORMAT_CHECK)
	@clang-format -i $(CXX_SOURCES)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) out
