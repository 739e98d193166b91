# The shipped N = 500 scenes (data/scenes/frictionless-phi0.50/0.55.toml) to strain 5,
# then their steady-state summaries (oobleck-viscosity). Long: about 2-3 CPU minutes each.
SCENES_OUT := $(OUT)/scenes

check-scenes: $(RELEASE)/oobleck-pack.sha256 $(RELEASE)/oobleck-shear.sha256 $(RELEASE)/oobleck-viscosity.sha256
	@mkdir -p $(SCENES_OUT)
	@for phi in 0.50 0.55; do \
	  $(RELEASE)/oobleck-pack --n 500 --phi $$phi --seed 1 -o $(SCENES_OUT)/pack-$$phi.h5 && \
	  $(LAUNCH) $(RELEASE)/oobleck-shear --scene data/scenes/frictionless-phi$$phi.toml --packing $(SCENES_OUT)/pack-$$phi.h5 --out $(SCENES_OUT)/phi$$phi --threads $(SHEAR_THREADS) || exit 1; \
	done
	@for phi in 0.50 0.55; do $(RELEASE)/oobleck-viscosity $(SCENES_OUT)/phi$$phi; done
