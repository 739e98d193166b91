//! The scene: which physics a run switches on, and how it is stepped and written.
//!
//! A scene is a TOML file deserialised with serde; unknown keys are rejected and
//! every number is range-checked in [`Scene::validate`]. `--set section.key=value`
//! overrides are applied to the TOML tree before deserialisation, so a sweep needs
//! no copies of a scene. Every setting's meaning, unit and range is stated once, in
//! [`settings::SETTINGS`], from which the documented default scene (`oobleck-shear
//! --print-scene`), the range checks and `docs/scene.md` are generated; the defaults are
//! those of `Scene::default()`. A section that is exactly a physics parameter set is that
//! type (`[solver]`: [`SolverParams`], `[friction]`: [`FrictionParams`]); the others take the
//! defaults of their physical fields from the physics types (`LubricationParams`,
//! `OneBodyParams`, `ContactParams`, `StepParams`, ...), so each default is stated once.
//!
//! Units (rate control): lengths in the smallest radius `a`, time in `1/gamma_dot`,
//! forces in `F0 = 6 pi eta0 a^2 gamma_dot`, stiffnesses in `F0 / a`. The other unit
//! systems ([`UnitSystem`]) take a force that does not depend on the shear rate as the
//! unit: the repulsion, the critical load, or the thermal force `kT/a` (Brownian runs,
//! [`oobleck::brownian`]).

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::settings;
use oobleck::assembly::{SolverMethod, SolverParams};
use oobleck::contact::{ContactModel, ContactParams, FrictionParams};
use oobleck::flow::{FlowParams, FlowType};
use oobleck::integrate::{Integrator, StepParams};
use oobleck::lubrication::{Lubrication, LubricationParams, Regularisation};
use oobleck::onebody::{OneBody, OneBodyFactors, OneBodyParams};
use oobleck::protocol::{ControlMode, ControlStep};
use oobleck_formats::UnitSystem;

/// Largest spring stiffness a scene or the adaptation may set, force per a.
pub const STIFFNESS_MAX: f64 = 1e9;

/// Hydrodynamic interactions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HydroScene {
    /// Pair lubrication level.
    pub lubrication: Lubrication,
    /// Gap regularisation.
    pub regularisation: Regularisation,
    /// Regularisation gap `delta`, in units of the pair's mean radius.
    pub delta: f64,
    /// Lubrication acts while the gap (in units of the pair's mean radius) is below this.
    pub xi_max: f64,
    /// One-body resistance model.
    pub one_body: OneBody,
    /// Constant factor `s` for `one_body = "constant"`.
    pub one_body_factor: f64,
    /// `phi_max` for `one_body = "phi-max"`.
    pub phi_max: f64,
    /// Include the one-body (Einstein) stresslet (20/3) pi eta a^3 E in the stress.
    pub einstein_stresslet: bool,
}

impl Default for HydroScene {
    fn default() -> Self {
        let (l, o) = (LubricationParams::default(), OneBodyParams::default());
        HydroScene {
            lubrication: l.level,
            regularisation: l.regularisation,
            delta: l.delta,
            xi_max: l.xi_max,
            one_body: o.model,
            one_body_factor: o.factor,
            phi_max: o.phi_max,
            einstein_stresslet: o.einstein_stresslet,
        }
    }
}

/// Normal contact forces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactScene {
    /// Contact model.
    pub model: ContactModel,
    /// Normal spring stiffness, units of force / a.
    pub kn: f64,
    /// Contact relaxation time of the `lfdem` model: its normal dashpot factor is `4 kn tau`;
    /// 0 = the lubrication's `1/delta` instead. Units of time.
    pub tau: f64,
    /// Cohesive (pull-off) force `F_a`: a contact persists while `kn delta + F_a >= 0`,
    /// units of force; 0 = none.
    pub cohesion: f64,
    /// Strain from the start of the run during which kn and kt are adapted at every
    /// series row to keep the largest overlap and tangential stretch near their targets; 0 = fixed.
    pub adapt_strain: f64,
    /// Target of the largest overlap while adapting, units of a.
    pub overlap_target: f64,
    /// Target of the largest tangential stretch while adapting, units of a.
    pub stretch_target: f64,
}

impl Default for ContactScene {
    fn default() -> Self {
        let c = ContactParams::default();
        ContactScene {
            model: c.model,
            kn: c.kn,
            tau: c.tau,
            cohesion: c.cohesion,
            adapt_strain: 0.0,
            overlap_target: 0.05,
            stretch_target: 0.05,
        }
    }
}

/// Electrostatic double-layer repulsion `F_R = F_R0 (2 a_p a_q / (a_p + a_q)) exp(-h / lambda_D)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RepulsionScene {
    /// `F_R0`, the repulsion at contact between two spheres of radius a, units of force; 0 = none.
    pub force: f64,
    /// Debye length `lambda_D`, units of a.
    pub debye_length: f64,
}

impl Default for RepulsionScene {
    fn default() -> Self {
        RepulsionScene { force: 0.0, debye_length: 0.02 }
    }
}

/// Rate or stress control, and the unit system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControlScene {
    /// Rate or stress control.
    pub mode: ControlMode,
    /// Unit system.
    pub units: UnitSystem,
    /// Imposed shear rate (rate control), units of the unit system's rate; must be 1 in rate units.
    pub shear_rate: f64,
    /// Imposed shear stress sigma_xy (stress control), units of the unit system's stress.
    pub stress: f64,
    /// Strain (from the start of the run) at which the direction of shear reverses; 0 = never.
    pub reverse_at: f64,
    /// A stepped sequence: from each step's strain (from the start of the run) on, the
    /// imposed rate or stress is the step's value.
    pub steps: Vec<ControlStep>,
}

impl Default for ControlScene {
    fn default() -> Self {
        ControlScene { mode: ControlMode::Rate, units: UnitSystem::Rate, shear_rate: 1.0, stress: 1.0, reverse_at: 0.0, steps: Vec::new() }
    }
}

/// Time stepping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeScene {
    /// Integrator.
    pub integrator: Integrator,
    /// Largest non-affine displacement per step, units of a, of all but a fraction
    /// `disp_fraction` of the particles.
    pub disp_max: f64,
    /// Fraction of the particles allowed to move farther than `disp_max` in a step,
    /// rounded down to a number of particles: below `1 / disp_fraction` particles the step
    /// is set by the fastest one; 0 = always by the fastest one (see
    /// `integrate::step_speed`). With friction as many frictional contacts may slide
    /// farther than `disp_max` (`integrate::contact_step_speed`).
    pub disp_fraction: f64,
    /// No particle moves farther than `disp_cap * disp_max` in a step.
    pub disp_cap: f64,
    /// Smallest allowed step, units of 1/gamma_dot; a smaller step needed ends the run.
    pub dt_min: f64,
    /// Largest allowed step, as a strain `gamma_dot dt` (the step in 1/gamma_dot in rate units).
    pub dt_max: f64,
    /// Fixed step (0 = adaptive), units of 1/gamma_dot; for convergence studies.
    pub dt_fixed: f64,
    /// Total strain to run.
    pub strain: f64,
    /// Largest step as a fraction of the relaxation time of a friction spring against the
    /// smallest resistance that damps it (see `integrate::SpringStepLimits`); 0 = no such
    /// limit (the displacement limit alone).
    pub spring_step_fraction: f64,
    /// Time after which the run ends even if `strain` is not reached (a jammed
    /// stress-controlled run), units of time; 0 = no limit.
    pub time_max: f64,
    /// Error control: the largest local error of a step, units of a (see
    /// `integrate::StepParams::tolerance`); 0 = the displacement rule `disp_max`; unset: the
    /// calibrated tolerance of the system ([`Scene::resolve_calibrated`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Under error control, the springs of sticking contacts act implicitly over the step
    /// (see `integrate::StepParams::implicit_springs`).
    pub implicit_springs: bool,
}

impl Default for TimeScene {
    fn default() -> Self {
        let t = StepParams::default();
        TimeScene {
            integrator: t.integrator,
            disp_max: t.disp_max,
            disp_fraction: t.disp_fraction,
            disp_cap: t.disp_cap,
            dt_min: t.dt_min,
            dt_max: t.dt_max,
            dt_fixed: t.dt_fixed,
            strain: 5.0,
            spring_step_fraction: t.spring_step_fraction,
            time_max: 0.0,
            tolerance: t.tolerance,
            implicit_springs: t.implicit_springs,
        }
    }
}

/// Neighbour list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NeighbourScene {
    /// Skin beyond the interaction range kept in the pair list (and in the sparsity
    /// pattern of the resistance matrix), units of a.
    pub skin: f64,
}

impl Default for NeighbourScene {
    fn default() -> Self {
        NeighbourScene { skin: oobleck::integrate::SimParams::default().skin }
    }
}

/// Brownian forces (thermal fluctuations), off by default; see [`oobleck::brownian`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BrownianScene {
    /// Peclet number `Pe = 6 pi eta0 a^3 gamma_dot / kT` in rate units (kT = 1/Pe in units of
    /// `F0 a`); 0 = no Brownian force. In `control.units = "brownian"` it stays 0 (the
    /// Peclet number is then the shear rate).
    pub pe: f64,
    /// Seed of the ChaCha8 random stream of the Brownian forces.
    pub seed: u64,
    /// Largest root-mean-square Brownian displacement per step of a free sphere of the
    /// smallest radius, `sqrt(2 D0 dt)` with `D0 = kT / (6 pi eta0 a_min)`, units of a:
    /// bounds the step.
    pub step_disp: f64,
}

impl Default for BrownianScene {
    fn default() -> Self {
        BrownianScene { pe: 0.0, seed: 1, step_disp: StepParams::default().brownian_step_disp }
    }
}

/// Outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputScene {
    /// Strain between rows of `series.parquet` (stress averaged over the interval); a last row ends the run.
    pub series_interval: f64,
    /// Strain between snapshots in `frames.h5` and `interactions.parquet`, the first at the start (0 = none).
    pub frame_interval: f64,
    /// Write `interactions.parquet` with the per-pair forces at each frame.
    pub interactions: bool,
    /// Strain between checkpoints (`checkpoint.toml`, for `--resume`), taken at series rows (0 = none).
    pub checkpoint_interval: f64,
}

impl Default for OutputScene {
    fn default() -> Self {
        OutputScene { series_interval: 0.01, frame_interval: 0.5, interactions: true, checkpoint_interval: 1.0 }
    }
}

/// A complete scene.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scene {
    /// Hydrodynamics.
    pub hydro: HydroScene,
    /// Normal contacts and cohesion.
    pub contact: ContactScene,
    /// Friction.
    pub friction: FrictionParams,
    /// Double-layer repulsion.
    pub repulsion: RepulsionScene,
    /// The imposed flow.
    pub flow: FlowParams,
    /// Rate or stress control and units.
    pub control: ControlScene,
    /// Time stepping.
    pub time: TimeScene,
    /// Neighbour list.
    pub neighbour: NeighbourScene,
    /// Linear solver.
    pub solver: SolverParams,
    /// Brownian forces.
    pub brownian: BrownianScene,
    /// Outputs.
    pub output: OutputScene,
}

/// A scene that cannot be used, naming the field and the allowed range.
#[derive(Debug, Error)]
pub enum SceneError {
    /// TOML syntax or type error (the message carries line and column).
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    /// A `--set` override that is not `key=value`.
    #[error("--set {0}: expected section.key=value")]
    BadOverride(String),
    /// A number out of its range.
    #[error("{file}: {field} = {value} is out of range: allowed {range}")]
    Range { file: String, field: &'static str, value: f64, range: &'static str },
    /// Settings that contradict each other.
    #[error("{file}: {message}")]
    Inconsistent { file: String, message: String },
}

impl Scene {
    /// Parse a scene from TOML text, apply `key=value` overrides, validate (the calibrated
    /// tolerances left unset stay unset: they depend on the packing, [`Scene::resolve_calibrated`]).
    /// `file` names the source in error messages.
    pub fn from_toml(text: &str, overrides: &[String], file: &str) -> Result<Scene, SceneError> {
        let mut tree: toml::Table =
            text.parse().map_err(|e: toml::de::Error| SceneError::Parse { file: file.into(), message: e.to_string() })?;
        crate::suggest::check_keys(&tree, text, overrides, file)?;
        for ov in overrides {
            apply_override(&mut tree, ov)?;
        }
        let scene: Scene = Scene::deserialize(toml::Value::Table(tree))
            .map_err(|e| SceneError::Parse { file: file.into(), message: crate::suggest::annotate(&e.to_string()) })?;
        scene.validate(file)?;
        Ok(scene)
    }

    /// Set the tolerances left unset, `time.tolerance` and `solver.reuse_tol`, to the
    /// calibrated ones of the scene's contact law for `n` particles
    /// ([`oobleck::calibration::for_system`]), so that a run's provenance records the numbers
    /// it used; left unset, the library resolves them the same way.
    pub fn resolve_calibrated(&mut self, n: usize) {
        let calibrated = oobleck::calibration::for_system(self.contact_params().has_friction(), n);
        self.time.tolerance.get_or_insert(calibrated.step);
        self.solver.reuse_tol.get_or_insert(calibrated.cg);
    }

    /// Serialise to TOML (recorded in every output's provenance).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("scene serialises")
    }

    /// Check every number against its range.
    pub fn validate(&self, file: &str) -> Result<(), SceneError> {
        let f = file.to_string();
        let check = |field: &'static str, value: f64, ok: bool, range: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(SceneError::Range { file: f.clone(), field, value, range })
            }
        };
        let tree = toml::Table::try_from(self).expect("a scene serialises to a table");
        for s in settings::SETTINGS {
            let (Some(range), Some(value)) = (s.range, settings::number_at(&tree, s.key)) else { continue };
            check(s.key, value, settings::in_range(value, range, &tree).unwrap_or(false), range)?;
        }
        let ct = &self.control;
        let mut last = 0.0;
        for st in &ct.steps {
            check(
                "control.steps.from",
                st.from,
                st.from > last && st.from < self.time.strain,
                "(previous step's from, time.strain), increasing",
            )?;
            check("control.steps.value", st.value, st.value > 0.0 && st.value <= 1e6, "(0, 1e6]")?;
            last = st.from;
        }
        self.check_consistency(file)?;
        Ok(())
    }
}

impl Scene {
    /// Combinations that cannot work, explained.
    fn check_consistency(&self, file: &str) -> Result<(), SceneError> {
        let bad = |message: String| Err(SceneError::Inconsistent { file: file.into(), message });
        let ct = &self.control;
        match ct.units {
            UnitSystem::Rate => {
                if ct.mode == ControlMode::Stress {
                    return bad("control.mode = \"stress\" needs a force unit that does not depend on the shear rate: set control.units = \"repulsion\", \"critical-load\" or \"brownian\"".into());
                }
                if ct.mode == ControlMode::Rate && !ct.steps.is_empty() {
                    return bad(
                        "control.steps change the shear rate, but in control.units = \"rate\" the shear rate is the unit; use a force unit"
                            .into(),
                    );
                }
                if ct.shear_rate != 1.0 {
                    return bad(format!("control.shear_rate = {} but in control.units = \"rate\" the shear rate is the unit (1); use a force unit to vary it", ct.shear_rate));
                }
            }
            UnitSystem::Repulsion => {
                if self.repulsion.force != 1.0 {
                    return bad(format!(
                        "control.units = \"repulsion\" makes repulsion.force the force unit, so it must be 1 (it is {})",
                        self.repulsion.force
                    ));
                }
            }
            UnitSystem::Brownian => {}
            UnitSystem::CriticalLoad => {
                if self.friction.critical_load != 1.0 {
                    return bad(format!(
                        "control.units = \"critical-load\" makes friction.critical_load the force unit, so it must be 1 (it is {})",
                        self.friction.critical_load
                    ));
                }
                if self.friction.mu == 0.0 {
                    return bad(
                        "control.units = \"critical-load\" needs friction (friction.mu > 0): the critical load only switches friction on"
                            .into(),
                    );
                }
            }
        }
        if self.thermal_energy().is_some() && self.solver.method == SolverMethod::Subdomains {
            return bad("Brownian forces are drawn through the Cholesky factor of the whole resistance matrix: solver.method = \"subdomains\" cannot give them; use \"direct\" or \"auto\"".into());
        }
        if self.brownian.pe > 0.0 && ct.units != UnitSystem::Rate {
            return bad(match ct.units {
                UnitSystem::Brownian => format!("brownian.pe = {} but in control.units = \"brownian\" kT is the unit and the Peclet number is the shear rate (control.shear_rate, or the rate that carries control.stress): leave brownian.pe at 0", self.brownian.pe),
                _ => "brownian.pe sets kT = 1/Pe in rate units only; with a force unit use control.units = \"brownian\" (kT = 1)".into(),
            });
        }
        if self.thermal_energy().is_some() && self.time.integrator != Integrator::Midpoint {
            return bad("Brownian forces need time.integrator = \"midpoint\": its second solve at the midpoint with the same Brownian force supplies the drift kT div R^-1 (Banchio & Brady 2003)".into());
        }
        let fr = &self.friction;
        if self.contact.model == ContactModel::None && (fr.mu > 0.0 || fr.mu_r > 0.0 || self.contact.cohesion > 0.0) {
            return bad("friction and cohesion act in contacts: they need contact.model = \"spring\" or \"lfdem\"".into());
        }
        if fr.critical_load > 0.0 && fr.mu == 0.0 && fr.mu_r == 0.0 {
            return bad("friction.critical_load is set but there is no friction to switch (friction.mu and friction.mu_r are 0)".into());
        }
        let fl = &self.flow;
        if (fl.kind == FlowType::Mixed) != (fl.lambda > 0.0) {
            return bad(if fl.kind == FlowType::Mixed {
                "flow.type = \"mixed\" needs its flow-type parameter flow.lambda in (0, 1] (0 would be simple shear)".into()
            } else {
                format!("flow.lambda = {} is the parameter of flow.type = \"mixed\", but flow.type = \"{}\": leave flow.lambda at 0 or set flow.type = \"mixed\"", fl.lambda, fl.kind.name())
            });
        }
        if self.flow.kind != FlowType::SimpleShear {
            let name = self.flow.kind.name();
            if ct.mode == ControlMode::Stress {
                return bad(format!("control.mode = \"stress\" imposes the shear stress sigma_xy, which only simple shear has; flow.type = \"{name}\" needs control.mode = \"rate\""));
            }
            if ct.reverse_at > 0.0 {
                return bad(format!("control.reverse_at reverses the shear; flow.type = \"{name}\" has no reversal (its box follows the extension only forward): leave it at 0"));
            }
        }
        if ct.mode == ControlMode::Stress && self.time.dt_fixed > 0.0 {
            return bad("time.dt_fixed fixes a step in time, but under stress control the strain per step follows the rate: use the adaptive step (dt_fixed = 0)".into());
        }
        self.check_hydro(file)?;
        self.check_lfdem(file)
    }

    /// Lubrication and one-body settings that would leave `R` without positive dissipation.
    fn check_hydro(&self, file: &str) -> Result<(), SceneError> {
        let bad = |message: String| Err(SceneError::Inconsistent { file: file.into(), message });
        let h = &self.hydro;
        let has_log = h.lubrication.has_log_terms();
        // the largest gap at which the near-field forms are evaluated
        let reach = match h.regularisation {
            Regularisation::Shift => h.xi_max + h.delta,
            Regularisation::Cutoff => h.xi_max,
        };
        if has_log && reach > 1.0 {
            let limit = match h.regularisation {
                Regularisation::Shift => "1 - hydro.delta",
                Regularisation::Cutoff => "1",
            };
            return bad(format!(
                "hydro.xi_max = {} is out of range with hydro.lubrication = \"{}\": the log terms log(1/xi) are evaluated up to xi = {reach} and are negative beyond xi = 1, where the pair's tangential blocks would dissipate negatively; allowed (0, {limit}] (or \"squeeze\", which has no log terms)",
                h.xi_max,
                lubrication_name(h.lubrication)
            ));
        }
        match (h.one_body, h.lubrication) {
            (OneBody::KumarSqueeze, Lubrication::Full | Lubrication::Tangential) => {
                return bad(format!("hydro.one_body = \"kumar-squeeze\" is Kumar's fit for squeeze-level lubrication, but hydro.lubrication = \"{}\" has log terms: use \"kumar-full\" (or lubrication \"squeeze\")", lubrication_name(h.lubrication)));
            }
            (OneBody::KumarFull, Lubrication::Squeeze | Lubrication::None) => {
                return bad(format!("hydro.one_body = \"kumar-full\" is Kumar's fit for log-level lubrication, but hydro.lubrication = \"{}\": use \"kumar-squeeze\" (or lubrication \"full\")", lubrication_name(h.lubrication)));
            }
            _ => {}
        }
        Ok(())
    }

    /// Check that the one-body resistances stay positive at the packing's volume fraction
    /// `phi`: they are what keeps `R` positive definite for pairs out of lubrication range.
    /// `file` names the scene in the error.
    pub fn check_one_body_at(&self, phi: f64, file: &str) -> Result<(), SceneError> {
        let f = OneBodyFactors::new(&self.one_body_params(), phi);
        let uses_rotation = self.model_params().needs_rotation();
        if f.fu > 0.0 && (!uses_rotation || f.tw > 0.0) {
            return Ok(());
        }
        let why = match self.hydro.one_body {
            OneBody::PhiMax => format!("(phi_max - phi)/phi_max = {:.4} with hydro.phi_max = {}: set hydro.phi_max above phi", f.fu, self.hydro.phi_max),
            _ => format!("Kumar's fit gives a translational factor {:.4} and a rotational factor {:.4} there (the fits hold below phi of about 0.65): use \"stokes\" or \"constant\"", f.fu, f.tw),
        };
        Err(SceneError::Inconsistent {
            file: file.into(),
            message: format!(
                "hydro.one_body = \"{}\" at the packing's phi = {phi:.4}: the one-body drag is not positive, {why}",
                one_body_name(self.hydro.one_body)
            ),
        })
    }

    /// The combinations the `lfdem` contact model (the C++ LF-DEM code's) supports.
    fn check_lfdem(&self, file: &str) -> Result<(), SceneError> {
        let bad = |message: String| Err(SceneError::Inconsistent { file: file.into(), message });
        let c = &self.contact;
        if c.model == ContactModel::SpringDashpot {
            return bad("contact.model = \"spring-dashpot\" is retired: its normal dashpot 4 kn tau alone was not the C++ LF-DEM code's in-contact resistance (that code's normal dashpot is kn tau for two equal spheres, with the pair's tangential blocks beside it); use \"lfdem\" for that code's model, or \"spring\"".into());
        }
        if c.model != ContactModel::Lfdem {
            if c.tau == 0.0 {
                return bad("contact.tau = 0 means the lubrication's 1/delta in the \"lfdem\" model only; with another model leave it at its default".into());
            }
            return Ok(());
        }
        match self.hydro.lubrication {
            Lubrication::Squeeze | Lubrication::Tangential => {}
            other => {
                return bad(format!(
                    "contact.model = \"lfdem\" is the C++ LF-DEM code's model, whose lubrication is \"normal\" (hydro.lubrication = \"squeeze\") or \"tangential\" (hydro.lubrication = \"tangential\"); hydro.lubrication = \"{}\" {}",
                    lubrication_name(other),
                    if other == Lubrication::Full { "adds the log terms of X^A, X^G and X^M, which that code does not have" } else { "leaves its in-contact dashpot without the lubrication it replaces" }
                ));
            }
        }
        if self.hydro.regularisation != Regularisation::Shift {
            return bad(
                "contact.model = \"lfdem\": that code evaluates lubrication at xi + delta: set hydro.regularisation = \"shift\"".into()
            );
        }
        if self.contact_params().has_friction() && self.friction.tau_t > 0.0 {
            return bad(format!("friction.tau_t = {}: contact.model = \"lfdem\" has no separate tangential dashpot (that code refuses one with lubrication: its tangential in-contact resistance is the pair's log(1/delta) blocks); set friction.tau_t = 0", self.friction.tau_t));
        }
        if c.cohesion > 0.0 {
            return bad("contact.cohesion: the cohesive contacts of oobleck have not been checked against the C++ LF-DEM code's; contact.model = \"lfdem\" does not take them".into());
        }
        if self.thermal_energy().is_some() {
            return bad("Brownian forces with contact.model = \"lfdem\": that code's Brownian stress has not been checked against oobleck's; use contact.model = \"spring\"".into());
        }
        Ok(())
    }
}

/// The scene name of a lubrication level (as written in TOML).
fn lubrication_name(l: Lubrication) -> String {
    toml_name(&l)
}

/// The scene name of a one-body model (as written in TOML).
fn one_body_name(o: OneBody) -> String {
    toml_name(&o)
}

/// The TOML spelling of a unit enum value.
fn toml_name<T: Serialize>(v: &T) -> String {
    toml::Value::try_from(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Apply one `section.key=value` override to a TOML tree. The value is read as a
/// TOML value (number, boolean, quoted string); a bare word is taken as a string.
fn apply_override(tree: &mut toml::Table, ov: &str) -> Result<(), SceneError> {
    let (path, raw) = ov.split_once('=').ok_or_else(|| SceneError::BadOverride(ov.into()))?;
    let value: toml::Value = format!("v = {raw}")
        .parse::<toml::Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.trim().to_string()));
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(SceneError::BadOverride(ov.into()));
    }
    let mut node = tree;
    for k in &keys[..keys.len() - 1] {
        let entry = node.entry(k.to_string()).or_insert_with(|| toml::Value::Table(Default::default()));
        node = entry.as_table_mut().ok_or_else(|| SceneError::BadOverride(ov.into()))?;
    }
    node.insert(keys[keys.len() - 1].to_string(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_and_errors() {
        let s = Scene::from_toml("", &["hydro.lubrication=squeeze".into(), "contact.kn=2e3".into()], "x").unwrap();
        assert_eq!(s.hydro.lubrication, Lubrication::Squeeze);
        assert_eq!(s.contact.kn, 2e3);
        assert!(!s.model_params().needs_rotation());
        let e = Scene::from_toml("[hydro]\nxi_mx = 0.3\n", &[], "bad.toml").unwrap_err().to_string();
        assert!(e.contains("xi_mx") && e.contains("bad.toml"), "{e}");
        let e = Scene::from_toml("[hydro]\ndelta = -1\n", &[], "bad.toml").unwrap_err().to_string();
        assert!(e.contains("hydro.delta") && e.contains("(0, 0.1]"), "{e}");
        let e = Scene::from_toml("[time]\ndisp_fraction = 0.5\n", &[], "bad.toml").unwrap_err().to_string();
        assert!(e.contains("time.disp_fraction") && e.contains("[0, 0.01]") && e.contains("bad.toml"), "{e}");
        let e = Scene::from_toml("", &["time.disp_cap=0.5".into()], "x.toml").unwrap_err().to_string();
        assert!(e.contains("time.disp_cap") && e.contains("[1, 100]"), "{e}");
    }

    /// The guards of the hydrodynamic model and of the lfdem contact model: each refusal names
    /// the field and says why (log terms negative beyond xi = 1, Kumar's fits for the other
    /// lubrication level, a one-body drag that vanishes at the packing's phi, the C++ LF-DEM
    /// code's lubrication levels and settings, the retired spring-dashpot).
    #[test]
    fn hydro_and_lfdem_guards() {
        let err =
            |set: &[&str]| Scene::from_toml("", &set.iter().map(|s| s.to_string()).collect::<Vec<_>>(), "g.toml").unwrap_err().to_string();
        let ok = |set: &[&str]| Scene::from_toml("", &set.iter().map(|s| s.to_string()).collect::<Vec<_>>(), "g.toml").unwrap();
        let e = err(&["hydro.xi_max=1.5"]);
        assert!(e.contains("hydro.xi_max") && e.contains("1 - hydro.delta") && e.contains("g.toml"), "{e}");
        ok(&["hydro.xi_max=1.5", "hydro.lubrication=squeeze"]);
        ok(&["hydro.xi_max=0.999"]);
        assert!(err(&["hydro.xi_max=0.9995"]).contains("hydro.xi_max"), "xi_max + delta above 1");
        let e = err(&["hydro.one_body=kumar-squeeze"]);
        assert!(e.contains("kumar-squeeze") && e.contains("\"full\""), "{e}");
        assert!(err(&["hydro.one_body=kumar-full", "hydro.lubrication=squeeze"]).contains("kumar-full"));
        let s = ok(&["hydro.one_body=phi-max", "hydro.phi_max=0.6"]);
        let e = s.check_one_body_at(0.62, "g.toml").unwrap_err().to_string();
        assert!(e.contains("phi-max") && e.contains("hydro.phi_max") && e.contains("0.62"), "{e}");
        assert!(s.check_one_body_at(0.55, "g.toml").is_ok());
        let s = ok(&["hydro.one_body=kumar-full"]);
        assert!(s.check_one_body_at(0.70, "g.toml").is_err() && s.check_one_body_at(0.55, "g.toml").is_ok());
        let e = err(&["contact.model=spring-dashpot"]);
        assert!(e.contains("retired") && e.contains("\"lfdem\""), "{e}");
        let e = err(&["contact.model=lfdem"]);
        assert!(e.contains("hydro.lubrication") && e.contains("X^A"), "{e}");
        ok(&["contact.model=lfdem", "hydro.lubrication=tangential"]);
        ok(&["contact.model=lfdem", "hydro.lubrication=squeeze", "contact.tau=0"]);
        let e = err(&["contact.model=lfdem", "hydro.lubrication=tangential", "friction.mu=1"]);
        assert!(e.contains("friction.tau_t"), "{e}");
        ok(&["contact.model=lfdem", "hydro.lubrication=tangential", "friction.mu=1", "friction.tau_t=0"]);
        assert!(err(&["contact.tau=0"]).contains("contact.tau"));
        assert!(err(&["contact.model=lfdem", "hydro.lubrication=tangential", "hydro.regularisation=cutoff"]).contains("shift"));
    }

    /// Brownian forces: kT = 1/Pe in rate units, 1 in Brownian units (docs/model.md); the
    /// combinations that cannot work are refused naming the field.
    #[test]
    fn brownian_units_and_refusals() {
        let ov = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(Scene::default().thermal_energy(), None, "off by default");
        let s = Scene::from_toml("", &ov(&["brownian.pe=20", "time.integrator=midpoint"]), "x").unwrap();
        assert_eq!(s.thermal_energy(), Some(0.05));
        let s = Scene::from_toml(
            "",
            &ov(&["control.units=brownian", "control.mode=stress", "control.stress=30", "time.integrator=midpoint"]),
            "x",
        )
        .unwrap();
        assert_eq!(s.thermal_energy(), Some(1.0));
        let e = Scene::from_toml("", &ov(&["brownian.pe=20"]), "x").unwrap_err().to_string();
        assert!(e.contains("time.integrator") && e.contains("midpoint"), "{e}");
        let e = Scene::from_toml("", &ov(&["control.units=brownian", "brownian.pe=20", "time.integrator=midpoint"]), "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("brownian.pe") && e.contains("control.shear_rate"), "{e}");
        let e =
            Scene::from_toml("", &ov(&["control.units=repulsion", "repulsion.force=1", "brownian.pe=20", "time.integrator=midpoint"]), "x")
                .unwrap_err()
                .to_string();
        assert!(e.contains("brownian.pe") && e.contains("\"brownian\""), "{e}");
        let e = Scene::from_toml("", &ov(&["brownian.step_disp=0.5"]), "x").unwrap_err().to_string();
        assert!(e.contains("brownian.step_disp") && e.contains("(0, 0.2]"), "{e}");
    }
}
