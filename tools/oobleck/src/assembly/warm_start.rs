//! Warm starts of the reused-factor conjugate-gradient solves: the last solution of each
//! right-hand side ([`Slot`]) and, when the next solve is announced to be a full step of
//! length `dt` away ([`WarmStarts::announce_step`]), its linear extrapolation along the last
//! announced step, `x + (dt / dt_prev) (x - x_prev)`. Only where CG starts changes, not the
//! tolerance it stops at.

/// The right-hand sides whose last solutions are kept as warm starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Slot {
    /// Rate control: the whole right-hand side; stress control: its part per unit rate.
    Rate = 0,
    /// Stress control: the static forces.
    Force = 1,
    /// A Brownian force.
    Brownian = 2,
    /// The sources of [`super::ForceBalance::stresslets_by_source`]: contact springs, the
    /// dashpots' affine load, the repulsion.
    Contact = 3,
    Dashpot = 4,
    Repulsion = 5,
}

/// Number of [`Slot`]s.
const SLOTS: usize = 6;

/// The last solutions per [`Slot`] and their change over the last announced step.
#[derive(Default)]
pub(super) struct WarmStarts {
    /// The last solutions, one per [`Slot`].
    last_x: [Vec<f64>; SLOTS],
    /// Change of each solution over the last step announced by
    /// [`WarmStarts::announce_step`], and that step's length (time).
    step_delta: [Vec<f64>; SLOTS],
    step_delta_dt: f64,
    /// The step (time) from the configuration of the last solve to that of the next, when
    /// announced: the warm start is then extrapolated along the last step.
    pending_step: Option<f64>,
}

impl WarmStarts {
    /// Announce that the next solves are at the configuration reached by a full step of
    /// length `dt` (time) from the last one.
    pub(super) fn announce_step(&mut self, dt: f64) {
        self.pending_step = Some(dt);
    }

    /// The solves of the announced configuration are done: its step becomes the one the
    /// next extrapolation follows (once a change has been recorded).
    pub(super) fn step_done(&mut self) {
        if let Some(dt) = self.pending_step.take() {
            if !self.step_delta[Slot::Rate as usize].is_empty() {
                self.step_delta_dt = dt;
            }
        }
    }

    /// The warm start of a CG solve of `len` unknowns in `slot`: the last solution,
    /// extrapolated along the last step when one is announced; None without a last
    /// solution of that size.
    pub(super) fn guess(&self, slot: Slot, len: usize) -> Option<Vec<f64>> {
        let slot = slot as usize;
        let last = &self.last_x[slot];
        if last.len() != len {
            return None;
        }
        let delta = &self.step_delta[slot];
        match self.pending_step {
            Some(dt) if delta.len() == last.len() && self.step_delta_dt > 0.0 => {
                let c = dt / self.step_delta_dt;
                Some(last.iter().zip(delta).map(|(x, d)| x + c * d).collect())
            }
            _ => Some(last.clone()),
        }
    }

    /// Keep `x` as the last solution of `slot` (and, at an announced step, its change).
    pub(super) fn record(&mut self, slot: Slot, x: &[f64]) {
        let slot = slot as usize;
        if self.pending_step.is_some() && self.last_x[slot].len() == x.len() {
            let delta = &mut self.step_delta[slot];
            delta.clear();
            delta.extend(x.iter().zip(&self.last_x[slot]).map(|(a, b)| a - b));
        }
        self.last_x[slot].clear();
        self.last_x[slot].extend_from_slice(x);
    }
}
