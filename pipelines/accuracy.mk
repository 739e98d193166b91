# accuracy-report: accuracy against cost of the simulation settings (BENCHMARKS.md,
# "Accuracy against cost").
#
#   make accuracy-report [ACC_N=500] [ACC_WARM=0.5] [ACC_WINDOW_frictionless=0.15]
#        [ACC_WINDOW_frictional=0.05] [ACC_WINDOW_dst=0.05] [ACC_SCENES="frictionless-0.50 ..."]
#        [ACC_VARIANTS=pipelines/accuracy/variants.txt] [ACC_SKIP=0]
#
# A scene is KIND-PHI (scene file $(ACC_SCENE_DIR)/accuracy-KIND.toml, packing at PHI). Per
# scene: one warm-up run of ACC_WARM strain from a fresh packing at the defaults, then every
# variant of ACC_VARIANTS that applies to the scene (the reference among them) from the
# warm-up's final.h5 over the same window ACC_WINDOW_KIND; oobleck-accuracy compares each
# with the reference (paired errors, CPU s per strain) and oobleck-plot draws cost against
# error. The runs are single-threaded: run with -j1 (and LAUNCH="nice -n 19") to measure
# CPU times on a shared machine; a run resumed after a kill counts only the CPU time
# since the resume, so rerun it from scratch (delete its directory) before reporting.
#
# Outputs in $(ACC_OUT)/: SCENE/warmup/, SCENE/VARIANT/ (runs), accuracy.parquet and
# .csv (the table), accuracy.png (the plot), MANIFEST.

ACC_N        ?= 500
ACC_SEED     ?= 1
ACC_WARM     ?= 0.5
ACC_WINDOW_frictionless ?= 0.15
ACC_WINDOW_frictional   ?= 0.05
ACC_WINDOW_dst          ?= 0.05
ACC_SKIP     ?= 0
ACC_SCENES   ?= frictionless-0.50 frictionless-0.56 frictional-0.55
ACC_VARIANTS ?= pipelines/accuracy/variants.txt
ACC_OUT      ?= $(OUT)/accuracy-n$(ACC_N)
ACC_SCENE_DIR ?= pipelines/scenes

acc_kind = $(word 1,$(subst -, ,$(1)))
acc_phi  = $(word 2,$(subst -, ,$(1)))
# variant names of scene $(1), and the overrides of variant $(1), from the variant list
acc_variants  = $(shell awk '!/^[ \t]*(\#|$$)/ { s = "," $$2 ","; if ($$2 == "*" || index(s, ",$(1),")) print $$1 }' $(ACC_VARIANTS))
acc_overrides = $(shell awk '$$1 == "$(1)" { sub(/\#.*/, ""); for (i = 3; i <= NF; i++) printf "%s ", $$i }' $(ACC_VARIANTS))

$(foreach phi,$(sort $(foreach s,$(ACC_SCENES),$(call acc_phi,$(s)))),$(eval $(call packing_rule,$(ACC_OUT)/packs/phi$(phi).h5,$(ACC_N),$(phi),$(ACC_SEED))))

# the overrides of every variant, read once: ACC_OVERRIDES_<variant>
$(foreach v,$(sort $(foreach s,$(ACC_SCENES),$(call acc_variants,$(s)))),$(eval ACC_OVERRIDES_$(v) := $(call acc_overrides,$(v))))

# $(1) scene, $(2) variant: its overrides and window, as written to SCENE/VARIANT.overrides.
acc_stamp = $(strip $(ACC_OVERRIDES_$(2)) window=$(ACC_WINDOW_$(call acc_kind,$(1))))

# $(1) scene, $(2) variant: the run, rerun when the variant's overrides or the window change:
# the run depends on SCENE/VARIANT.overrides, which is rewritten when make reads this file
# if its text differs (so `make -n` sees the change too), and created with the run.
# --allow-overlap: the start is the warm-up's end state under the same contact law,
# whatever its overlaps.
define acc_variant_run
$(call shear_run,$(ACC_OUT)/$(1)/$(2),$(ACC_SCENE_DIR)/accuracy-$(call acc_kind,$(1)).toml,$(ACC_OUT)/$(1)/warmup/final.h5,--allow-overlap --set time.strain=$(ACC_WINDOW_$(call acc_kind,$(1))) $(addprefix --set ,$(ACC_OVERRIDES_$(2))))
$(ACC_OUT)/$(1)/$(2)/final.h5: $(ACC_OUT)/$(1)/$(2).overrides
$(ACC_OUT)/$(1)/$(2).overrides:
	@mkdir -p $$(dir $$@) && echo '$(call acc_stamp,$(1),$(2))' > $$@
$(if $(wildcard $(ACC_OUT)/$(1)/$(2).overrides),$(shell [ "`cat $(ACC_OUT)/$(1)/$(2).overrides`" = '$(call acc_stamp,$(1),$(2))' ] || echo '$(call acc_stamp,$(1),$(2))' > $(ACC_OUT)/$(1)/$(2).overrides))
endef

define acc_scene
ACC_VARIANTS_$(1) := $(call acc_variants,$(1))
$(call shear_run,$(ACC_OUT)/$(1)/warmup,$(ACC_SCENE_DIR)/accuracy-$(call acc_kind,$(1)).toml,$(ACC_OUT)/packs/phi$(call acc_phi,$(1)).h5,--set time.strain=$(ACC_WARM))
$$(foreach v,$$(ACC_VARIANTS_$(1)),$$(eval $$(call acc_variant_run,$(1),$$(v))))
ACC_RUNS += $$(foreach v,$$(ACC_VARIANTS_$(1)),$(ACC_OUT)/$(1)/$$(v))
endef
ACC_RUNS :=
$(foreach s,$(ACC_SCENES),$(eval $(call acc_scene,$(s))))

$(ACC_OUT)/accuracy.parquet: $(addsuffix /final.h5,$(ACC_RUNS)) $(ACC_VARIANTS) $(STUDY_BIN)/oobleck-accuracy.sha256
	$(STUDY_BIN)/oobleck-accuracy --variants $(ACC_VARIANTS) $(foreach s,$(ACC_SCENES),--scene $(s)=$(ACC_OUT)/$(s)) \
	  --skip-strain $(ACC_SKIP) -o $@ --csv $(ACC_OUT)/accuracy.csv > $(ACC_OUT)/accuracy.log && cat $(ACC_OUT)/accuracy.log
$(ACC_OUT)/accuracy.png: $(ACC_OUT)/accuracy.parquet $(STUDY_BIN)/oobleck-plot.sha256
	$(STUDY_BIN)/oobleck-plot accuracy $< --y eta_r -o $@

.PHONY: accuracy-report
accuracy-report: $(ACC_OUT)/accuracy.parquet $(ACC_OUT)/accuracy.png
	$(call manifest,$(ACC_OUT),$(ACC_RUNS))
	@echo "accuracy-report results are in $(ACC_OUT)/ (table: accuracy.csv, plot: accuracy.png)"

# accuracy-step: the calibration of the step rule (BENCHMARKS.md, "Error-controlled steps"):
# the tolerances of pipelines/accuracy/variants-step.txt against a reference converged in the
# step, in the three N = 500 scenes, and those of variants-step-8000.txt in the frictionless
# phi = 0.50 scene at N = 8000 (warm-up 0.3, window 0.045: the nine series rows the paired blocking needs). Outputs in $(OUT)/accuracy-step-n500/
# and $(OUT)/accuracy-step-n8000/.
.PHONY: accuracy-step
accuracy-step:
	$(MAKE) accuracy-report ACC_VARIANTS=pipelines/accuracy/variants-step.txt ACC_OUT=$(OUT)/accuracy-step-n500
	$(MAKE) accuracy-report ACC_N=8000 ACC_SCENES=frictionless-0.50 ACC_WARM=0.3 ACC_WINDOW_frictionless=0.045 \
	  ACC_VARIANTS=pipelines/accuracy/variants-step-8000.txt ACC_OUT=$(OUT)/accuracy-step-n8000

# accuracy-implicit: implicit against explicit friction springs (BENCHMARKS.md, "Implicit
# springs") in the mu = 1 phi = 0.55 scene without the tangential dashpot (friction.tau_t =
# 0), where the springs' stability limit sets the explicit step; variants and reference in
# pipelines/accuracy/variants-implicit.txt. Outputs in $(OUT)/accuracy-implicit-n500/.
.PHONY: accuracy-implicit
accuracy-implicit:
	$(MAKE) accuracy-report ACC_SCENES=frictional-0.55 ACC_VARIANTS=pipelines/accuracy/variants-implicit.txt \
	  ACC_OUT=$(OUT)/accuracy-implicit-n500

# accuracy-spring: the friction springs' step limit (time.spring_step_fraction) under error
# control in the critical-load DST scene (phi = 0.56, sigma/sigma_0 = 3, kn 6000, kt 3000
# fixed; pipelines/scenes/accuracy-dst.toml), where the limit sets the step (BENCHMARKS.md,
# "The springs' step limit"); variants and reference in pipelines/accuracy/variants-spring.txt.
# Outputs in $(OUT)/accuracy-spring-n500/.
.PHONY: accuracy-spring
accuracy-spring:
	$(MAKE) accuracy-report ACC_SCENES=dst-0.56 ACC_VARIANTS=pipelines/accuracy/variants-spring.txt \
	  ACC_OUT=$(OUT)/accuracy-spring-n500

# accuracy-ensemble: the calibration of the tolerances by system (oobleck::calibration;
# BENCHMARKS.md, "Tolerances by system"): the variants of
# pipelines/accuracy/variants-calibration.txt in the three N = 500 scenes over the packings of
# ACC_SEEDS, and those of variants-calibration-8000.txt at N = 8000, then the means over the
# packings against the criterion (scripts/accuracy_ensemble.py). Outputs in
# $(OUT)/accuracy-ensemble/seedS/ and $(OUT)/accuracy-ensemble/n8000/. Long (about an hour
# on 2 cores, most of it the references).
ACC_SEEDS ?= 1 2 3 4 5
.PHONY: accuracy-ensemble
accuracy-ensemble:
	for s in $(ACC_SEEDS); do \
	  $(MAKE) accuracy-report ACC_SEED=$$s ACC_VARIANTS=pipelines/accuracy/variants-calibration.txt \
	    ACC_OUT=$(OUT)/accuracy-ensemble/seed$$s || exit 1; \
	done
	$(MAKE) accuracy-report ACC_N=8000 ACC_SCENES=frictionless-0.50 ACC_WARM=0.3 ACC_WINDOW_frictionless=0.045 \
	  ACC_VARIANTS=pipelines/accuracy/variants-calibration-8000.txt ACC_OUT=$(OUT)/accuracy-ensemble/n8000
	python3 scripts/accuracy_ensemble.py $(foreach s,$(ACC_SEEDS),$(OUT)/accuracy-ensemble/seed$(s)/accuracy.csv)
	python3 scripts/accuracy_ensemble.py --n 8000 $(OUT)/accuracy-ensemble/n8000/accuracy.csv

# accuracy-size: the check of the step tolerance's scaling with the system's size
# (oobleck::calibration::size_factor; BENCHMARKS.md, "Tolerances by size"): at N = 2000, the
# three scenes of accuracy-report with each class's N = 500 pair against the scaled pair
# (pipelines/accuracy/variants-size-2000.txt); at N = 8000, the frictionless phi = 0.50
# scene with the pair beyond the direct solver's range, unscaled and scaled
# (variants-size-8000.txt); each against its criterion (scripts/accuracy_ensemble.py --n).
# Outputs in $(OUT)/accuracy-size/n2000/ and $(OUT)/accuracy-size/n8000/. About 40 minutes
# on 2 cores, most of it the references.
.PHONY: accuracy-size
accuracy-size:
	$(MAKE) accuracy-report ACC_N=2000 ACC_VARIANTS=pipelines/accuracy/variants-size-2000.txt \
	  ACC_OUT=$(OUT)/accuracy-size/n2000
	$(MAKE) accuracy-report ACC_N=8000 ACC_SCENES=frictionless-0.50 ACC_WARM=0.3 ACC_WINDOW_frictionless=0.045 \
	  ACC_VARIANTS=pipelines/accuracy/variants-size-8000.txt ACC_OUT=$(OUT)/accuracy-size/n8000
	python3 scripts/accuracy_ensemble.py --n 2000 $(OUT)/accuracy-size/n2000/accuracy.csv
	python3 scripts/accuracy_ensemble.py --n 8000 $(OUT)/accuracy-size/n8000/accuracy.csv
