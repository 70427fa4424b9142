//! Wall time per pass of the step, summed over a run: what each part of the scheme costs in the
//! run a user actually made (the run summary's `pass_seconds`), not only in a bench.
//!
//! One clock read per pass (about 20 ns each, under 1 µs a step against steps of 0.1 ms and
//! more), so it is always on. Times are not part of the state: they do not enter checkpoints
//! or results, which stay bitwise the same for any thread count.

use std::time::{Duration, Instant};

/// The passes of the step as timed (in step order; [`super::step`]). A pass the variant does
/// not run costs the branch that skips it and shows (close to) zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    Neighbours,
    WallState,
    ShapeFunctions,
    Stress,
    Forces,
    MassTreatment,
    ArtificialViscosity,
    Hourglass,
    TimeStepAndKick,
    Continuity,
    DensityDiffusion,
    ShiftGradients,
    Drift,
    Shift,
    Inlets,
    WallChecks,
    StateChecks,
}

impl Pass {
    pub const ALL: [Pass; 17] = [
        Pass::Neighbours,
        Pass::WallState,
        Pass::ShapeFunctions,
        Pass::Stress,
        Pass::Forces,
        Pass::MassTreatment,
        Pass::ArtificialViscosity,
        Pass::Hourglass,
        Pass::TimeStepAndKick,
        Pass::Continuity,
        Pass::DensityDiffusion,
        Pass::ShiftGradients,
        Pass::Drift,
        Pass::Shift,
        Pass::Inlets,
        Pass::WallChecks,
        Pass::StateChecks,
    ];

    /// The name in summaries and tables (snake case).
    pub fn name(self) -> &'static str {
        match self {
            Pass::Neighbours => "neighbours",
            Pass::WallState => "wall_state",
            Pass::ShapeFunctions => "shape_functions",
            Pass::Stress => "stress",
            Pass::Forces => "forces",
            Pass::MassTreatment => "mass_treatment",
            Pass::ArtificialViscosity => "artificial_viscosity",
            Pass::Hourglass => "hourglass",
            Pass::TimeStepAndKick => "time_step_and_kick",
            Pass::Continuity => "continuity",
            Pass::DensityDiffusion => "density_diffusion",
            Pass::ShiftGradients => "shift_gradients",
            Pass::Drift => "drift",
            Pass::Shift => "shift",
            Pass::Inlets => "inlets",
            Pass::WallChecks => "wall_checks",
            Pass::StateChecks => "state_checks",
        }
    }
}

/// Seconds spent in each pass since the simulation was built.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PassTimes {
    seconds: [f64; Pass::ALL.len()],
}

impl PassTimes {
    /// Seconds spent in `pass` so far.
    pub fn get(&self, pass: Pass) -> f64 {
        self.seconds[pass as usize]
    }

    /// The sum over the passes (s).
    pub fn total(&self) -> f64 {
        self.seconds.iter().sum()
    }

    /// (name, seconds) in step order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        Pass::ALL.iter().map(|&p| (p.name(), self.get(p)))
    }

    /// The seconds spent in each pass since `earlier`, a reading of the same simulation.
    pub fn since(&self, earlier: &PassTimes) -> PassTimes {
        let mut d = self.clone();
        for (s, e) in d.seconds.iter_mut().zip(earlier.seconds) {
            *s -= e;
        }
        d
    }

    fn add(&mut self, pass: Pass, d: Duration) {
        self.seconds[pass as usize] += d.as_secs_f64();
    }
}

/// A stopwatch across the passes of one step: [`Lap::lap`] charges the time since the last lap
/// to a pass.
pub(super) struct Lap(Instant);

impl Lap {
    pub(super) fn start() -> Self {
        Lap(Instant::now())
    }

    #[inline]
    pub(super) fn lap(&mut self, times: &mut PassTimes, pass: Pass) {
        let now = Instant::now();
        times.add(pass, now - self.0);
        self.0 = now;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_and_in_step_order() {
        let names: Vec<_> = Pass::ALL.iter().map(|p| p.name()).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        for (k, p) in Pass::ALL.iter().enumerate() {
            assert_eq!(*p as usize, k, "{} out of order", p.name());
        }
    }

    #[test]
    fn laps_charge_their_pass() {
        let mut t = PassTimes::default();
        let mut lap = Lap::start();
        std::thread::sleep(Duration::from_millis(2));
        lap.lap(&mut t, Pass::Shift);
        assert!(t.get(Pass::Shift) >= 2e-3);
        assert_eq!(t.get(Pass::Drift), 0.0);
        assert_eq!(t.total(), t.get(Pass::Shift));
        let earlier = t.clone();
        lap.lap(&mut t, Pass::Drift);
        let d = t.since(&earlier);
        assert_eq!(d.get(Pass::Shift), 0.0);
        assert_eq!(d.get(Pass::Drift), t.get(Pass::Drift));
    }
}
