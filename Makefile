# holefill — the two set-up commands of the README are `make demo` and `make test`.
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
PYTHON ?= python3
WHEEL_DIR := target/wheels
DEPS_STAMP := $(VENV)/.deps-installed
BUILD_STAMP := $(VENV)/.wheel-installed
BENCH_STAMP := $(VENV)/.bench-deps-installed
DOC_STAMP := $(VENV)/.doc-deps-installed
# the Python API reference (`make doc`), generated, not committed
PYDOC_DIR := target/doc-python
PYDOC_MODULES := 'import importlib, pkgutil; names = ["holefill_rs"] + [m.name for m in pkgutil.walk_packages( \
	importlib.import_module("holefill_rs").__path__, "holefill_rs.")]; print(" ".join(n for n in names if n != "holefill_rs._core" and ("." not in n \
	or n.rpartition(".")[2] not in getattr(importlib.import_module(n.rpartition(".")[0]), "__all__", [n.rpartition(".")[2]]))))'
# the optional dependency group `bench` of pyproject.toml
BENCH_DEPS := "pymeshlab>=2023.12" "pymeshfix>=0.17" "meshlib>=3.0" "cgal>=6.0" "pyvista>=0.43" "POT>=0.9" \
	"matplotlib>=3.5" "scipy>=1.9"
RUST_SOURCES := $(shell find src -name '*.rs') Cargo.toml pyproject.toml
PY_SOURCES := $(shell find python -name '*.py' -o -name '*.pyi' -o -name '*.pt')

.PHONY: demo test test-rust test-python chromium build bench bench-quick bench-rust bench-all doc clean-build fuzz soak train

## demo: build the wheel in a virtual environment and repair the generated demo mesh into out/
demo: $(BUILD_STAMP)
	$(VENV)/bin/holefill demo out

## test: everything CI runs (Rust tests, wheel build, Python tests)
test: test-rust test-python

test-rust:
	cargo test --release --all-targets -q
	cargo test --release --doc -q

test-python: $(BUILD_STAMP) chromium
	$(PY) -m pytest -q tests

# headless Chromium opens the batch report in tests/test_batch.py (Debian package; quick when present)
chromium:
	@command -v chromium >/dev/null || command -v chromium-browser >/dev/null || \
		{ command -v apt-get >/dev/null && apt-get update -qq && apt-get install -y -qq chromium; } || \
		echo "chromium not installed: the batch report's browser test will be skipped"

build: $(BUILD_STAMP)

$(PY):
	$(PYTHON) -m venv $(VENV)

$(DEPS_STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "maturin>=1.5,<2" "numpy>=1.22" "trimesh>=4.0" "pytest>=7" "hypothesis>=6" "scipy>=1.9" "matplotlib>=3.5" \
		"scikit-image>=0.19" "dask[distributed]>=2023.1" "torch>=2.2" "POT>=0.9"
	touch $@

$(BUILD_STAMP): $(DEPS_STAMP) $(RUST_SOURCES) $(PY_SOURCES)
	rm -rf $(WHEEL_DIR)
	$(VENV)/bin/maturin build --release --quiet --out $(WHEEL_DIR)
	$(PY) -m pip install -q --force-reinstall --no-deps $(WHEEL_DIR)/*.whl
	touch $@

$(BENCH_STAMP): pyproject.toml | $(DEPS_STAMP)
	$(PY) -m pip install -q $(BENCH_DEPS)
	touch $@

## bench: the side-by-side comparison with the peers (regenerates docs/BENCHMARKS.md and its
## plots). Estimated on an idle 2-core machine: 90-120 minutes the first time, about 60 once
## target/bench-cache/peers.json holds the peers' cut-hole rows (holefill's are always measured);
## `make bench-all` adds the criterion benchmarks
bench: $(BUILD_STAMP) $(BENCH_STAMP)
	$(VENV)/bin/holefill bench --out docs --peer-cache target/bench-cache/peers.json --command-label "make bench"

## bench-quick: the comparison's small profile (about 3 minutes), into docs/BENCHMARKS.md too
bench-quick: $(BUILD_STAMP) $(BENCH_STAMP)
	$(VENV)/bin/holefill bench --quick --out docs --command-label "make bench-quick"

## bench-rust: criterion benchmarks of the Rust stages (about 6 minutes from a cold build)
bench-rust:
	cargo bench

bench-all: bench bench-rust

## train: retrain the shipped completion models from ../shared/data/models (recipe in docs/LEARNED.md):
## SU-GAN's 1500 iterations on P1, then from its weights 600 iterations each of MU-GAN (three
## scales, the finest weighted up) and of SU-GAN (P1), the benchmark's fair ablation; about
## 18 + 15 + 8 minutes on 2 busy cores
LEARN_TUNE := --lr 2.5e-4 --lr-halving-every 300 --iterations 600 --init target/learn/sugan-base.pt
train: $(BUILD_STAMP)
	mkdir -p target/learn
	$(VENV)/bin/holefill learn train --data ../shared/data/models --scales 1 --out target/learn/sugan-base.pt \
		--curve docs/learn_curve_sugan.csv
	$(VENV)/bin/holefill learn train --data ../shared/data/models $(LEARN_TUNE) --scales 3 --scale-weighting finest \
		--out python/holefill_rs/learn/mugan.pt --curve docs/learn_curve_mugan_finetune.csv
	$(VENV)/bin/holefill learn train --data ../shared/data/models $(LEARN_TUNE) --scales 1 \
		--out python/holefill_rs/learn/sugan.pt --curve docs/learn_curve_sugan_finetune.csv

## fuzz: fuzzing of the four readers and of fill/clean/repair on arbitrary arrays, FUZZ_SECONDS
## per target. Coverage-guided (the libFuzzer targets of fuzz/, cargo-fuzz) when `cargo +nightly`
## and cargo-fuzz are installed: the seed corpus fuzz/corpus/<target> is read, new inputs go to
## fuzz/target/corpus/<target>, crashes to fuzz/artifacts/<target>/. Otherwise the stable
## mutation fuzzer of tests/fuzz.rs (make test runs it for 8 s per target); crashes go to
## target/fuzz-crashes/. It says which one runs.
FUZZ_SECONDS ?= 300
FUZZ_TARGETS := obj ply stl off arrays
fuzz:
	@if cargo +nightly --version >/dev/null 2>&1 && cargo +nightly fuzz --version >/dev/null 2>&1; then \
	  echo "make fuzz: coverage-guided (cargo-fuzz, libFuzzer), $(FUZZ_SECONDS) s per target: $(FUZZ_TARGETS)"; \
	  for t in $(FUZZ_TARGETS); do \
	    mkdir -p fuzz/target/corpus/$$t && \
	    (cd fuzz && cargo +nightly fuzz run --sanitizer none $$t target/corpus/$$t corpus/$$t -- \
	      -max_total_time=$(FUZZ_SECONDS) -timeout=20 -max_len=4096 -print_final_stats=1) || exit 1; \
	  done; \
	else \
	  echo "make fuzz: cargo +nightly or cargo-fuzz not installed: the mutation fuzzer without coverage feedback (tests/fuzz.rs), $(FUZZ_SECONDS) s per target"; \
	  FUZZ_SECONDS=$(FUZZ_SECONDS) cargo test --release --test fuzz -q -- --nocapture; \
	fi

## soak: SOAK_COUNT hostile generated meshes through fill, clean and repair, every output checked
SOAK_COUNT ?= 10000
soak: $(BUILD_STAMP)
	$(VENV)/bin/holefill soak $(SOAK_COUNT) --seed 1

$(DOC_STAMP): | $(DEPS_STAMP)
	$(PY) -m pip install -q "pdoc>=14"
	touch $@

## doc: the Rust API docs (target/doc, rustdoc warnings as errors) and the Python API reference (target/doc-python) from
## the docstrings and the `_core.pyi` stub; a warning of pdoc fails it (-W error). pdoc is given
## the package and every module whose package lists its names in __all__ (it hides those otherwise),
## except a module whose name its package's __all__ gives to a function (detail.emd, detail.hks), and
## except _core, whose functions are wrapped against panics (pdoc takes them for variables; its
## documented view is the stub python/holefill_rs/_core.pyi)
doc: $(BUILD_STAMP) $(DOC_STAMP)
	RUSTDOCFLAGS="-D warnings" cargo doc --no-deps
	rm -rf $(PYDOC_DIR)
	$(PY) -W error -m pdoc --docformat restructuredtext -o $(PYDOC_DIR) $$($(PY) -c $(PYDOC_MODULES))
	@echo "Python API reference: $(PYDOC_DIR)/index.html"

clean-build:
	rm -rf target $(VENV) out
