# oobleck: make-driven pipeline.
#   make          the demo study (packings -> shear runs -> viscosity table)
#   make test     everything CI runs (installs missing system packages first)
#   make bench    benchmarks (release build), results for BENCHMARKS.md
#   make bench-steady  the cost growth 500 -> 32,000 in steady shear (about 30 min)
#   make check-scenes  the N = 500 phi = 0.50/0.55 scenes to strain 5 (long)
#   make check-lfdem   the LF-DEM compatibility mode against the C++ code's reference series
#                      (pipelines/lfdem.mk; long), tables in docs/lfdem-check-*.md

CARGO    ?= cargo
SUDO     := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
OUT      ?= data/runs
DEBUG    := target/debug
RELEASE  := target/release
LAUNCH   ?=

.PHONY: all demo deps build build-release test bench bench-steady check-scenes check-lfdem clean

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

# The binaries as file targets, out of date when a library or binary source changes, so
# the runs that depend on them rerun after a change of the code (and `make -n` on an
# up-to-date study prints no simulation). cargo decides what to recompile; the binaries
# are touched so that make sees them newer than the sources.
BINARIES := oobleck-pack oobleck-shear oobleck-viscosity oobleck-plot oobleck-rdf oobleck-order oobleck-chains oobleck-export oobleck-accuracy
SOURCES  := $(shell find tools -path '*/src/*' -name '*.rs') Cargo.toml Cargo.lock $(wildcard tools/*/Cargo.toml)
$(addprefix $(DEBUG)/,$(BINARIES)) &: $(SOURCES) | deps
	$(CARGO) build --workspace --bins
	@touch $(addprefix $(DEBUG)/,$(BINARIES))
$(addprefix $(RELEASE)/,$(BINARIES)) &: $(SOURCES) | deps
	$(CARGO) build --release --workspace --bins
	@touch $(addprefix $(RELEASE)/,$(BINARIES))

test: build
	$(CARGO) test --workspace

include pipelines/common.mk

# The demo study (`make`): four volume fractions at N = 200, strain 0.5, then the viscosity
# table and the flow-curve plot. It uses the dev-profile binaries that `make test` builds too
# (optimised: opt-level 2, dependencies 3), so a clean clone needs one build, not two.
# Every stage is a file target: a second `make` does nothing.
DEMO      := $(OUT)/demo
DEMO_PHI  ?= 0.40 0.45 0.50 0.55
DEMO_RUNS := $(foreach phi,$(DEMO_PHI),$(DEMO)/run-$(phi))


$(foreach phi,$(DEMO_PHI),$(eval $(call packing_rule_with,$(DEBUG),$(DEMO)/pack-$(phi).h5,200,$(phi),1)))
$(foreach phi,$(DEMO_PHI),$(eval $(call shear_run_with,$(DEBUG),$(DEMO)/run-$(phi),data/scenes/demo.toml,$(DEMO)/pack-$(phi).h5,)))

$(DEMO)/flow_curve.parquet: $(addsuffix /final.h5,$(DEMO_RUNS)) $(DEBUG)/oobleck-viscosity
	$(DEBUG)/oobleck-viscosity --collect $(DEMO_RUNS) --skip-strain 0.2 -o $@ --csv $(DEMO)/flow_curve.csv | tail -n 2
$(DEMO)/flow_curve.png: $(DEMO)/flow_curve.parquet $(DEBUG)/oobleck-plot
	$(DEBUG)/oobleck-plot flow-curve $< --x phi --linear-x --y eta_r -o $@

demo: $(DEMO)/flow_curve.png
	@echo "demo results are in $(DEMO)/: flow_curve.csv (eta_r(phi) with errors), flow_curve.png, run-<phi>/ (series, frames, final state)"

bench: build-release
	bash scripts/bench.sh $(RELEASE)
	bash scripts/bench_scaling.sh $(RELEASE)

bench-steady: build-release
	bash scripts/bench_steady.sh $(RELEASE)

# Studies: one make fragment each in pipelines/.
include $(filter-out pipelines/common.mk,$(wildcard pipelines/*.mk))

clean:
	rm -rf $(OUT)
