//! Brownian forces: the thermal term `F_B` of the force balance `F_H + F_C + F_B = 0`
//! (planning notes, section 2; Ball & Melrose, Physica A 247, 444 (1997)).
//!
//! **Force.** Over a step `dt` the Brownian force is constant and Gaussian with zero mean
//! and covariance `<F_B F_B^T> = 2 kT R / dt` (fluctuation-dissipation theorem for the
//! resistance `R` of the step's start configuration). It is drawn through the Cholesky
//! factor of `R` that the step computes anyway: with the fill-reducing permutation
//! `P R P^T = L L^T`, `F_B = sqrt(2 kT / dt) P^T L psi` with `psi` independent standard
//! normal numbers ([`crate::assembly::CholeskySolver::factor_times`]). The factor must be
//! the exact (double-precision) factor of the start configuration, so a Brownian step
//! factorises in f64 at its start instead of reusing an older or single-precision factor.
//!
//! **Drift (midpoint scheme).** Where `R` depends on the configuration, the overdamped
//! Langevin equation needs the drift `kT div R^-1`; an explicit Euler step with the noise
//! above misses it, and the stationary state is then wrong (pairs pile up where the
//! mobility is low, i.e. at contact). The midpoint scheme of Ball & Melrose (1997) and
//! Banchio & Brady (J. Chem. Phys. 118, 10323 (2003), eqs. 2.15-2.16) supplies it without
//! derivatives: with the same `F_B`, solve at `x_n`, move half a step, solve again at the
//! midpoint and take the full step with the midpoint velocity. To first order
//! `U_mid = U_n + (dt/2) (U_n . grad) R^-1 F_B`, whose mean over `psi` is
//! `(dt/2) (2 kT / dt) d_j (R^-1)_ij = kT (div R^-1)_i`.
//!
//! **Stress.** The stresslet of the Brownian force's velocity response,
//! `s(x) = -R_SU(x) R^-1(x) F_B` (lubrication and dashpots), has zero mean at the start of
//! a step; the Brownian stress `-kT div(R_SU R^-1)` (Banchio & Brady 2003, eq. 2.18) is its
//! change over the half step, `S_B = s(x_mid) - s(x_n)`, by the same expansion as the
//! drift. That difference is reported as its own stress part (`brownian`); the other parts
//! are evaluated at the midpoint with the deterministic velocities there, so a step's stress
//! belongs to the configuration that sets its velocity. The zero-mean noise `s(x_n)` itself
//! (variance of order `kT / dt`) is left out of the reported stress.
//!
//! **Stress control.** The shear rate of each solve carries the imposed stress on the total
//! instantaneous stress, including the stresslet of the Brownian force's response: the
//! strain then fluctuates as the shear coordinate of a finite system does, and the mean
//! stress includes the Brownian stress (the midpoint solve's `s(x_mid)` has mean `S_B`).
//!
//! **Step.** An adaptive step chosen from the displacement of a step that includes the noise
//! would correlate `dt` with `psi` and bias the averages; here the step is chosen before the
//! noise is drawn, from the deterministic velocities of the start configuration
//! (`disp_max`, as without noise) and from a fixed bound on the Brownian displacement
//! of a free sphere: `sqrt(2 D0 dt) <= step_disp` with `D0 = kT / R_FU(a_min)`
//! ([`crate::integrate::StepParams::brownian_step_disp`]).
//! The step thus depends on the configuration only, never on the noise of the step.
//!
//! **Units.** In rate units kT is `1/Pe` times `6 pi eta0 a^3 gamma_dot`
//! (`Pe = 6 pi eta0 a^3 gamma_dot / kT`); in Brownian units (`control.units = "brownian"`)
//! kT = 1, forces are in `kT/a`, time in `6 pi eta0 a^3 / kT`, stress in `kT/(6 pi a^3)`,
//! and the shear rate is `Pe`, so that stress control works at any Peclet number.
//!
//! **Random stream.** ChaCha8 seeded with [`BrownianParams::seed`]; normal numbers by the
//! Box-Muller transform (Box & Muller, Ann. Math. Stat. 29, 610 (1958)), two per pair of
//! uniforms, none carried over between draws, so the generator's word position is the
//! whole state: checkpoints store it and a resumed run continues the same stream.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The Brownian forces of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrownianParams {
    /// The thermal energy `kT`, units of force times a.
    pub kt: f64,
    /// Seed of the ChaCha8 random stream.
    pub seed: u64,
}

/// The thermal energy and the random stream of a Brownian run.
#[derive(Clone, Debug)]
pub struct BrownianNoise {
    /// `kT`, units of force times a.
    pub kt: f64,
    rng: ChaCha8Rng,
}

impl BrownianNoise {
    /// A stream seeded with `seed`, at its start.
    pub fn new(kt: f64, seed: u64) -> Self {
        BrownianNoise { kt, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// `n` independent standard normal numbers (Box-Muller; an odd `n` discards the last
    /// number of the last pair, so the stream position is the only state).
    pub fn standard_normals(&mut self, n: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(n + 1);
        while out.len() < n {
            // u1 in (0, 1]: ln(u1) is finite
            let u1 = 1.0 - self.rng.random::<f64>();
            let u2: f64 = self.rng.random();
            let r = (-2.0 * u1.ln()).sqrt();
            let t = 2.0 * std::f64::consts::PI * u2;
            out.push(r * t.cos());
            out.push(r * t.sin());
        }
        out.truncate(n);
        out
    }

    /// Position of the stream, in 32-bit words from its start (what a checkpoint stores).
    pub fn stream_position(&self) -> u128 {
        self.rng.get_word_pos()
    }

    /// Continue the stream from `pos` (from a checkpoint).
    pub fn set_stream_position(&mut self, pos: u128) {
        self.rng.set_word_pos(pos);
    }

    /// The scale `sqrt(2 kT / dt)` of `P^T L psi` for a step `dt`.
    pub fn force_scale(&self, dt: f64) -> f64 {
        (2.0 * self.kt / dt).sqrt()
    }

    /// The step at which a free sphere with drag `drag` (units of `6 pi eta0 a`) moves by
    /// `disp` rms per component: `disp^2 / (2 D0)`, `D0 = kT / drag`.
    pub fn step_for_displacement(&self, disp: f64, drag: f64) -> f64 {
        disp * disp * drag / (2.0 * self.kt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the first four moments of the standard normal (0, 1, 0, 3), each within
    /// 5 standard errors of the sample mean over 2e5 draws; and a stream restarted at a
    /// saved position repeats the same numbers bit for bit.
    #[test]
    fn normals_have_unit_variance_and_the_stream_resumes() {
        let mut b = BrownianNoise::new(1.0, 7);
        let n = 200_000;
        let x = b.standard_normals(n);
        let m = |k: i32| x.iter().map(|v| v.powi(k)).sum::<f64>() / n as f64;
        let sn = (n as f64).sqrt();
        // standard errors: sqrt(Var(x^k)/n) with Var(x) = 1, Var(x^2) = 2, Var(x^3) = 15, Var(x^4) = 96
        assert!(m(1).abs() < 5.0 / sn, "mean {}", m(1));
        assert!((m(2) - 1.0).abs() < 5.0 * 2f64.sqrt() / sn, "variance {}", m(2));
        assert!(m(3).abs() < 5.0 * 15f64.sqrt() / sn, "third moment {}", m(3));
        assert!((m(4) - 3.0).abs() < 5.0 * 96f64.sqrt() / sn, "fourth moment {}", m(4));
        let pos = b.stream_position();
        let next = b.standard_normals(5);
        let mut c = BrownianNoise::new(1.0, 7);
        c.set_stream_position(pos);
        assert_eq!(c.standard_normals(5), next);
    }
}
