//! What set the length of each step, counted over a run.
//!
//! A step is the smallest of the bounds of [`crate::integrate`]'s step rules: the error
//! control's proposal (from whichever of its terms was largest: the particles'
//! displacements, the friction springs, the change of the shear rate; or held to the
//! growth limit), the displacement rule, `dt_max`, the friction springs' stability limit,
//! the Brownian displacement bound, the landing on an output strain, or a fixed step. The
//! counts tell a user which rule a run pays for: a run whose steps are set by the error
//! estimate gets cheaper with a looser `time.tolerance`; one whose steps are set by a
//! stability limit or by events (contacts forming, sticking and sliding) barely does.

/// The rule that set a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StepLimit {
    /// The error control's proposal, set by the particles' displacements.
    ErrorParticles,
    /// The error control's proposal, set by the friction springs (the change of the sliding
    /// and rolling velocities of frictional contacts).
    ErrorContacts,
    /// The error control's proposal, set by the change of the shear rate (stress control).
    ErrorShearRate,
    /// The error control's proposal, held to [`crate::integrate::STEP_GROWTH_MAX`] times the
    /// last step.
    Growth,
    /// The displacement rule (`time.disp_max`): no error control, or no estimate yet.
    Displacement,
    /// The largest strain of a step (`time.dt_max`).
    DtMax,
    /// The friction springs' stability limit (`time.spring_step_fraction`).
    Springs,
    /// The bound on the free Brownian displacement (`brownian.step_disp`).
    Brownian,
    /// Shortened to land on an output strain (rate control).
    Landing,
    /// A fixed step (`time.dt_fixed`).
    Fixed,
}

impl StepLimit {
    /// Every rule, in the order the counts are reported.
    pub const ALL: [StepLimit; 10] = [
        StepLimit::ErrorParticles,
        StepLimit::ErrorContacts,
        StepLimit::ErrorShearRate,
        StepLimit::Growth,
        StepLimit::Displacement,
        StepLimit::DtMax,
        StepLimit::Springs,
        StepLimit::Brownian,
        StepLimit::Landing,
        StepLimit::Fixed,
    ];

    /// The rule's name in reports and saved states.
    pub fn name(self) -> &'static str {
        match self {
            StepLimit::ErrorParticles => "error_particles",
            StepLimit::ErrorContacts => "error_contacts",
            StepLimit::ErrorShearRate => "error_shear_rate",
            StepLimit::Growth => "growth",
            StepLimit::Displacement => "displacement",
            StepLimit::DtMax => "dt_max",
            StepLimit::Springs => "springs",
            StepLimit::Brownian => "brownian",
            StepLimit::Landing => "landing",
            StepLimit::Fixed => "fixed",
        }
    }

    /// The rule of a name from [`StepLimit::name`].
    pub fn from_name(name: &str) -> Option<StepLimit> {
        StepLimit::ALL.into_iter().find(|l| l.name() == name)
    }

    /// The rule's place in [`StepLimit::ALL`], which lists the rules in their declared order.
    fn index(self) -> usize {
        self as usize
    }
}

/// Steps counted by the rule that set them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepLimitCounts([u64; StepLimit::ALL.len()]);

impl StepLimitCounts {
    /// Count one step set by `limit`.
    pub fn count(&mut self, limit: StepLimit) {
        self.0[limit.index()] += 1;
    }

    /// Steps set by `limit`.
    pub fn get(&self, limit: StepLimit) -> u64 {
        self.0[limit.index()]
    }

    /// Set the count of `limit` (a resumed run's counts).
    pub fn set(&mut self, limit: StepLimit, count: u64) {
        self.0[limit.index()] = count;
    }

    /// Steps counted.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }

    /// The rules that set some step, with their counts, in the order of [`StepLimit::ALL`].
    pub fn nonzero(&self) -> impl Iterator<Item = (StepLimit, u64)> + '_ {
        StepLimit::ALL.into_iter().map(|l| (l, self.get(l))).filter(|&(_, n)| n > 0)
    }

    /// One line: each rule that set some step and its share of the steps, in whole per
    /// cent, `<1 %` for a share below one per cent (`error_contacts 81 %, springs 19 %,
    /// landing <1 %`); `none` before the first step.
    pub fn summary(&self) -> String {
        let total = self.total();
        if total == 0 {
            return "none".to_string();
        }
        let share = |n: u64| {
            let pct = 100.0 * n as f64 / total as f64;
            if pct < 1.0 {
                "<1 %".to_string()
            } else {
                format!("{pct:.0} %")
            }
        };
        self.nonzero().map(|(l, n)| format!("{} {}", l.name(), share(n))).collect::<Vec<_>>().join(", ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_distinct() {
        for l in StepLimit::ALL {
            assert_eq!(StepLimit::from_name(l.name()), Some(l));
        }
        let mut names: Vec<_> = StepLimit::ALL.iter().map(|l| l.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), StepLimit::ALL.len());
        assert_eq!(StepLimit::from_name("error"), None);
        for (i, l) in StepLimit::ALL.into_iter().enumerate() {
            assert_eq!(l.index(), i, "{} out of its declared order in ALL", l.name());
        }
    }

    #[test]
    fn counts_add_up_and_shares_are_reported() {
        let mut c = StepLimitCounts::default();
        assert_eq!(c.summary(), "none");
        for _ in 0..3 {
            c.count(StepLimit::ErrorContacts);
        }
        c.count(StepLimit::Landing);
        assert_eq!(c.total(), 4);
        assert_eq!(c.get(StepLimit::ErrorContacts), 3);
        assert_eq!(c.summary(), "error_contacts 75 %, landing 25 %");
        for _ in 0..400 {
            c.count(StepLimit::Springs);
        }
        assert_eq!(c.summary(), "error_contacts <1 %, springs 99 %, landing <1 %");
    }
}
