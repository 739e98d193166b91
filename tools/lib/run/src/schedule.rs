//! Strain schedules: something due every `interval` of accumulated strain, and the
//! comparison of strains up to round-off that decides when a due strain is reached.
//!
//! Steps end exactly on the due strains (the loop makes them step boundaries), but a sum of
//! steps lands on a strain only up to round-off; comparing with a relative slack of
//! [`STRAIN_TOLERANCE`] neither misses nor repeats a row or a frame.

/// Relative tolerance of strain comparisons: an output strain counts as reached when the
/// accumulated strain is within this (relative, at least absolute 1e-12) of it, so sums of
/// steps that land on it up to round-off do not miss or repeat a row.
pub(crate) const STRAIN_TOLERANCE: f64 = 1e-12;

/// The comparison slack around strain `x` (dimensionless).
#[inline]
pub(crate) fn slack(x: f64) -> f64 {
    STRAIN_TOLERANCE * x.abs().max(1.0)
}

/// True when `strain` has reached `due` (up to the slack around `due`).
#[inline]
pub(crate) fn reached(strain: f64, due: f64) -> bool {
    strain >= due - slack(due)
}

/// Due every `interval` of strain from a first due strain `next`; never due when `next` is
/// infinite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct StrainSchedule {
    interval: f64,
    next: f64,
}

impl StrainSchedule {
    /// Due at `next`, then every `interval` (strain).
    pub(crate) fn new(interval: f64, next: f64) -> Self {
        StrainSchedule { interval, next }
    }

    /// Every `interval` after `start` when `interval > 0`; never otherwise.
    pub(crate) fn after(interval: f64, start: f64) -> Self {
        StrainSchedule { interval, next: if interval > 0.0 { start + interval } else { f64::INFINITY } }
    }

    /// The next due strain.
    pub(crate) fn next(&self) -> f64 {
        self.next
    }

    /// True when `strain` has reached the next due strain.
    pub(crate) fn reached(&self, strain: f64) -> bool {
        reached(strain, self.next)
    }

    /// Move the next due strain on by one interval.
    pub(crate) fn advance(&mut self) {
        self.next += self.interval;
    }

    /// True when `strain` has reached the next due strain, which then moves on by one
    /// interval (an output taken at `strain`).
    pub(crate) fn take(&mut self, strain: f64) -> bool {
        let due = self.reached(strain);
        if due {
            self.advance();
        }
        due
    }

    /// Move the next due strain on by whole intervals until it lies beyond `strain` (by more
    /// than the slack around `strain`).
    pub(crate) fn advance_past(&mut self, strain: f64) {
        while self.next <= strain + slack(strain) {
            self.next += self.interval;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Ten steps of 0.1 sum to 0.9999999999999999: the row due at 1 is reached, and the
    /// next one is 1.1, not a second row at 1.
    #[test]
    fn a_sum_of_steps_reaches_its_strain_once() {
        let strain = (0..10).fold(0.0, |s, _| s + 0.1);
        assert_ne!(strain, 1.0);
        let mut s = StrainSchedule::new(0.1, 1.0);
        assert!(s.reached(strain));
        s.advance_past(strain);
        assert!((s.next() - 1.1).abs() < 1e-12);
        assert!(!s.reached(strain));
    }

    #[test]
    fn no_interval_is_never_due() {
        let mut s = StrainSchedule::after(0.0, 0.5);
        assert_eq!(s.next(), f64::INFINITY);
        assert!(!s.reached(1e300));
        s.advance_past(1e300);
        assert_eq!(s.next(), f64::INFINITY);
        assert_eq!(StrainSchedule::after(0.25, 0.5).next(), 0.75);
    }

    /// An output taken every 0.25 of strain over a run that steps by 0.1: due at the first
    /// step end at or past each multiple, once.
    #[test]
    fn take_is_due_once_per_interval() {
        let mut s = StrainSchedule::new(0.25, 0.25);
        let taken: Vec<usize> = (1..=10).filter(|&k| s.take(0.1 * k as f64)).collect();
        assert_eq!(taken, vec![3, 5, 8, 10]);
    }
}
