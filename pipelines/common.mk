# Shared rules of the study fragments.
#
# Studies run the release binaries (STUDY_BIN; the end-to-end test uses the dev ones).
# A rule that runs tool X depends on its content stamp $(STUDY_BIN)/X.sha256 (Makefile),
# not on the binary: a rebuild to the same bytes reruns nothing.
STUDY_BIN ?= $(RELEASE)

# A STUDY_BIN other than target/debug or target/release holds binaries make does not
# build; their stamps follow their content all the same.
ifeq ($(filter $(DEBUG) $(RELEASE),$(patsubst %/,%,$(STUDY_BIN))),)
$(foreach t,$(BINARIES),$(eval $(STUDY_BIN)/$(t).sha256: $(STUDY_BIN)/$(t) FORCE ; +@$$(call update_stamp,$(STUDY_BIN)/$(t),$$@)))
endif
#
# $(call shear_run,RUN_DIR,SCENE,PACKING,EXTRA_ARGS) defines the rule for RUN_DIR/final.h5:
# it reruns when the scene, the packing or the oobleck-shear binary's content changes, resumes a run
# that was killed (RUN_DIR/checkpoint.toml without final.h5), and prefixes the command with
# $(LAUNCH) (e.g. LAUNCH="srun -N1 -n1 -c1" on SLURM). Each simulation runs on
# SHEAR_THREADS worker threads (`--threads`, default 1), so `make -j N` runs N simulations
# without oversubscribing N cores; the results are the same bit for bit whatever the count.
SHEAR_THREADS ?= 1
define shear_run
$(call shear_run_with,$(STUDY_BIN),$(1),$(2),$(3),$(4))
endef

# The same with the binaries of directory BIN: $(call shear_run_with,BIN,RUN_DIR,SCENE,PACKING,EXTRA_ARGS).
define shear_run_with
$(2)/final.h5: $(3) $(4) $(1)/oobleck-shear.sha256
	@mkdir -p $(2)
	@if [ -f $(2)/checkpoint.toml ] && [ ! -f $(2)/final.h5 ] && grep -q . $(2)/checkpoint.toml; then \
	  echo "resuming $(2)"; $(LAUNCH) $(1)/oobleck-shear --resume $(2) --threads $(SHEAR_THREADS) --quiet; \
	else \
	  rm -rf $(2) && mkdir -p $(2) && echo "shear $(2)" && \
	  $(LAUNCH) $(1)/oobleck-shear --scene $(3) --packing $(4) --out $(2) --threads $(SHEAR_THREADS) $(5) --quiet; \
	fi
endef

# $(call packing_rule,FILE,N,PHI,SEED)
define packing_rule
$(call packing_rule_with,$(STUDY_BIN),$(1),$(2),$(3),$(4))
endef

# $(call packing_rule_with,BIN,FILE,N,PHI,SEED)
define packing_rule_with
$(2): $(1)/oobleck-pack.sha256
	@mkdir -p $(dir $(2))
	$(1)/oobleck-pack --n $(3) --phi $(4) --seed $(5) -o $(2) > /dev/null
endef

# $(call manifest,STUDY_DIR,RUN_DIRS): what was run, with which versions and inputs.
define manifest
	@{ echo "# $(1): runs, tool versions and input hashes (sha256)"; \
	  echo "oobleck-shear $$($(STUDY_BIN)/oobleck-shear --version | cut -d' ' -f2)  git $$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"; \
	  for r in $(2); do \
	    echo "$$r  final.h5 $$(sha256sum $$r/final.h5 | cut -c1-16)  series.parquet $$(sha256sum $$r/series.parquet | cut -c1-16)"; \
	  done; } > $(1)/MANIFEST
endef
