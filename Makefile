# oobleck: make-driven pipeline.
#   make          the demo study (packings -> shear runs -> viscosity table)
#   make test     everything CI runs (installs missing system packages first)
#   make bench    benchmarks (release build), results for BENCHMARKS.md
#   make check-scenes  the N = 500 phi = 0.50/0.55 scenes to strain 5 (long)

CARGO    ?= cargo
SUDO     := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
OUT      ?= data/runs
DEBUG    := target/debug
RELEASE  := target/release
LAUNCH   ?=

.PHONY: all demo deps build build-release test bench check-scenes clean

all: demo

# System libraries the build needs: HDF5 (headers + library for hdf5-metno) and pkg-config.
# A fresh Debian machine with only the Rust toolchain gets them from apt; nothing by hand.
deps:
	@if ! dpkg -s libhdf5-dev >/dev/null 2>&1 || ! command -v pkg-config >/dev/null 2>&1; then \
	  echo "installing libhdf5-dev and pkg-config (apt)"; \
	  $(SUDO) apt-get install -y --no-install-recommends libhdf5-dev pkg-config >/dev/null 2>&1 || \
	  { $(SUDO) apt-get update >/dev/null && $(SUDO) apt-get install -y --no-install-recommends libhdf5-dev pkg-config; }; \
	fi

build: deps
	$(CARGO) build --workspace --bins

build-release: deps
	$(CARGO) build --release --workspace --bins

test: build
	$(CARGO) test --workspace

DEMO := $(OUT)/demo
demo: build-release
	@mkdir -p $(DEMO)
	$(RELEASE)/oobleck-pack --n 500 --phi 0.60 --seed 1 -o $(DEMO)/pack-0.60.h5
	@for phi in 0.40 0.45 0.50; do \
	  $(RELEASE)/oobleck-pack --n 200 --phi $$phi --seed 1 -o $(DEMO)/pack-$$phi.h5 > /dev/null && \
	  echo "phi = $$phi:"; \
	  $(LAUNCH) $(RELEASE)/oobleck-shear --scene data/scenes/demo.toml --packing $(DEMO)/pack-$$phi.h5 --out $(DEMO)/run-$$phi || exit 1; \
	done
	$(RELEASE)/oobleck-viscosity --collect $(DEMO)/run-* --skip-strain 0.2 -o $(DEMO)/flow_curve.parquet --csv $(DEMO)/flow_curve.csv
	@echo "demo results are in $(DEMO)/ (flow curve: $(DEMO)/flow_curve.csv)"

bench: build-release
	bash scripts/bench.sh $(RELEASE)

# Studies: one make fragment each in pipelines/.
include pipelines/common.mk
include $(filter-out pipelines/common.mk,$(wildcard pipelines/*.mk))

clean:
	rm -rf $(OUT)
