# make fuzz [FUZZ_SECONDS=60] [FUZZ_TARGETS="scene lfdem packing"] [FUZZ_JOBS=1]
#
# Runs each cargo-fuzz target of fuzz/ for FUZZ_SECONDS (libFuzzer -max_total_time).
# Needs a nightly toolchain (cargo +nightly) and cargo-fuzz, which this target installs
# with `cargo install cargo-fuzz` when it is missing. Without nightly it says so and stops
# without failing; `make test` does not depend on it. Findings go to fuzz/artifacts/<target>/;
# an input that runs longer than FUZZ_TIMEOUT seconds is a finding too (timeout-*). Every
# target runs; the make target fails at the end if one had findings. The packing target
# also finds libhdf5's own crashes and endless loops on damaged files (H5HG_read on a
# corrupt global heap: a timeout); read the stack before blaming oobleck.
FUZZ_SECONDS ?= 60
FUZZ_TIMEOUT ?= 10
FUZZ_TARGETS ?= scene lfdem packing
FUZZ_JOBS    ?= 1

.PHONY: fuzz fuzz-seeds

fuzz-seeds: $(DEBUG)/oobleck-pack.sha256
	@mkdir -p fuzz/corpus/scene fuzz/corpus/lfdem fuzz/corpus/packing
	@cp data/scenes/*.toml fuzz/corpus/scene/ 2>/dev/null || true
	@printf '# np1 np2 vf lx ly lz vf1 vf2 disp\n# 2 1 0.1 10 8 6 0.05 0.05 3\n1 2 3 1\n4 5 1 1\n7 7 5 1.4\n' > fuzz/corpus/lfdem/seed.dat
	@[ -f fuzz/corpus/packing/seed.h5 ] || $(DEBUG)/oobleck-pack --n 12 --phi 0.2 --seed 1 -o fuzz/corpus/packing/seed.h5 > /dev/null

fuzz:
	@if ! $(CARGO) +nightly --version > /dev/null 2>&1; then \
	  echo "make fuzz: cargo-fuzz needs a nightly toolchain and there is none (rustup toolchain install nightly); fuzzing skipped"; \
	  exit 0; \
	fi; \
	if ! $(CARGO) fuzz --version > /dev/null 2>&1; then \
	  echo "make fuzz: installing cargo-fuzz"; \
	  $(CARGO) install -j $(FUZZ_JOBS) cargo-fuzz || { echo "make fuzz: cargo install cargo-fuzz failed; fuzzing skipped"; exit 0; }; \
	fi; \
	$(MAKE) --no-print-directory fuzz-seeds || exit 1; \
	failed=""; \
	for t in $(FUZZ_TARGETS); do \
	  echo "make fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  CARGO_BUILD_JOBS=$(FUZZ_JOBS) $(CARGO) +nightly fuzz run $$t fuzz/corpus/$$t -- \
	    -max_total_time=$(FUZZ_SECONDS) -timeout=$(FUZZ_TIMEOUT) || failed="$$failed $$t"; \
	done; \
	if [ -n "$$failed" ]; then echo "make fuzz: findings in:$$failed (fuzz/artifacts/)"; exit 1; fi; \
	echo "make fuzz: no findings in $(FUZZ_TARGETS)"
