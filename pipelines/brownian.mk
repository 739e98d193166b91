# study-brownian: eta_r versus the Peclet number Pe = 6 pi eta0 a^3 gamma_dot/kT at
# phi = 0.50 under rate control with Brownian forces (docs/model.md, "Brownian forces"):
# shear thinning at low Pe as the Brownian stress fades, then, with friction (critical-load
# model, F_CL = BROWNIAN_FCL kT/a), thickening once the hydrodynamic forces reach F_CL
# (Mari, Seto, Morris & Denn, PNAS 112, 15326 (2015), fig. 1).
#
#   make study-brownian [N=500] [BROWNIAN_PHI=0.50] [PECLETS="0.3 1 3 10 30 100 300 1000"]
#        [BROWNIAN_STRAIN=3] [BROWNIAN_SKIP=1] [BROWNIAN_FCL=100]
#
# Outputs in data/runs/study-brownian/: <branch>/pe<Pe>/ (runs), flow_curve-<branch>-n<N>.parquet
# and .csv (shear_rate = Pe, eta_r, eta_brownian and every other mean with its error),
# eta_pe-n<N>.png (both branches), MANIFEST.
# Units are Brownian (kT = 1), so the stiffnesses are in kT/a: kn starts at
# BROWNIAN_KN0 max(1, Pe) kT/a (kt at half of it), as the hydrodynamic forces scale with
# Pe, and then adapts over the first unit of strain.

BROWNIAN_PHI    ?= 0.50
PECLETS         ?= 0.3 1 3 10 30 100 300 1000
BROWNIAN_STRAIN ?= 3
BROWNIAN_SKIP   ?= 1
BROWNIAN_FCL    ?= 100
BROWNIAN_KN0    ?= 2000
BROWNIAN_SEED   ?= 1
BROWNIAN_OUT    := $(OUT)/study-brownian
BROWNIAN_SCENE_FRICTIONLESS ?= pipelines/scenes/brownian-frictionless.toml
BROWNIAN_SCENE_FRICTIONAL   ?= pipelines/scenes/brownian-frictional.toml
BROWNIAN_PACK   := $(BROWNIAN_OUT)/packs/n$(N)-phi$(BROWNIAN_PHI).h5

$(eval $(call packing_rule,$(BROWNIAN_PACK),$(N),$(BROWNIAN_PHI),$(BROWNIAN_SEED)))

brownian_kn = $(shell awk 'BEGIN { p = $(1); print $(BROWNIAN_KN0) * (p > 1 ? p : 1) }')
brownian_runs = $(foreach pe,$(PECLETS),$(BROWNIAN_OUT)/$(1)/n$(N)-pe$(pe))
brownian_args = --set control.shear_rate=$(1) --set contact.kn=$(call brownian_kn,$(1)) --set time.strain=$(BROWNIAN_STRAIN)

$(foreach pe,$(PECLETS),$(eval $(call shear_run,$(BROWNIAN_OUT)/frictionless/n$(N)-pe$(pe),$(BROWNIAN_SCENE_FRICTIONLESS),$(BROWNIAN_PACK),$(call brownian_args,$(pe)))))
$(foreach pe,$(PECLETS),$(eval $(call shear_run,$(BROWNIAN_OUT)/frictional/n$(N)-pe$(pe),$(BROWNIAN_SCENE_FRICTIONAL),$(BROWNIAN_PACK),$(call brownian_args,$(pe)) --set friction.critical_load=$(BROWNIAN_FCL) --set friction.kt=$(shell awk 'BEGIN { print $(call brownian_kn,$(pe)) / 2 }'))))

# $(1) branch
define brownian_curve
$(BROWNIAN_OUT)/flow_curve-$(1)-n$(N).parquet: $(addsuffix /final.h5,$(call brownian_runs,$(1))) $(STUDY_BIN)/oobleck-viscosity.sha256
	$(STUDY_BIN)/oobleck-viscosity --collect $(call brownian_runs,$(1)) --skip-strain $(BROWNIAN_SKIP) -o $$@ --csv $$(basename $$@).csv > /dev/null
	@echo "wrote $$@"
endef
$(eval $(call brownian_curve,frictionless))
$(eval $(call brownian_curve,frictional))

$(BROWNIAN_OUT)/eta_pe-n$(N).png: $(BROWNIAN_OUT)/flow_curve-frictionless-n$(N).parquet $(BROWNIAN_OUT)/flow_curve-frictional-n$(N).parquet $(STUDY_BIN)/oobleck-plot.sha256
	$(STUDY_BIN)/oobleck-plot flow-curve $(BROWNIAN_OUT)/flow_curve-frictionless-n$(N).parquet $(BROWNIAN_OUT)/flow_curve-frictional-n$(N).parquet --x shear_rate --y eta_r -o $@

.PHONY: study-brownian
study-brownian: $(BROWNIAN_OUT)/flow_curve-frictionless-n$(N).parquet $(BROWNIAN_OUT)/flow_curve-frictional-n$(N).parquet $(BROWNIAN_OUT)/eta_pe-n$(N).png
	$(call manifest,$(BROWNIAN_OUT),$(call brownian_runs,frictionless) $(call brownian_runs,frictional))
	@echo "study-brownian results are in $(BROWNIAN_OUT)/ (flow curves: flow_curve-*-n$(N).csv)"
