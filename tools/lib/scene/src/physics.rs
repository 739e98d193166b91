//! The physics parameters of a scene: what a [`Scene`] sets up in the simulation
//! ([`Scene::sim_params`]) and what its run imposes over its course
//! ([`Scene::control_params`]). Every quantity the physics takes from a scene is derived
//! here, once.

use crate::Scene;
use oobleck::assembly::ModelParams;
use oobleck::brownian::BrownianParams;
use oobleck::contact::ContactParams;
use oobleck::integrate::{SimParams, StepParams};
use oobleck::lubrication::LubricationParams;
use oobleck::onebody::OneBodyParams;
use oobleck::protocol::{ControlMode, ControlParams};
use oobleck::repulsion::Repulsion;
use oobleck_formats::UnitSystem;

impl Scene {
    /// The thermal energy `kT` in units of force times a when Brownian forces are on:
    /// `1/Pe` in rate units, 1 in Brownian units (see `oobleck::brownian`).
    pub fn thermal_energy(&self) -> Option<f64> {
        match self.control.units {
            UnitSystem::Brownian => Some(1.0),
            UnitSystem::Rate if self.brownian.pe > 0.0 => Some(1.0 / self.brownian.pe),
            _ => None,
        }
    }

    /// The pair lubrication of `[hydro]`.
    pub fn lubrication_params(&self) -> LubricationParams {
        let h = &self.hydro;
        LubricationParams { level: h.lubrication, regularisation: h.regularisation, delta: h.delta, xi_max: h.xi_max }
    }

    /// The one-body resistance of `[hydro]`.
    pub fn one_body_params(&self) -> OneBodyParams {
        let h = &self.hydro;
        OneBodyParams { model: h.one_body, factor: h.one_body_factor, phi_max: h.phi_max, einstein_stresslet: h.einstein_stresslet }
    }

    /// The contacts of `[contact]` and `[friction]`.
    pub fn contact_params(&self) -> ContactParams {
        let c = &self.contact;
        ContactParams { model: c.model, kn: c.kn, tau: c.tau, cohesion: c.cohesion, friction: self.friction.clone() }
    }

    /// The forces of the balance and its solver: `[hydro]`, `[contact]`, `[friction]`,
    /// `[repulsion]` (on when its force is positive), the drive of `[control]` at the start,
    /// `[solver]`, and the Brownian forces of [`Scene::thermal_energy`] with `brownian.seed`.
    pub fn model_params(&self) -> ModelParams {
        let (c, r) = (self.control_params(), &self.repulsion);
        ModelParams {
            lubrication: self.lubrication_params(),
            one_body: self.one_body_params(),
            contact: self.contact_params(),
            repulsion: (r.force > 0.0).then_some(Repulsion { force: r.force, debye_length: r.debye_length }),
            drive: c.mode.drive(c.value),
            solver: self.solver.clone(),
            brownian: self.thermal_energy().map(|kt| BrownianParams { kt, seed: self.brownian.seed }),
            flow: self.flow,
        }
    }

    /// The step rules of `[time]` (and `brownian.step_disp`).
    pub fn step_params(&self) -> StepParams {
        let t = &self.time;
        StepParams {
            integrator: t.integrator,
            disp_max: t.disp_max,
            disp_fraction: t.disp_fraction,
            disp_cap: t.disp_cap,
            dt_min: t.dt_min,
            dt_max: t.dt_max,
            dt_fixed: t.dt_fixed,
            spring_step_fraction: t.spring_step_fraction,
            brownian_step_disp: self.brownian.step_disp,
            tolerance: t.tolerance,
            implicit_springs: t.implicit_springs,
        }
    }

    /// What a simulation of the scene is set up from.
    pub fn sim_params(&self) -> SimParams {
        SimParams { model: self.model_params(), step: self.step_params(), skin: self.neighbour.skin }
    }

    /// What the run imposes over its course: `[control]`'s rate or stress, steps and reversal.
    pub fn control_params(&self) -> ControlParams {
        let c = &self.control;
        let value = match c.mode {
            ControlMode::Rate => c.shear_rate,
            ControlMode::Stress => c.stress,
        };
        ControlParams { mode: c.mode, value, reverse_at: c.reverse_at, steps: c.steps.clone() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The defaults of the scene are those of the physics.
    #[test]
    fn default_scene_is_the_default_physics() {
        assert_eq!(Scene::default().sim_params(), SimParams::default());
    }
}
