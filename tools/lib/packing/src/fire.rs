//! FIRE, the Fast Inertial Relaxation Engine (Bitzek, Koskinen, Gähler, Moseler &
//! Gumbsch, PRL 97, 170201, 2006): damped inertial dynamics
//! whose velocity is steered towards the force, with a time step that grows while
//! the power `P = F . v` stays positive and is cut (velocities zeroed) when it turns
//! negative. Unit masses; times in units of `sqrt(m / k)`.

use oobleck_geometry::Vec3;

/// FIRE parameters (names as in Bitzek et al. 2006).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FireParams {
    /// Initial time step, units of sqrt(m/k).
    pub dt_start: f64,
    /// Largest time step, units of sqrt(m/k).
    pub dt_max: f64,
    /// Steps with P > 0 before the time step may grow (N_min).
    pub n_min: usize,
    /// Time step growth factor (f_inc).
    pub f_inc: f64,
    /// Time step cut factor on P <= 0 (f_dec).
    pub f_dec: f64,
    /// Initial mixing parameter (alpha_start).
    pub alpha_start: f64,
    /// Mixing decay factor (f_alpha).
    pub f_alpha: f64,
}

/// Parameters used by the packing generator: the values recommended by Bitzek et al.
/// with a time step suited to unit-stiffness harmonic contacts.
pub(crate) const FIRE_PARAMS: FireParams =
    FireParams { dt_start: 0.1, dt_max: 1.0, n_min: 5, f_inc: 1.1, f_dec: 0.5, alpha_start: 0.1, f_alpha: 0.99 };

/// FIRE state: velocities, time step, mixing parameter.
pub(crate) struct Fire {
    params: FireParams,
    v: Vec<Vec3>,
    dt: f64,
    alpha: f64,
    positive_steps: usize,
}

impl Fire {
    /// At rest, for `n` particles.
    pub fn new(n: usize, params: FireParams) -> Self {
        Fire { params, v: vec![Vec3::zeros(); n], dt: params.dt_start, alpha: params.alpha_start, positive_steps: 0 }
    }

    /// Back to rest with the initial time step and mixing.
    pub fn reset(&mut self) {
        self.v.iter_mut().for_each(|v| *v = Vec3::zeros());
        self.dt = self.params.dt_start;
        self.alpha = self.params.alpha_start;
        self.positive_steps = 0;
    }

    /// One FIRE step given the forces at the current positions: velocity mixing and
    /// time-step control, then a semi-implicit Euler update of `v` and `x`.
    pub fn step(&mut self, x: &mut [Vec3], f: &[Vec3]) {
        let p = &self.params;
        let mut power = 0.0;
        let mut v2 = 0.0;
        let mut f2 = 0.0;
        for (v, f) in self.v.iter().zip(f) {
            power += v.dot(f);
            v2 += v.norm_squared();
            f2 += f.norm_squared();
        }
        if power > 0.0 {
            let scale = if f2 > 0.0 { self.alpha * (v2 / f2).sqrt() } else { 0.0 };
            let keep = 1.0 - self.alpha;
            for (v, f) in self.v.iter_mut().zip(f) {
                *v = *v * keep + f * scale;
            }
            self.positive_steps += 1;
            if self.positive_steps > p.n_min {
                self.dt = (self.dt * p.f_inc).min(p.dt_max);
                self.alpha *= p.f_alpha;
            }
        } else {
            self.v.iter_mut().for_each(|v| *v = Vec3::zeros());
            self.dt *= p.f_dec;
            self.alpha = p.alpha_start;
            self.positive_steps = 0;
        }
        let dt = self.dt;
        for ((x, v), f) in x.iter_mut().zip(self.v.iter_mut()).zip(f) {
            *v += f * dt;
            *x += *v * dt;
        }
    }
}
