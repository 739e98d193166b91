# study-ordering: does shear order the suspension? Monodisperse against bidisperse (1:1.4,
# equal volumes) at the same phi, frictionless rate control: global and local Steinhardt
# Q6, the crystal-like fraction and the layering along the gradient (oobleck-order), averaged
# over the frames after the transient. Monodisperse hard spheres sheared near phi = 0.55
# order into layers; the bidisperse mixture is used throughout oobleck to avoid that.
#
#   make study-ordering [N=500] [ORDER_PHI=0.55] [ORDER_STRAIN=3] [ORDER_SKIP=1]
#
# Outputs in data/runs/study-ordering/: <mix>/ (runs, with order.parquet, layering.parquet,
# density_profile.parquet and their CSV), q6-<mix>.png (Q6 along the run), MANIFEST.

ORDER_PHI    ?= 0.55
ORDER_STRAIN ?= 3
ORDER_SKIP   ?= 1
ORDER_SEED   ?= 1
ORDER_SCENE  ?= pipelines/scenes/ordering.toml
ORDER_OUT    := $(OUT)/study-ordering
ORDER_MIXES  := mono bi
order_species_mono := 1:1
order_species_bi   := 1:0.5,1.4:0.5

define ordering_mix
$(ORDER_OUT)/packs/n$(N)-phi$(ORDER_PHI)-$(1).h5: $(STUDY_BIN)/oobleck-pack.sha256
	@mkdir -p $$(dir $$@)
	$(STUDY_BIN)/oobleck-pack --n $(N) --phi $(ORDER_PHI) --seed $(ORDER_SEED) --species $(order_species_$(1)) -o $$@ > /dev/null
$(call shear_run,$(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(1),$(ORDER_SCENE),$(ORDER_OUT)/packs/n$(N)-phi$(ORDER_PHI)-$(1).h5,--set time.strain=$(ORDER_STRAIN))
$(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(1)/order.parquet: $(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(1)/final.h5 $(STUDY_BIN)/oobleck-order.sha256
	$(STUDY_BIN)/oobleck-order $(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(1) --skip-strain $(ORDER_SKIP) --csv > /dev/null
$(ORDER_OUT)/q6-n$(N)-$(1).png: $(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(1)/order.parquet $(STUDY_BIN)/oobleck-plot.sha256
	$(STUDY_BIN)/oobleck-plot series $$< --x strain --y q6_global -o $$@
endef
$(foreach m,$(ORDER_MIXES),$(eval $(call ordering_mix,$(m))))

.PHONY: study-ordering
study-ordering: $(foreach m,$(ORDER_MIXES),$(ORDER_OUT)/q6-n$(N)-$(m).png)
	$(call manifest,$(ORDER_OUT),$(foreach m,$(ORDER_MIXES),$(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$(m)))
	@for m in $(ORDER_MIXES); do echo "$$m:"; cat $(ORDER_OUT)/n$(N)-phi$(ORDER_PHI)-$$m/order.csv | head -3; done
	@echo "study-ordering results are in $(ORDER_OUT)/"
