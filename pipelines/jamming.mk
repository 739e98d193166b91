# study-jamming: eta_r(phi) under rate control, frictionless and with mu = 1, and the
# fits eta_r = A (phi_J - phi)^-2 of each branch (Mari et al., J. Rheol. 58, 1693 (2014)
# find phi_J about 0.66 frictionless and 0.58 for mu = 1).
#
#   make study-jamming [N=500] [JAM_STRAIN=4] [JAM_SKIP=1]
#        [PHI_FRICTIONLESS="0.50 ..."] [PHI_FRICTIONAL="0.50 ..."]
#
# Outputs in data/runs/study-jamming/: <branch>/phi<phi>/ (runs), flow_curve-<branch>.parquet
# and .csv (eta_r and every other mean with its error), jamming-<branch>.parquet and .csv
# (the fit), eta_phi-n<N>.png (both branches), MANIFEST.

N                ?= 500
JAM_STRAIN       ?= 4
JAM_SKIP         ?= 1
PHI_FRICTIONLESS ?= 0.50 0.54 0.57 0.60 0.62
PHI_FRICTIONAL   ?= 0.50 0.52 0.54 0.56
JAM_OUT          := $(OUT)/study-jamming
JAM_SEED         ?= 1
JAM_SCENE_FRICTIONLESS ?= pipelines/scenes/jamming-frictionless.toml
JAM_SCENE_FRICTIONAL   ?= pipelines/scenes/jamming-frictional.toml

# packings, shared by both branches
$(foreach phi,$(sort $(PHI_FRICTIONLESS) $(PHI_FRICTIONAL)),$(eval $(call packing_rule,$(JAM_OUT)/packs/n$(N)-phi$(phi).h5,$(N),$(phi),$(JAM_SEED))))

JAM_FRICTIONLESS_RUNS := $(foreach phi,$(PHI_FRICTIONLESS),$(JAM_OUT)/frictionless/n$(N)-phi$(phi))
JAM_FRICTIONAL_RUNS   := $(foreach phi,$(PHI_FRICTIONAL),$(JAM_OUT)/frictional/n$(N)-phi$(phi))

$(foreach phi,$(PHI_FRICTIONLESS),$(eval $(call shear_run,$(JAM_OUT)/frictionless/n$(N)-phi$(phi),$(JAM_SCENE_FRICTIONLESS),$(JAM_OUT)/packs/n$(N)-phi$(phi).h5,--set time.strain=$(JAM_STRAIN))))
$(foreach phi,$(PHI_FRICTIONAL),$(eval $(call shear_run,$(JAM_OUT)/frictional/n$(N)-phi$(phi),$(JAM_SCENE_FRICTIONAL),$(JAM_OUT)/packs/n$(N)-phi$(phi).h5,--set time.strain=$(JAM_STRAIN))))

# $(1) branch, $(2) run dirs
define jamming_branch
$(JAM_OUT)/jamming-$(1)-n$(N).parquet: $(addsuffix /final.h5,$(2)) $(STUDY_BIN)/oobleck-viscosity.sha256
	$(STUDY_BIN)/oobleck-viscosity --collect $(2) --skip-strain $(JAM_SKIP) \
	  -o $(JAM_OUT)/flow_curve-$(1)-n$(N).parquet --csv $(JAM_OUT)/flow_curve-$(1)-n$(N).csv \
	  --fit-jamming $$@ > $(JAM_OUT)/viscosity-$(1)-n$(N).log && tail -n 3 $(JAM_OUT)/viscosity-$(1)-n$(N).log
endef
$(eval $(call jamming_branch,frictionless,$(JAM_FRICTIONLESS_RUNS)))
$(eval $(call jamming_branch,frictional,$(JAM_FRICTIONAL_RUNS)))

$(JAM_OUT)/eta_phi-n$(N).png: $(JAM_OUT)/jamming-frictionless-n$(N).parquet $(JAM_OUT)/jamming-frictional-n$(N).parquet $(STUDY_BIN)/oobleck-plot.sha256
	$(STUDY_BIN)/oobleck-plot flow-curve $(JAM_OUT)/flow_curve-frictionless-n$(N).parquet $(JAM_OUT)/flow_curve-frictional-n$(N).parquet --x phi --linear-x --y eta_r -o $@

.PHONY: study-jamming
study-jamming: $(JAM_OUT)/jamming-frictionless-n$(N).parquet $(JAM_OUT)/jamming-frictional-n$(N).parquet $(JAM_OUT)/eta_phi-n$(N).png
	$(call manifest,$(JAM_OUT),$(JAM_FRICTIONLESS_RUNS) $(JAM_FRICTIONAL_RUNS))
	@echo "study-jamming results are in $(JAM_OUT)/ (fits: jamming-*-n$(N).csv, flow curves: flow_curve-*-n$(N).csv)"
