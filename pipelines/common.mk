# Shared rules of the study fragments.
#
# $(call shear_run,RUN_DIR,SCENE,PACKING,EXTRA_ARGS) defines the rule for RUN_DIR/final.h5:
# it reruns when the scene, the packing or the oobleck-shear binary changes, resumes a run
# that was killed (RUN_DIR/checkpoint.toml without final.h5), and prefixes the command with
# $(LAUNCH) (e.g. LAUNCH="srun -N1 -n1 -c1" on SLURM). oobleck-shear is single-threaded,
# so `make -j N` runs N simulations without oversubscribing N cores.
define shear_run
$(1)/final.h5: $(2) $(3) $(RELEASE)/oobleck-shear
	@mkdir -p $(1)
	@if [ -f $(1)/checkpoint.toml ] && [ ! -f $(1)/final.h5 ] && grep -q . $(1)/checkpoint.toml; then \
	  echo "resuming $(1)"; $(LAUNCH) $(RELEASE)/oobleck-shear --resume $(1) --quiet; \
	else \
	  rm -rf $(1) && mkdir -p $(1) && \
	  $(LAUNCH) $(RELEASE)/oobleck-shear --scene $(2) --packing $(3) --out $(1) $(4) --quiet; \
	fi
endef

# $(call packing_rule,FILE,N,PHI,SEED)
define packing_rule
$(1): $(RELEASE)/oobleck-pack
	@mkdir -p $(dir $(1))
	$(RELEASE)/oobleck-pack --n $(2) --phi $(3) --seed $(4) -o $(1) > /dev/null
endef

# The binaries are built by cargo (a no-op when up to date); the file targets above
# depend on them so a changed solver reruns the studies.
$(RELEASE)/oobleck-shear $(RELEASE)/oobleck-pack $(RELEASE)/oobleck-viscosity: build-release-stamp
	@:

.PHONY: build-release-stamp
build-release-stamp: build-release

# $(call manifest,STUDY_DIR,RUN_DIRS): what was run, with which versions and inputs.
define manifest
	@{ echo "# $(1): runs, tool versions and input hashes (sha256)"; \
	  echo "oobleck-shear $$($(RELEASE)/oobleck-shear --version | cut -d' ' -f2)  git $$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"; \
	  for r in $(2); do \
	    echo "$$r  final.h5 $$(sha256sum $$r/final.h5 | cut -c1-16)  series.parquet $$(sha256sum $$r/series.parquet | cut -c1-16)"; \
	  done; } > $(1)/MANIFEST
endef
