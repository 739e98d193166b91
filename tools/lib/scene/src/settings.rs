//! The table of scene settings: every key of a scene with its meaning, unit, allowed range
//! and choices, stated once. From it come the documented default scene
//! (`oobleck-shear --print-scene`, [`default_scene_toml`]), the range checks of
//! [`crate::Scene::validate`] and the scene reference `docs/scene.md`
//! ([`reference_markdown`]). The default values are not restated here: they are those of
//! `Scene::default()`, printed from it.
//!
//! A range is written as an interval, `(lo, hi]` with `(`/`)` open and `[`/`]` closed ends;
//! each end is a number or the key of another setting (e.g. `(0, time.dt_max]`).
//! "force", "time" and "stress" in units mean those of the scene's unit system
//! (`control.units`, see [`oobleck_formats::UnitSystem`]).

/// One key of a scene.
#[derive(Clone, Copy, Debug)]
pub struct Setting {
    /// `section.key`, as in the TOML file and in `--set`.
    pub key: &'static str,
    /// What it sets (plain text, sentences).
    pub doc: &'static str,
    /// Unit of the value ("" when it has none).
    pub unit: &'static str,
    /// Allowed interval of a number (see the module documentation).
    pub range: Option<&'static str>,
    /// The allowed values of a choice, as spelled in TOML.
    pub choices: &'static [&'static str],
}

const fn number(key: &'static str, unit: &'static str, range: &'static str, doc: &'static str) -> Setting {
    Setting { key, doc, unit, range: Some(range), choices: &[] }
}

const fn choice(key: &'static str, choices: &'static [&'static str], doc: &'static str) -> Setting {
    Setting { key, doc, unit: "", range: None, choices }
}

const fn other(key: &'static str, unit: &'static str, doc: &'static str) -> Setting {
    Setting { key, doc, unit, range: None, choices: &[] }
}

/// Every scene setting, in the order of the documented default scene.
pub const SETTINGS: &[Setting] = &[
    // [flow]
    choice("flow.type", &["simple-shear", "planar-extension", "mixed"], "The imposed flow, at the generalised rate gamma_dot = sqrt(2 E:E) (the rate of control.shear_rate and of the units). \"simple-shear\": U_inf = gamma_dot y e_x in a Lees-Edwards box; \"planar-extension\": U_inf = eps_dot (x e_x - y e_y) with eps_dot = gamma_dot/2, in a Kraynik-Reinelt box (the packing's x-y cross-section must be square; the Hencky strain is time.strain/2); \"mixed\": U_inf = gamma_dot (y e_x + lambda x e_y)/(1 + lambda) with flow.lambda, in a generalised Kraynik-Reinelt box (the packing's ly/lx must be sqrt(3 lambda)). The last two need rate control and a packing at strain 0."),
    number("flow.lambda", "1", "[0, 1]", "Fuller's flow-type parameter of flow.type = \"mixed\", in (0, 1]: 0 would be simple shear, 1 planar extension along the diagonals (vorticity (lambda - 1)/(2 (1 + lambda)), extension rate sqrt(lambda)/(1 + lambda) per unit rate); must stay 0 for the other flows."),
    // [control]
    choice("control.mode", &["rate", "stress"], "Rate control (imposed shear rate) or stress control (imposed shear stress sigma_xy; needs a force unit)."),
    choice("control.units", &["rate", "repulsion", "critical-load", "brownian"], "The unit system: which force is 1. \"rate\": F0 = 6 pi eta0 a^2 gamma_dot (time 1/gamma_dot, stress eta0 gamma_dot); \"repulsion\": repulsion.force = 1; \"critical-load\": friction.critical_load = 1 (time 6 pi eta0 a^2/F, stress F/(6 pi a^2)); \"brownian\": kT/a = 1 (Brownian forces on; time 6 pi eta0 a^3/kT, so the shear rate is the Peclet number)."),
    number("control.shear_rate", "force/(6 pi eta0 a^2)", "(0, 1e6]", "Imposed shear rate under rate control; 1 in rate units."),
    number("control.stress", "force/(6 pi a^2)", "(0, 1e6]", "Imposed shear stress sigma_xy under stress control."),
    number("control.reverse_at", "1", "[0, 1e6]", "Strain (from the start of the run) at which the direction of shear reverses; 0 = never."),
    other("control.steps", "", "A stepped sequence: [[control.steps]] tables with `from` (strain from the start of the run, increasing, below time.strain) and `value` (the rate or stress from then on, in (0, 1e6]). Empty: none."),
    // [hydro]
    choice("hydro.lubrication", &["none", "squeeze", "full", "tangential"], "Pair lubrication. \"squeeze\": the 1/xi terms of X^A, X^G, X^M (no rotations); \"full\": adds the log(1/xi) terms of X^A, X^G, X^M and Y^A, Y^B, Y^C, Y^G, Y^H, Y^M; \"tangential\": the 1/xi terms of X and the log terms of Y only (the C++ LF-DEM code's lubrication_model = tangential)."),
    choice("hydro.regularisation", &["shift", "cutoff"], "Gap regularisation: \"shift\" evaluates at xi + delta (at delta in overlap), \"cutoff\" at max(xi, delta)."),
    number("hydro.delta", "mean radius of the pair", "(0, 0.1]", "Regularisation gap delta."),
    number("hydro.xi_max", "mean radius of the pair", "(0, 2]", "Lubrication acts while the gap xi is below this (with log terms, xi_max + delta must stay below 1)."),
    choice("hydro.one_body", &["stokes", "constant", "phi-max", "kumar-full", "kumar-squeeze"], "One-body resistance: Stokes drag, times one_body_factor (\"constant\"), times (phi_max - phi)/phi_max (\"phi-max\"), or Kumar's 2010 fits for full or squeeze-level lubrication."),
    number("hydro.one_body_factor", "1", "(0, 1]", "The factor s of one_body = \"constant\"."),
    number("hydro.phi_max", "1", "(0, 1)", "phi_max of one_body = \"phi-max\"; must exceed the packing's phi (checked at the start of a run)."),
    other("hydro.einstein_stresslet", "", "Include the one-body (Einstein) stresslet (20/3) pi eta a^3 E in the stress."),
    // [contact]
    choice("contact.model", &["none", "spring", "lfdem"], "Contact model. \"spring\": a normal spring, lubrication continues through contact; \"lfdem\": the C++ LF-DEM code's contacts (lubrication off in contact, a dashpot with the pair's A, B, C blocks at zero gap in its place, springs per unit mean radius; docs/model.md)."),
    number("contact.kn", "force/a", "(0, 1e9]", "Normal spring stiffness."),
    number("contact.tau", "time", "[0, 1]", "Contact relaxation time of \"lfdem\": its normal dashpot factor is 4 kn tau; 0 = the lubrication's 1/delta."),
    number("contact.cohesion", "force", "[0, 1e6]", "Cohesive pull-off force F_a: a contact persists while kn delta + F_a >= 0 (the spring may pull), and friction is limited by mu (F_n + F_a); 0 = none."),
    number("contact.adapt_strain", "1", "[0, 1e6]", "Strain from the start during which kn and kt are adapted at every series row to keep the largest overlap and tangential stretch near their targets (stiffer by max/target, at most 2, when above; softer by 2 when below a quarter of the target); the values used are in series.parquet (kn, kt); at most 1e9, and a spring at 1e9 still above its target stops the run (last good state kept); 0 = fixed stiffness."),
    number("contact.overlap_target", "a", "(0, 0.2]", "Target of the largest overlap while adapting."),
    number("contact.stretch_target", "a", "(0, 0.2]", "Target of the largest tangential stretch while adapting."),
    // [friction]
    number("friction.mu", "1", "[0, 10]", "Static friction coefficient: a contact sticks while |F_t| <= mu (F_n + F_a); 0 = frictionless (no rotational unknowns unless lubrication has log terms)."),
    number("friction.mu_dynamic_ratio", "1", "(0, 1]", "Dynamic friction as a fraction of mu: a sliding contact carries mu_dynamic_ratio mu (F_n + F_a)."),
    number("friction.kt", "force/a", "(0, 1e9]", "Tangential spring stiffness."),
    number("friction.tau_t", "time", "[0, 1]", "Relaxation time of the tangential dashpot 4 kt tau_t on sticking contacts; 0 = none."),
    number("friction.mu_r", "1", "[0, 10]", "Rolling friction coefficient: the rolling spring force is limited to mu_r (F_n + F_a); 0 = none."),
    number("friction.kr", "force/a", "(0, 1e9]", "Rolling spring stiffness."),
    number("friction.critical_load", "force", "[0, 1e6]", "Critical load F_CL: friction acts only while the normal spring force exceeds it (Seto, Mari, Morris & Denn, PRL 111, 218301, 2013); 0 = always frictional."),
    // [repulsion]
    number("repulsion.force", "force", "[0, 1e6]", "F_R0 of the double-layer repulsion F_R = F_R0 (2 a_p a_q/(a_p + a_q)) exp(-h/lambda_D), h the surface gap (held at 0 under overlap); 0 = none."),
    number("repulsion.debye_length", "a", "(0, 1]", "Debye length lambda_D."),
    // [time]
    choice("time.integrator", &["euler", "predictor-corrector", "midpoint"], "Time integrator: forward Euler, predictor-corrector (Heun, second order), or explicit midpoint (second order; required with Brownian forces)."),
    number("time.disp_max", "a", "(0, 0.1]", "Largest non-affine displacement per step of all but a fraction disp_fraction of the particles."),
    number("time.disp_fraction", "1", "[0, 0.01]", "Fraction of the particles that may move farther than disp_max in a step, rounded down to a number of particles: below 1/disp_fraction particles the fastest one sets the step; 0 = always the fastest one. With friction as many frictional contacts may slide farther than disp_max."),
    number("time.disp_cap", "1", "[1, 100]", "No particle moves farther than disp_cap * disp_max in a step."),
    number("time.dt_min", "time", "(0, time.dt_max]", "Smallest allowed step; needing a smaller one ends the run with a diagnostic."),
    number("time.dt_max", "1", "(0, 1]", "Largest allowed step, as a strain gamma_dot dt (in rate units: the step in 1/gamma_dot)."),
    number("time.dt_fixed", "time", "[0, 1]", "A fixed step instead of the adaptive one (for convergence studies); 0 = adaptive."),
    number("time.strain", "1", "(0, 1e6]", "Total strain to run."),
    number("time.spring_step_fraction", "1", "[0, 10]", "Largest step as a fraction of the relaxation time of a friction spring against its smallest damping ((gamma_t + R/2)/kt sliding, (R_rot/2)/(a_pq^2 kr) rolling, R the one-body drag); 0 = no such limit."),
    number("time.tolerance", "a", "[0, 0.01]", "Error control: the largest local error of a step (the step's displacements, and the friction springs it carries to its end after the Coulomb limit, against those of an Euler step) of all but a fraction disp_fraction of the particles and frictional contacts; the step follows it, within dt_max and the friction springs' limit, and a step beyond it is retried shorter. 0 = the displacement rule disp_max sets every step. Applies to deterministic predictor-corrector and midpoint steps: Euler steps (no second solve to estimate the error with), Brownian steps (set by disp_max and brownian.step_disp) and time.dt_fixed keep their own rules. Unset, the calibrated value of the system: the cheapest whose paired errors stay below 5 % of the statistical error of a strain-10 production run in the calibration's scenes, three times looser without friction up to the direct solver's size (BENCHMARKS.md, \"Tolerances by system\"), and beyond 500 particles scaled by (500 / N)^0.83 (a tenth at N = 8000), since the step's bias does not fall with N while the statistical error does (\"Tolerances by size\")."),
    other("time.implicit_springs", "", "Under error control (time.tolerance > 0), the springs of sticking frictional contacts act implicitly over the proposed step: their change over the step enters the force balance as a tangential dashpot kt dt (the linearised backward Euler step of the spring), which removes the sliding springs' stability limit (time.spring_step_fraction then bounds only the rolling springs), so the error estimate alone sets the step; the added dashpot makes the scheme first order in the step (a bias, measured in BENCHMARKS.md, \"Implicit springs\"; with a tangential dashpot, mu = 1, phi = 0.55, it is 1.4 times the 5 % criterion at the default tolerance, \"The springs' error after the Coulomb limit\"). For friction without a tangential dashpot (friction.tau_t = 0), where the limit sets the step. false = explicit springs under the limit. No effect without friction, under the displacement rule, or with Brownian forces."),
    number("time.time_max", "time", "[0, 1e9]", "End the run at this time even if the strain is not reached (a jammed stress-controlled run); 0 = no limit."),
    // [neighbour]
    number("neighbour.skin", "a", "(0, 5]", "Skin beyond the interaction range kept in the pair list and in the sparsity pattern of the resistance matrix."),
    // [solver]
    choice("solver.ordering", &["metis", "amd"], "Fill-reducing ordering of the sparse Cholesky factorisation: nested dissection (METIS) or approximate minimum degree."),
    number("solver.reuse_max_iter", "1", "[0, 100]", "Reuse the last Cholesky factor as a conjugate-gradient preconditioner while CG converges within this many iterations; 0 = factorise at every solve."),
    number("solver.reuse_tol", "1", "(0, 1e-3]", "Relative residual |b - R x| / |b| at which CG stops (reused-factor and subdomain solves). Unset, the calibrated value of the system (friction, and the particle count): with friction the step's error dominates and a loose CG costs nothing in accuracy, without friction CG stopped at 3e-4 leaves a systematic error of N1 near the calibration's criterion (BENCHMARKS.md, \"Tolerances by system\"; \"The CG tolerance at large N\")."),
    number("solver.refactor_after", "1", "[0, solver.reuse_max_iter]", "A reused-factor solve needing more CG iterations than this makes the next solve refactorise."),
    other("solver.dashpot_update", "", "Direct factor with reuse: before each CG solve with a reused factor, update it for the tangential dashpots (friction.tau_t) that switched on or off since its factorisation (contacts that started or stopped sticking, touched or parted): a low-rank update by the Woodbury identity between the forward and backward passes of the factor's solve, which costs a forward pass over the supernodes a switched dashpot's pair reaches in the elimination tree when it is first seen (counted in refactor_budget), so that CG sees only the continuous change of the matrix; at most 32 switched dashpots, beyond which the factor preconditions alone. Needs the single-precision factor (factor_precision single, bfloat16 or auto). Only the preconditioner changes: the equations and the tolerance CG stops at are the same. false = the factor alone (the runs of the version before, to the bit). No effect without friction, with tau_t = 0, or with subdomains."),
    number("solver.refactor_budget", "1", "[0, 10000]", "Direct factor: when the CG iterations of the reused-factor solves since the last factorisation add up to more than this, the next solve factorises afresh (a factorisation costs about 40 iterations at N = 500); when set it replaces refactor_after for the direct factor (subdomain factors keep refactor_after); 0 = refactor_after decides."),
    choice("solver.factor_precision", &["double", "single", "bfloat16", "auto"], "Precision of the factor when reuse_max_iter > 0: f64; an f32 factor as CG preconditioner (CG still converges to reuse_tol in f64); factorised in f32 and stored in bfloat16 for the triangular solves (half the memory traffic of \"single\", the same CG iterations); or \"auto\": bfloat16 for subdomain factors, single for a direct factor."),
    choice("solver.method", &["auto", "direct", "subdomains"], "How the resistance system is solved: a Cholesky factor of the whole matrix (\"direct\"); CG preconditioned by Cholesky factors of METIS subdomains (memory and work per particle independent of N); or \"auto\": direct up to {auto_direct_max} particles, subdomains above."),
    number("solver.subdomain_size", "particles", "[50, 1e6]", "Particles per subdomain of the subdomains method."),
    number("solver.subdomain_max_iter", "1", "[1, 10000]", "CG iterations allowed to a subdomains solve with fresh factors."),
    number("solver.subdomain_overlap", "layers", "[0, 4]", "Layers of coupled particles added to each subdomain (overlap: fewer CG iterations, more fill; measured in BENCHMARKS.md)."),
    other("solver.refactor_on_relist", "", "Analyse and factorise anew at every neighbour-list rebuild (the behaviour before 2026-12-18); false keeps the last factor as the CG preconditioner across rebuilds until CG needs more than refactor_after iterations (the pairs entering or leaving the list are the weakest couplings)."),
    // [brownian]
    number("brownian.pe", "1", "[0, 1e9]", "Peclet number 6 pi eta0 a^3 gamma_dot/kT in rate units (kT = 1/pe); 0 = no Brownian force. Keep 0 with control.units = \"brownian\" (there the shear rate is the Peclet number)."),
    other("brownian.seed", "", "Seed of the ChaCha8 random stream of the Brownian forces (recorded in the provenance)."),
    number("brownian.step_disp", "a", "(0, 0.2]", "Largest root-mean-square Brownian displacement per step of a free sphere of the smallest radius, sqrt(2 D0 dt) with D0 = kT/(6 pi eta0 a_min): bounds the step."),
    // [output]
    number("output.series_interval", "1", "(0, 1e6]", "Strain between rows of series.parquet (stresses averaged over each interval, weights dt); a last row ends the run."),
    number("output.frame_interval", "1", "[0, 1e6]", "Strain between snapshots in frames.h5 and interactions.parquet, the first at the start; 0 = none."),
    other("output.interactions", "", "Write interactions.parquet with the per-pair forces at each frame."),
    number("output.checkpoint_interval", "1", "[0, 1e6]", "Strain between checkpoints (checkpoint.toml, for --resume), taken at series rows; 0 = none."),
];

/// The setting of `key`, if it is one.
pub fn setting(key: &str) -> Option<&'static Setting> {
    SETTINGS.iter().find(|s| s.key == key)
}

/// One end of a range: a number or the key of another setting.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bound<'a> {
    Number(f64),
    Key(&'a str),
}

/// A parsed range: `(lo, hi)` with whether each end is included.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Interval<'a> {
    lo: Bound<'a>,
    lo_closed: bool,
    hi: Bound<'a>,
    hi_closed: bool,
}

fn parse_bound(text: &str) -> Bound<'_> {
    let t = text.trim();
    t.parse::<f64>().map(Bound::Number).unwrap_or(Bound::Key(t))
}

/// Parse `(lo, hi]` and the like; `None` if the text is not an interval.
fn parse_interval(range: &str) -> Option<Interval<'_>> {
    let lo_closed = match range.chars().next()? {
        '[' => true,
        '(' => false,
        _ => return None,
    };
    let hi_closed = match range.chars().last()? {
        ']' => true,
        ')' => false,
        _ => return None,
    };
    let (lo, hi) = range[1..range.len() - 1].split_once(',')?;
    Some(Interval { lo: parse_bound(lo), lo_closed, hi: parse_bound(hi), hi_closed })
}

/// The value at `key` (`section.name`) of a serialised scene.
fn value_at<'t>(tree: &'t toml::Table, key: &str) -> Option<&'t toml::Value> {
    let (section, name) = key.split_once('.')?;
    tree.get(section)?.as_table()?.get(name)
}

/// The value at `key` (`section.name`) of a serialised scene, as a number.
pub(crate) fn number_at(tree: &toml::Table, key: &str) -> Option<f64> {
    match value_at(tree, key)? {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Whether `value` lies in `range`, with keys of other settings looked up in `tree`.
/// `None` when the range cannot be read (a bug of the table, caught by its tests).
pub(crate) fn in_range(value: f64, range: &str, tree: &toml::Table) -> Option<bool> {
    let iv = parse_interval(range)?;
    let resolve = |b: Bound| match b {
        Bound::Number(x) => Some(x),
        Bound::Key(k) => number_at(tree, k),
    };
    let (lo, hi) = (resolve(iv.lo)?, resolve(iv.hi)?);
    let above = if iv.lo_closed { value >= lo } else { value > lo };
    let below = if iv.hi_closed { value <= hi } else { value < hi };
    Some(value.is_finite() && above && below)
}

/// The text of a setting's documentation, with the values of the constants it names
/// (`{auto_direct_max}`: [`oobleck::assembly::balance::AUTO_DIRECT_MAX_PARTICLES`]).
pub fn doc_text(s: &Setting) -> String {
    s.doc.replace("{auto_direct_max}", &oobleck::assembly::balance::AUTO_DIRECT_MAX_PARTICLES.to_string())
}

/// Wrap `text` into lines of at most `width` characters (words are not split).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// The facts line of a setting: its choices, range and unit.
fn facts(s: &Setting) -> String {
    let mut parts = Vec::new();
    if !s.choices.is_empty() {
        parts.push(format!("one of {}", s.choices.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(" | ")));
    }
    if let Some(r) = s.range {
        parts.push(format!("range {r}"));
    }
    if !s.unit.is_empty() && s.unit != "1" {
        parts.push(format!("units {}", s.unit));
    }
    parts.join("; ")
}

/// The first lines of the documented default scene.
const HEADER: &str = "# oobleck-shear scene: every setting with its default. Lengths in the smallest radius a.
# Forces in the unit of [control] units: \"rate\" F0 = 6 pi eta0 a^2 gamma_dot (time 1/gamma_dot),
# \"repulsion\" F_R0 or \"critical-load\" F_CL (time 6 pi eta0 a^2/F, stress F/(6 pi a^2)),
# \"brownian\" kT/a (time 6 pi eta0 a^3/kT, stress kT/(6 pi a^3)). \"force\", \"time\" and
# \"stress\" below mean those units; stiffnesses are in force/a (F0/a, F_R0/a, F_CL/a, kT/a^2).
";

/// The value of `key` in `tree` as TOML text.
fn value_text(tree: &toml::Table, key: &str) -> String {
    value_at(tree, key).expect("every setting is in the serialised scene").to_string()
}

/// The settings whose default is the calibrated value of the system, left unset in
/// `Scene::default()` ([`crate::Scene::resolve_calibrated`]): their values with friction (or
/// beyond the frictionless pair's size) and without ([`oobleck::calibration`]).
pub fn calibrated_default(key: &str) -> Option<(f64, f64)> {
    use oobleck::calibration::{FRICTIONAL, FRICTIONLESS};
    match key {
        "time.tolerance" => Some((FRICTIONAL.step, FRICTIONLESS.step)),
        "solver.reuse_tol" => Some((FRICTIONAL.cg, FRICTIONLESS.cg)),
        _ => None,
    }
}

/// The scaling of a calibrated default with the number of particles N, for the settings
/// whose value scales (the step tolerance, [`oobleck::calibration::size_factor`]).
fn size_text(key: &str) -> Option<String> {
    use oobleck::calibration::{CALIBRATION_PARTICLES, SIZE_EXPONENT};
    (key == "time.tolerance")
        .then(|| format!("times ({CALIBRATION_PARTICLES} / N)^{SIZE_EXPONENT:.2} beyond {CALIBRATION_PARTICLES} particles"))
}

/// The sentence that states the calibrated default of `key`.
fn calibrated_text(key: &str, with: f64, without: f64) -> String {
    let n = oobleck::calibration::FRICTIONLESS_MAX_PARTICLES;
    let text = format!("unset: {with} with friction (friction.mu or friction.mu_r > 0) or above {n} particles, {without} without friction up to {n} (the calibrated tolerances)");
    match size_text(key) {
        Some(size) => format!("{text}, {size}"),
        None => text,
    }
}

/// The documented default scene: every setting of [`SETTINGS`] with a comment (meaning,
/// choices, range, unit) and its value in `Scene::default()`; what
/// `oobleck-shear --print-scene` prints.
pub fn default_scene_toml() -> String {
    let tree = toml::Table::try_from(crate::Scene::default()).expect("the default scene serialises to a table");
    let mut out = String::from(HEADER);
    let mut section = "";
    for s in SETTINGS {
        let (sec, name) = s.key.split_once('.').expect("settings are section.key");
        if sec != section {
            out.push_str(&format!("\n[{sec}]\n"));
            section = sec;
        }
        for line in wrap(&doc_text(s), 94) {
            out.push_str(&format!("# {line}\n"));
        }
        let f = facts(s);
        if !f.is_empty() {
            for line in wrap(&format!("({f})"), 94) {
                out.push_str(&format!("# {line}\n"));
            }
        }
        match calibrated_default(s.key) {
            // left unset, so that the scene's contact law chooses
            Some((with, without)) => {
                for line in wrap(&calibrated_text(s.key, with, without), 94) {
                    out.push_str(&format!("# {line}\n"));
                }
                out.push_str(&format!("# {name} = {without}\n"));
            }
            None => out.push_str(&format!("{name} = {}\n", value_text(&tree, s.key))),
        }
    }
    out
}

/// The scene reference of `docs/scene.md`: one table per section with key, default,
/// choices or range, unit and meaning.
pub fn reference_markdown() -> String {
    let tree = toml::Table::try_from(crate::Scene::default()).expect("the default scene serialises to a table");
    let mut out = String::from(
        "# Scene reference\n\n\
         Every setting of an `oobleck-shear` scene (TOML; `--set section.key=value` overrides one).\n\
         Generated from the settings table of the `oobleck-scene` crate (`settings.rs`), from which\n\
         `oobleck-shear --print-scene` and the range checks come too; a test keeps this file current\n\
         (`OOBLECK_BLESS=1 cargo test -p oobleck-scene --lib scene` rewrites it).\n\n\
         Lengths are in the smallest radius a; \"force\", \"time\" and \"stress\" are the units of\n\
         `control.units` (docs/formats.md, \"Units\"; force/a, a stiffness, is `F0/a`, `F_R0/a`, `F_CL/a` or `kT/a^2`).\n\
         Ranges: `(` `)` open, `[` `]` closed ends.\n",
    );
    let mut section = "";
    for s in SETTINGS {
        let (sec, name) = s.key.split_once('.').expect("settings are section.key");
        if sec != section {
            out.push_str(&format!("\n## [{sec}]\n\n| key | default | allowed | unit | meaning |\n|---|---|---|---|---|\n"));
            section = sec;
        }
        let allowed = if !s.choices.is_empty() {
            s.choices.iter().map(|c| format!("`\"{c}\"`")).collect::<Vec<_>>().join(", ")
        } else {
            s.range.map(|r| format!("`{r}`")).unwrap_or_default()
        };
        let unit = if s.unit == "1" { "" } else { s.unit };
        let default = match calibrated_default(s.key) {
            Some((with, without)) => {
                let text = format!(
                    "`{with}` with friction or above {} particles, `{without}` without",
                    oobleck::calibration::FRICTIONLESS_MAX_PARTICLES
                );
                match size_text(s.key) {
                    Some(size) => format!("{text}; {size}"),
                    None => text,
                }
            }
            None => format!("`{}`", value_text(&tree, s.key)),
        };
        out.push_str(&format!("| `{name}` | {default} | {allowed} | {unit} | {} |\n", doc_text(s).replace('|', "\\|")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scene;
    use oobleck::assembly::ordering::FillOrdering;
    use oobleck::assembly::{FactorPrecision, SolverMethod};
    use oobleck::contact::ContactModel;
    use oobleck::flow::FlowType;
    use oobleck::integrate::Integrator;
    use oobleck::lubrication::{Lubrication, Regularisation};
    use oobleck::onebody::OneBody;
    use oobleck::protocol::ControlMode;
    use oobleck_formats::UnitSystem;

    /// The keys of the table are exactly those of the scene structs, once each.
    #[test]
    fn table_covers_every_field_once() {
        let mut scene = Scene::default();
        scene.resolve_calibrated(500);
        let tree = toml::Table::try_from(scene).unwrap();
        let mut fields: Vec<String> =
            tree.iter().flat_map(|(s, v)| v.as_table().unwrap().keys().map(move |k| format!("{s}.{k}"))).collect();
        let mut keys: Vec<String> = SETTINGS.iter().map(|s| s.key.to_string()).collect();
        fields.sort();
        keys.sort();
        assert_eq!(keys, fields);
    }

    /// Every range parses, its keys name numeric settings, and every numeric field has one.
    #[test]
    fn ranges_parse_and_numbers_have_them() {
        let mut scene = Scene::default();
        scene.resolve_calibrated(500);
        let tree = toml::Table::try_from(scene).unwrap();
        for s in SETTINGS {
            if let (Some((with, without)), Some(r)) = (calibrated_default(s.key), s.range) {
                for v in [with, without] {
                    assert_eq!(in_range(v, r, &tree), Some(true), "{}: calibrated default {v} outside {r}", s.key);
                }
            }
            let numeric = number_at(&tree, s.key).is_some();
            match s.range {
                Some(r) => {
                    assert!(in_range(0.5, r, &tree).is_some(), "{}: range {r} does not parse", s.key);
                    assert_eq!(in_range(number_at(&tree, s.key).unwrap(), r, &tree), Some(true), "{}: default outside {r}", s.key);
                }
                None => assert!(!numeric || s.key == "brownian.seed", "{}: a number without a range", s.key),
            }
        }
    }

    /// The ends of an interval are open or closed as written.
    #[test]
    fn interval_ends() {
        let t = toml::Table::new();
        assert_eq!(in_range(0.0, "(0, 1]", &t), Some(false));
        assert_eq!(in_range(1.0, "(0, 1]", &t), Some(true));
        assert_eq!(in_range(0.0, "[0, 1)", &t), Some(true));
        assert_eq!(in_range(1.0, "[0, 1)", &t), Some(false));
        assert_eq!(in_range(f64::NAN, "[0, 1]", &t), Some(false));
        assert_eq!(in_range(0.5, "0..1", &t), None);
    }

    /// The choices listed are exactly the TOML names of the enums' variants (the matches are
    /// exhaustive: a new variant does not compile until it is named here).
    #[test]
    fn choices_are_the_variants() {
        fn name<T: serde::Serialize>(v: T) -> String {
            toml::Value::try_from(v).unwrap().as_str().unwrap().to_string()
        }
        fn all<T: serde::Serialize + Copy>(vs: &[T], check: fn(T)) -> Vec<String> {
            vs.iter()
                .map(|&v| {
                    check(v);
                    name(v)
                })
                .collect()
        }
        let cases: Vec<(&str, Vec<String>)> = vec![
            (
                "control.mode",
                all(&[ControlMode::Rate, ControlMode::Stress], |v| match v {
                    ControlMode::Rate | ControlMode::Stress => (),
                }),
            ),
            (
                "control.units",
                all(&[UnitSystem::Rate, UnitSystem::Repulsion, UnitSystem::CriticalLoad, UnitSystem::Brownian], |v| match v {
                    UnitSystem::Rate | UnitSystem::Repulsion | UnitSystem::CriticalLoad | UnitSystem::Brownian => (),
                }),
            ),
            (
                "hydro.lubrication",
                all(&[Lubrication::None, Lubrication::Squeeze, Lubrication::Full, Lubrication::Tangential], |v| match v {
                    Lubrication::None | Lubrication::Squeeze | Lubrication::Full | Lubrication::Tangential => (),
                }),
            ),
            (
                "hydro.regularisation",
                all(&[Regularisation::Shift, Regularisation::Cutoff], |v| match v {
                    Regularisation::Shift | Regularisation::Cutoff => (),
                }),
            ),
            (
                "hydro.one_body",
                all(&[OneBody::Stokes, OneBody::Constant, OneBody::PhiMax, OneBody::KumarFull, OneBody::KumarSqueeze], |v| match v {
                    OneBody::Stokes | OneBody::Constant | OneBody::PhiMax | OneBody::KumarFull | OneBody::KumarSqueeze => (),
                }),
            ),
            (
                "contact.model",
                all(&[ContactModel::None, ContactModel::Spring, ContactModel::Lfdem], |v| match v {
                    ContactModel::None | ContactModel::Spring | ContactModel::Lfdem | ContactModel::SpringDashpot => (),
                }),
            ),
            (
                "flow.type",
                all(&[FlowType::SimpleShear, FlowType::PlanarExtension, FlowType::Mixed], |v| match v {
                    FlowType::SimpleShear | FlowType::PlanarExtension | FlowType::Mixed => (),
                }),
            ),
            (
                "time.integrator",
                all(&[Integrator::Euler, Integrator::PredictorCorrector, Integrator::Midpoint], |v| match v {
                    Integrator::Euler | Integrator::PredictorCorrector | Integrator::Midpoint => (),
                }),
            ),
            (
                "solver.ordering",
                all(&[FillOrdering::Metis, FillOrdering::Amd], |v| match v {
                    FillOrdering::Metis | FillOrdering::Amd => (),
                }),
            ),
            (
                "solver.factor_precision",
                all(&[FactorPrecision::Double, FactorPrecision::Single, FactorPrecision::Bfloat16, FactorPrecision::Auto], |v| match v {
                    FactorPrecision::Double | FactorPrecision::Single | FactorPrecision::Bfloat16 | FactorPrecision::Auto => (),
                }),
            ),
            (
                "solver.method",
                all(&[SolverMethod::Auto, SolverMethod::Direct, SolverMethod::Subdomains], |v| match v {
                    SolverMethod::Auto | SolverMethod::Direct | SolverMethod::Subdomains => (),
                }),
            ),
        ];
        let listed: Vec<&str> = SETTINGS.iter().filter(|s| !s.choices.is_empty()).map(|s| s.key).collect();
        assert_eq!(listed.len(), cases.len(), "every choice setting is checked here");
        for (key, names) in cases {
            let s = setting(key).unwrap();
            assert_eq!(s.choices.iter().map(|c| c.to_string()).collect::<Vec<_>>(), names, "{key}");
        }
    }

    /// The printed default scene reads back as `Scene::default()` (it leaves the calibrated
    /// tolerances unset), and those resolve to the system's: the frictionless ones at N = 500,
    /// the frictional ones with friction or beyond the frictionless size; an explicit setting
    /// is kept whatever the system.
    #[test]
    fn printed_default_reads_back() {
        let s = Scene::from_toml(&default_scene_toml(), &[], "default").unwrap();
        assert_eq!(s, Scene::default());
        let resolved = |overrides: &[&str], n: usize| {
            let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
            let mut s = Scene::from_toml(&default_scene_toml(), &overrides, "default").unwrap();
            s.resolve_calibrated(n);
            (s.time.tolerance.unwrap(), s.solver.reuse_tol.unwrap())
        };
        let (with_step, without_step) = calibrated_default("time.tolerance").unwrap();
        let (with_cg, without_cg) = calibrated_default("solver.reuse_tol").unwrap();
        assert_eq!(resolved(&[], 500), (without_step, without_cg));
        assert_eq!(resolved(&["friction.mu=1"], 500), (with_step, with_cg));
        let beyond = oobleck::calibration::FRICTIONLESS_MAX_PARTICLES + 1;
        let (step, cg) = resolved(&[], beyond);
        assert!((step / (with_step * oobleck::calibration::size_factor(beyond)) - 1.0).abs() < 5e-3 && cg == with_cg);
        assert_eq!(resolved(&["friction.mu=1"], 8000), (1e-5, with_cg));
        assert_eq!(resolved(&["friction.mu=1", "time.tolerance=5e-5", "solver.reuse_tol=1e-6"], 500), (5e-5, 1e-6));
    }

    /// `docs/scene.md` is the generated reference (`OOBLECK_BLESS=1` rewrites it).
    #[test]
    fn scene_reference_in_docs_is_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../docs/scene.md");
        let want = reference_markdown();
        if std::env::var_os("OOBLECK_BLESS").is_some() {
            std::fs::write(&path, &want).unwrap();
        }
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(have == want, "docs/scene.md is stale: rerun with OOBLECK_BLESS=1 cargo test -p oobleck-scene --lib scene");
    }
}
