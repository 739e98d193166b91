# study-dst: eta_r versus the imposed stress sigma/sigma_0 under stress control with the
# critical-load model, mu = 1 (Seto, Mari, Morris & Denn, PRL 111, 218301 (2013); Mari et al.,
# PNAS 112, 15326 (2015)): a frictionless plateau at low stress, a frictional branch at high
# stress, continuous or discontinuous in between depending on phi.
#
#   make study-dst [N=500] [PHI="0.56 0.58"] [STRESSES="0.1 0.3 1 3 10 30 100"]
#        [DST_STRAIN=3] [DST_SKIP=1]
#
# Outputs in data/runs/study-dst/: phi<phi>/sigma<s>/ (runs), flow_curve-n<N>-phi<phi>.parquet
# and .csv (shear_rate, stress, eta_r and every other mean with its error), eta_sigma-n<N>.png, MANIFEST.
# Stiffness: kn starts at DST_KN0 max(1, sigma) F_CL/a (kt at half of it), then adapts.

PHI        ?= 0.56 0.58
STRESSES   ?= 0.1 0.3 1 3 10 30 100
DST_STRAIN ?= 3
DST_SKIP   ?= 1
DST_KN0    ?= 2000
DST_SEED   ?= 1
DST_OUT    := $(OUT)/study-dst
DST_SCENE  ?= pipelines/scenes/dst.toml

$(foreach phi,$(PHI),$(eval $(call packing_rule,$(DST_OUT)/packs/n$(N)-phi$(phi).h5,$(N),$(phi),$(DST_SEED))))

dst_kn = $(shell awk 'BEGIN { s = $(1); print $(DST_KN0) * (s > 1 ? s : 1) }')
dst_runs = $(foreach s,$(STRESSES),$(DST_OUT)/n$(N)-phi$(1)/sigma$(s))

$(foreach phi,$(PHI),$(foreach s,$(STRESSES),$(eval $(call shear_run,$(DST_OUT)/n$(N)-phi$(phi)/sigma$(s),$(DST_SCENE),$(DST_OUT)/packs/n$(N)-phi$(phi).h5,--set control.stress=$(s) --set contact.kn=$(call dst_kn,$(s)) --set friction.kt=$(shell awk 'BEGIN { print $(call dst_kn,$(s)) / 2 }') --set time.strain=$(DST_STRAIN)))))

define dst_curve
$(DST_OUT)/flow_curve-n$(N)-phi$(1).parquet: $(addsuffix /final.h5,$(call dst_runs,$(1))) $(STUDY_BIN)/oobleck-viscosity.sha256
	$(STUDY_BIN)/oobleck-viscosity --collect $(call dst_runs,$(1)) --skip-strain $(DST_SKIP) -o $$@ --csv $$(basename $$@).csv > /dev/null
	@echo "wrote $$@"
endef
$(foreach phi,$(PHI),$(eval $(call dst_curve,$(phi))))

$(DST_OUT)/eta_sigma-n$(N).png: $(foreach phi,$(PHI),$(DST_OUT)/flow_curve-n$(N)-phi$(phi).parquet) $(STUDY_BIN)/oobleck-plot.sha256
	$(STUDY_BIN)/oobleck-plot flow-curve $(foreach phi,$(PHI),$(DST_OUT)/flow_curve-n$(N)-phi$(phi).parquet) --x stress --y eta_r -o $@

.PHONY: study-dst
study-dst: $(foreach phi,$(PHI),$(DST_OUT)/flow_curve-n$(N)-phi$(phi).parquet) $(DST_OUT)/eta_sigma-n$(N).png
	$(call manifest,$(DST_OUT),$(foreach phi,$(PHI),$(call dst_runs,$(phi))))
	@echo "study-dst results are in $(DST_OUT)/ (flow curves: flow_curve-n$(N)-phi*.csv)"
