# check-lfdem: oobleck's LF-DEM compatibility mode against the C++ LF-DEM code's own
# time series (ryseto/LF_DEM at 00fa7cc0, data/reference/lfdem/README.md).
#
#   make check-lfdem [LFDEM_SET="--set KEY=VALUE ..."] [LFDEM_TAG=lfdem] [LFDEM_STRAIN=S]
#        [LFDEM_FROM=F LFDEM_TO=T] [LFDEM_BLOCKS=5] [LFDEM_SCENES="frictionless frictional"]
#
# Per scene (frictionless: phi = 0.55, LF-DEM's own configuration, window strain (1, 3];
# frictional: mu = 1, phi = 0.52, window (1, 2]), in $(LFDEM_OUT)/TAG/SCENE/:
#   pack.h5     oobleck-pack --from-lfdem of the reference configuration,
#   scene.toml  oobleck-shear --from-lfdem-params of the reference parameter file,
#   run/        the shear run (file target run/final.h5: a second make is a no-op, a killed
#               run resumes; time.strain is the window's end, then the LFDEM_SET overrides),
#   run-tol-X/  for each X of LFDEM_REALIZATIONS_SCENE, a realization of the same run at the
#               CG tolerance solver.reuse_tol = X (round-off apart: the frictional scene is
#               chaotic, and one realization's block errors understate the scatter of its
#               window means; BENCHMARKS.md, "Fidelity to the C++ LF-DEM code"). With
#               realizations the comparison is of their ensemble (oobleck-viscosity
#               --against-lfdem with every run: their mean, and the larger of their scatter's
#               and their block errors' standard error); LFDEM_REALIZATIONS_SCENE= (empty)
#               compares the one run.
#   check.csv, check.status  the comparison's table and exit status,
# and the markdown table docs/lfdem-check-SCENE.md (tag lfdem) or docs/lfdem-check-TAG-SCENE.md.
# check-lfdem fails when a quantity of a scene differs from LF-DEM by more than 2 combined
# standard errors (oobleck-viscosity --against-lfdem, exit status 3); the tables are kept.
#
# The default model's table: make check-lfdem LFDEM_TAG=default
#   LFDEM_SET="--set contact.model=spring --set hydro.lubrication=full"
# A short run to see the pipeline through (minutes, not hours; window (0, S]), its tables
# kept out of docs/:
#   make check-lfdem LFDEM_STRAIN=0.05 LFDEM_TAG=short LFDEM_DOCS=data/runs/check-lfdem/short
# Changing LFDEM_SET, LFDEM_STRAIN or the window reruns the runs of that tag (the stamp
# TAG/SCENE/run.args holds the arguments). The runs take many CPU minutes each at full
# length (the README's LF-DEM costs: about 475 and 550 CPU s per unit strain); `make -j 2`
# runs the two scenes side by side.

LFDEM_REF    ?= data/reference/lfdem
LFDEM_OUT    ?= $(OUT)/check-lfdem
LFDEM_DOCS   ?= docs
LFDEM_TAG    ?= lfdem
LFDEM_SET    ?=
LFDEM_STRAIN ?=
LFDEM_FROM   ?=
LFDEM_TO     ?=
LFDEM_BLOCKS ?= 5
LFDEM_SCENES ?= frictionless frictional

# The reference inputs and windows of each scene.
LFDEM_CONF_frictionless   := D3N500VF0.55Bidi1.4_0.5Cubic_1_.dat
LFDEM_PARAMS_frictionless := params_frictionless.txt
LFDEM_DATA_frictionless   := data_phi055_frictionless.dat
LFDEM_FROM_frictionless   ?= 1
LFDEM_TO_frictionless     ?= 3
LFDEM_CONF_frictional     := D3N500VF0.52Bidi1.4_oobleck_seed2.dat
LFDEM_PARAMS_frictional   := params_frictional.txt
LFDEM_DATA_frictional     := data_phi052_mu1.dat
LFDEM_FROM_frictional     ?= 1
LFDEM_TO_frictional       ?= 2
# Realizations besides `run` (solver.reuse_tol values around the default 3e-4): the
# frictional trajectory parts from its realizations within the window, the frictionless one
# follows LF-DEM's own to the window's end (its table matches to the third digit), so it
# needs none.
LFDEM_REALIZATIONS_frictionless ?=
LFDEM_REALIZATIONS_frictional   ?= 2.9e-4 3.1e-4 2.8e-4
# LF-DEM's CPU seconds per unit strain (the README's "Cost" figures: idle, one BLAS thread).
LFDEM_CPU_frictionless    ?= 475
LFDEM_CPU_frictional      ?= 550

# $(1) scene: the window. LFDEM_FROM/LFDEM_TO replace both scenes' windows; LFDEM_STRAIN
# alone gives the window (0, LFDEM_STRAIN].
lfdem_to   = $(or $(LFDEM_TO),$(LFDEM_STRAIN),$(LFDEM_TO_$(1)))
lfdem_from = $(or $(LFDEM_FROM),$(if $(LFDEM_STRAIN),0),$(LFDEM_FROM_$(1)))
lfdem_dir  = $(LFDEM_OUT)/$(LFDEM_TAG)/$(1)
lfdem_doc  = $(LFDEM_DOCS)/lfdem-check-$(if $(filter lfdem,$(LFDEM_TAG)),,$(LFDEM_TAG)-)$(1).md
# the run's extra arguments: strain to the window's end, then the overrides
lfdem_args = --set time.strain=$(call lfdem_to,$(1)) $(LFDEM_SET)
# the run directories compared: the run and its realizations
lfdem_runs = $(call lfdem_dir,$(1))/run $(foreach x,$(LFDEM_REALIZATIONS_$(1)),$(call lfdem_dir,$(1))/run-tol-$(x))

# $(1) scene: pack, scene, run and comparison.
define lfdem_scene
$(call lfdem_dir,$(1))/pack.h5: $(LFDEM_REF)/$(LFDEM_CONF_$(1)) $(STUDY_BIN)/oobleck-pack.sha256
	@mkdir -p $$(dir $$@)
	$(STUDY_BIN)/oobleck-pack --from-lfdem $$< -o $$@ > /dev/null

$(call lfdem_dir,$(1))/scene.toml: $(LFDEM_REF)/$(LFDEM_PARAMS_$(1)) $(STUDY_BIN)/oobleck-shear.sha256
	@mkdir -p $$(dir $$@)
	$(STUDY_BIN)/oobleck-shear --from-lfdem-params $$< --scene-out $$@

$(call shear_run,$(call lfdem_dir,$(1))/run,$(call lfdem_dir,$(1))/scene.toml,$(call lfdem_dir,$(1))/pack.h5,$(call lfdem_args,$(1)))
$(foreach x,$(LFDEM_REALIZATIONS_$(1)),$(eval $(call shear_run,$(call lfdem_dir,$(1))/run-tol-$(x),$(call lfdem_dir,$(1))/scene.toml,$(call lfdem_dir,$(1))/pack.h5,$(call lfdem_args,$(1)) --set solver.reuse_tol=$(x))
$(call lfdem_dir,$(1))/run-tol-$(x)/final.h5: $(call lfdem_dir,$(1))/run.args))

# the stamp of the run's arguments: created with the run, rewritten when make reads this
# file if its text differs (so `make -n` sees the change too)
$(call lfdem_dir,$(1))/run/final.h5: $(call lfdem_dir,$(1))/run.args
$(call lfdem_dir,$(1))/run.args:
	@mkdir -p $$(dir $$@) && echo '$(strip $(call lfdem_args,$(1)))' > $$@
$(if $(wildcard $(call lfdem_dir,$(1))/run.args),$(shell [ "`cat $(call lfdem_dir,$(1))/run.args`" = '$(strip $(call lfdem_args,$(1)))' ] || echo '$(strip $(call lfdem_args,$(1)))' > $(call lfdem_dir,$(1))/run.args))

# the comparison: the table is written whatever the verdict, the status kept for check-lfdem
$(call lfdem_doc,$(1)) $(call lfdem_dir,$(1))/check.status &: $(foreach r,$(call lfdem_runs,$(1)),$(r)/final.h5) $(LFDEM_REF)/$(LFDEM_DATA_$(1)) $(STUDY_BIN)/oobleck-viscosity.sha256
	@mkdir -p $(LFDEM_DOCS)
	@$(STUDY_BIN)/oobleck-viscosity $(call lfdem_runs,$(1)) --against-lfdem $(LFDEM_REF)/$(LFDEM_DATA_$(1)) \
	  --from $(call lfdem_from,$(1)) --to $(call lfdem_to,$(1)) --blocks $(LFDEM_BLOCKS) \
	  --lfdem-cpu-per-strain $(LFDEM_CPU_$(1)) \
	  --markdown $(call lfdem_doc,$(1)) --csv $(call lfdem_dir,$(1))/check.csv; \
	  s=$$$$?; echo $$$$s > $(call lfdem_dir,$(1))/check.status; [ $$$$s -eq 0 ] || [ $$$$s -eq 3 ]
endef
$(foreach s,$(LFDEM_SCENES),$(eval $(call lfdem_scene,$(s))))

.PHONY: check-lfdem
check-lfdem: $(foreach s,$(LFDEM_SCENES),$(call lfdem_doc,$(s)) $(call lfdem_dir,$(s))/check.status)
	@fail=0; for s in $(LFDEM_SCENES); do \
	  st=$$(cat $(LFDEM_OUT)/$(LFDEM_TAG)/$$s/check.status); \
	  if [ "$$st" = 0 ]; then echo "check-lfdem $(LFDEM_TAG) $$s: every quantity within 2 combined SE of LF-DEM"; \
	  else echo "check-lfdem $(LFDEM_TAG) $$s: quantities outside 2 combined SE of LF-DEM (status $$st)"; fail=1; fi; \
	done; \
	echo "tables: $(foreach s,$(LFDEM_SCENES),$(call lfdem_doc,$(s)))"; exit $$fail
