# oobleck: make-driven pipeline.
#   make          the demo study (packings -> shear runs -> viscosity table)
#   make test     everything CI runs (installs missing system packages first)
#   make install PREFIX=DIR  release binaries, shell completions and man pages under DIR
#   make bench    benchmarks (release build), results for BENCHMARKS.md
#   make accuracy-step  the calibration of the step's error tolerance (long; pipelines/accuracy.mk)
#   make accuracy-implicit  implicit against explicit friction springs without a dashpot (long)
#   make accuracy-spring  the friction springs' step limit in the critical-load DST scene (long)
#   make accuracy-ensemble  the tolerances by system (oobleck::calibration) over five packings (long)
#   make accuracy-size  the step tolerance's scaling with the size, checked at N = 2000 and 8000 (long)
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

.PHONY: all demo deps build build-release install test bench bench-steady check-scenes check-lfdem clean

all: demo

# System libraries the build needs: HDF5 (headers + library for hdf5-metno) and pkg-config.
# A fresh Debian machine with only the Rust toolchain gets them from apt; nothing by hand.
# The Python readers the tests open files with (tests/python/requirements.txt) come from
# PyPI, installed only when one of the pinned versions is missing.
PY_REQUIREMENTS := tests/python/requirements.txt
deps:
	@if ! dpkg -s libhdf5-dev >/dev/null 2>&1 || ! command -v pkg-config >/dev/null 2>&1; then \
	  echo "installing libhdf5-dev and pkg-config (apt)"; \
	  $(SUDO) apt-get install -y --no-install-recommends libhdf5-dev pkg-config >/dev/null 2>&1 || \
	  { $(SUDO) apt-get update >/dev/null && $(SUDO) apt-get install -y --no-install-recommends libhdf5-dev pkg-config; }; \
	fi
	@if ! python3 scripts/check_requirements.py $(PY_REQUIREMENTS); then \
	  echo "installing the Python readers of $(PY_REQUIREMENTS) (pip)"; \
	  python3 -m pip install --quiet --disable-pip-version-check -r $(PY_REQUIREMENTS); \
	fi

build: deps
	@mkdir -p $(DEBUG) && touch $(DEBUG)/.build-start
	$(CARGO) build --workspace --bins
	@$(call mark_built,$(DEBUG))

build-release: deps
	@mkdir -p $(RELEASE) && touch $(RELEASE)/.build-start
	$(CARGO) build --release --workspace --bins
	@$(call mark_built,$(RELEASE))

# The binaries, one rule each, and their content stamps. A rule that runs tool X depends on
# X's stamp DIR/X.sha256 (DIR: target/debug or target/release), not on the binary: the stamp
# holds the binary's sha256, checked at every make and rewritten only when it differs, so its
# time is when the binary's content last changed. A rebuild to the same bytes (a touched
# source, a touched binary) reruns nothing; a new binary reruns the rules that run X, only.
#
# DIR/X.built marks the last `cargo build` of X through make (its time is that build's
# start). It depends on the files cargo's dep-info file DIR/X.d lists for the binary (the
# sources of X and of the library crates it uses, whatever the workspace's members are), on
# the Cargo.toml of each package holding one of them, on the workspace's Cargo.toml and
# Cargo.lock and on .cargo/config.toml. The mark, not the binary, is the target: after a
# manifest edit that changes nothing for X cargo leaves the binary as it is, which would
# then stay out of date. A binary without a dep-info file, or whose dep-info file names a
# file that is gone (moved to another crate), is rebuilt. `cargo build --workspace --bin X`,
# not `-p`: features are unified over the workspace as in `make build`, so both build the
# same binary (with `-p` they differ, and would rerun everything each time one follows the other).
BINARIES  := oobleck-pack oobleck-shear oobleck-viscosity oobleck-plot oobleck-rdf oobleck-order oobleck-chains oobleck-export oobleck-accuracy
MANIFESTS := $(patsubst ./%,%,$(shell find . \( -path ./target -o -path ./.git -o -path ./data -o -path ./fuzz \) -prune -o -name Cargo.toml -print))

# $(call tool_sources,BINARY): the files BINARY.d lists, relative to the workspace (none under target/)
tool_sources = $(sort $(filter-out %: target/%,$(subst $(CURDIR)/,,$(if $(wildcard $(1).d),$(file <$(1).d)))))
# $(call tool_manifests,SOURCES): the manifests a binary built from SOURCES depends on
tool_manifests = Cargo.toml Cargo.lock $(wildcard .cargo/config.toml) $(foreach m,$(filter-out Cargo.toml,$(MANIFESTS)),$(if $(filter $(dir $(m))%,$(1)),$(m)))
# $(call update_stamp,BINARY,STAMP): write BINARY's sha256 to STAMP if STAMP holds another.
# STAMP.key keeps the binary's device, inode, size, mtime and ctime at the last hash, so an
# unchanged binary is not hashed again. A make function, so that `make -n` prints nothing.
update_stamp = $(shell [ ! -f $(1) ] || { k=$$(stat -L -c '%d:%i:%s:%.9Y:%.9Z' $(1)); \
  if [ ! -f $(2) ] || [ "$$(cat $(2).key 2>/dev/null)" != "$$k" ]; then \
    h=$$(sha256sum < $(1) | cut -d' ' -f1) && [ -n "$$h" ] && \
    { [ "$$(cat $(2) 2>/dev/null)" = "$$h" ] || echo "$$h" > $(2); } && echo "$$k" > $(2).key; \
  fi; })
# $(call mark_built,DIR): after a successful cargo build of every binary of DIR
mark_built = for b in $(BINARIES); do touch -r $(1)/.build-start $(1)/$$b.built; done; rm -f $(1)/.build-start

# $(call tool_vars,DIR/X) reads the dep-info file when make reads this file, and
# $(call tool_rules,DIR,CARGO_FLAGS,X) defines the rules of the mark, binary and stamp.
# The stamp's recipe is a make function: make runs it under `make -n` too (the `+`) and
# looks at the stamp's time again, so `make -n` after a rebuild to the same bytes lists
# nothing that depends on the stamp. When the binary is out of date (a file newer than its
# mark, seen when make reads this file), the `+` is left out and `make -n` assumes that the
# stamp changes: it lists the build and the rules that run X.
define tool_vars
TOOL_SOURCES_$(1) := $(call tool_sources,$(1))
TOOL_DEPS_$(1)    := $$(TOOL_SOURCES_$(1)) $$(call tool_manifests,$$(TOOL_SOURCES_$(1)))
TOOL_GONE_$(1)    := $$(if $$(TOOL_SOURCES_$(1)),$$(filter-out $$(wildcard $$(TOOL_DEPS_$(1))),$$(TOOL_DEPS_$(1))),no-dep-info)
TOOL_STALE_$(1)   := $$(or $$(TOOL_GONE_$(1)),$$(if $$(wildcard $(1).built),,no-mark),$$(if $$(wildcard $(1)),,no-binary),$$(shell find $$(TOOL_DEPS_$(1)) -newer $(1).built -print -quit 2>/dev/null))
endef
define tool_rules
$(1)/$(3).built: $(filter-out $(TOOL_GONE_$(1)/$(3)),$(TOOL_DEPS_$(1)/$(3))) $(if $(TOOL_GONE_$(1)/$(3)),FORCE) | deps
	@mkdir -p $(1) && touch $$@.start
	$$(CARGO) build $(strip $(2) --workspace) --bin $(3)
	@mv -f $$@.start $$@
$(1)/$(3): $(1)/$(3).built ;
$(1)/$(3).sha256: $(1)/$(3).built FORCE
	$(if $(TOOL_STALE_$(1)/$(3)),,+)@$$(call update_stamp,$(1)/$(3),$$@)
endef
$(foreach t,$(BINARIES),$(eval $(call tool_vars,$(DEBUG)/$(t)))$(eval $(call tool_rules,$(DEBUG),,$(t))))
$(foreach t,$(BINARIES),$(eval $(call tool_vars,$(RELEASE)/$(t)))$(eval $(call tool_rules,$(RELEASE),--release,$(t))))
# `make install PREFIX=DIR` (default /usr/local): the release binaries in DIR/bin, their
# bash, zsh and fish completions and man pages (written by each binary's hidden
# `--generate`, from its clap definition) under DIR/share.
PREFIX   ?= /usr/local
BASH_COMPLETIONS := $(PREFIX)/share/bash-completion/completions
ZSH_COMPLETIONS  := $(PREFIX)/share/zsh/site-functions
FISH_COMPLETIONS := $(PREFIX)/share/fish/vendor_completions.d
MAN1             := $(PREFIX)/share/man/man1
install: build-release
	mkdir -p $(PREFIX)/bin $(BASH_COMPLETIONS) $(ZSH_COMPLETIONS) $(FISH_COMPLETIONS) $(MAN1)
	$(foreach t,$(BINARIES),install -m 755 $(RELEASE)/$(t) $(PREFIX)/bin/$(t) && \
	  $(RELEASE)/$(t) --generate completion-bash > $(BASH_COMPLETIONS)/$(t) && \
	  $(RELEASE)/$(t) --generate completion-zsh > $(ZSH_COMPLETIONS)/_$(t) && \
	  $(RELEASE)/$(t) --generate completion-fish > $(FISH_COMPLETIONS)/$(t).fish && \
	  $(RELEASE)/$(t) --generate man > $(MAN1)/$(t).1 &&) true

.PHONY: FORCE
FORCE:

# The formatting (rustfmt.toml) is checked first where rustfmt is installed.
test: build
	@if $(CARGO) fmt --version >/dev/null 2>&1; then $(CARGO) fmt --all --check; else echo "note: rustfmt not installed, formatting not checked"; fi
	$(CARGO) test --workspace

include pipelines/common.mk

# The demo study (`make`): four volume fractions at N = 200, strain 0.5, then the viscosity
# table and the flow-curve plot against the volume fraction asked of oobleck-pack
# (phi_nominal; phi, measured on each packing, differs from it by round-off). It uses the
# dev-profile binaries that `make test` builds too (optimised: opt-level 2, dependencies 3),
# so a clean clone needs one build, not two.
# Every stage is a file target: a second `make` does nothing.
DEMO      := $(OUT)/demo
DEMO_PHI  ?= 0.40 0.45 0.50 0.55
DEMO_RUNS := $(foreach phi,$(DEMO_PHI),$(DEMO)/run-$(phi))


$(foreach phi,$(DEMO_PHI),$(eval $(call packing_rule_with,$(DEBUG),$(DEMO)/pack-$(phi).h5,200,$(phi),1)))
$(foreach phi,$(DEMO_PHI),$(eval $(call shear_run_with,$(DEBUG),$(DEMO)/run-$(phi),data/scenes/demo.toml,$(DEMO)/pack-$(phi).h5,)))

$(DEMO)/flow_curve.parquet: $(addsuffix /final.h5,$(DEMO_RUNS)) $(DEBUG)/oobleck-viscosity.sha256
	$(DEBUG)/oobleck-viscosity --collect $(DEMO_RUNS) --skip-strain 0.2 -o $@ --csv $(DEMO)/flow_curve.csv | tail -n 2
$(DEMO)/flow_curve.png: $(DEMO)/flow_curve.parquet $(DEBUG)/oobleck-plot.sha256
	$(DEBUG)/oobleck-plot flow-curve $< --x phi_nominal --linear-x --y eta_r -o $@

demo: $(DEMO)/flow_curve.png
	@echo "demo results are in $(DEMO)/: flow_curve.csv (eta_r(phi) with errors), flow_curve.png, run-<phi>/ (series, frames, final state)"

bench: build-release
	bash scripts/bench.sh $(RELEASE)
	bash scripts/bench_step.sh $(RELEASE)
	bash scripts/bench_scaling.sh $(RELEASE)
	bash scripts/bench_threads.sh $(RELEASE)
	bash scripts/bench_side_by_side.sh $(RELEASE)

bench-steady: build-release
	bash scripts/bench_steady.sh $(RELEASE)

# Studies: one make fragment each in pipelines/.
include $(filter-out pipelines/common.mk,$(wildcard pipelines/*.mk))

clean:
	rm -rf $(OUT)
