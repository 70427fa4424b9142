//! Dam break after Martin & Moyce (1952): a water column of width a and height n²a (n² = 2) at
//! rest in a tank collapses onto a dry floor. Reference: the experimental surge front Z(T) and
//! residual height H(τ) in `references/dam_break/`.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::{
    BoxSpec, FluidRegion, MaterialSection, MethodSection, RunSection, Scene, WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment};

/// Martin & Moyce's tables, embedded at compile time.
const DATA: &str = include_str!("../../../references/dam_break/martin_moyce_1952_n2.csv");

/// The experimental points of one series ("front": (T, Z); "height": (τ, H)).
pub fn experiment(series: &str) -> Vec<(f64, f64)> {
    DATA.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f.len() == 3 && f[0] == series).then(|| (f[1].parse().unwrap(), f[2].parse().unwrap()))
        })
        .collect()
}

/// Parameters of the case (SI).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct DamBreakCase {
    /// Column width a (m); height n²a with n² = 2.
    pub a: f64,
    /// a/dx.
    pub resolution: usize,
    /// Tank floor length in units of a.
    pub floor: f64,
    pub c0: f64,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub walls: WallTreatment,
    /// The stabilisers and the wall clearance.
    pub stabilisers: Stabilisation,
    /// The mass matrix (eq. 30–31; lumped unless a study's variant row sets it).
    pub mass: MassTreatment,
}

pub const G: f64 = 9.81;
pub const N2: f64 = 2.0;
/// The column's width a (m).
pub const WIDTH: f64 = 0.05715;

/// Front comparisons cover T = t√(2g/a) ≤ 2.5, height comparisons τ = t√(g/a) ≤ 2.4.
pub const FRONT_T_MAX: f64 = 2.5;
pub const HEIGHT_T_MAX: f64 = 2.4;
/// Largest time shift |ΔT| searched for the best-matched front: wider than the dam-break
/// study's gate (`SHIFT_LIMIT`), so that the gate can fail.
pub const SHIFT_SEARCH: f64 = 1.0;

/// The end time (s) of a run to τ = `tau`.
pub fn end_time(tau: f64) -> f64 {
    tau / (G / WIDTH).sqrt()
}

/// The error measures, the first the default.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "front",
        "RMS relative deviation of the front from experiment, T ≤ 2.5",
    ),
    (
        "front_shifted",
        "RMS front deviation after the best time shift (|ΔT| ≤ 1), T ≤ 2.5",
    ),
    (
        "height",
        "RMS relative deviation of the residual height from experiment, τ ≤ 2.4",
    ),
];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "The reference is an experiment: the raw front deviation holds \
    the experiment's own delayed start (the dam-break study finds the front best matched with \
    a time shift of its own), so it need not fall as dx does; a coarse run whose numerical \
    dissipation slows the front can lie closer to the experiment than a fine one. `--measure \
    front_shifted` (after the best time shift) and `--measure height` (the residual column \
    height) are the other measures; every run's three are in metrics.json.";

impl DamBreakCase {
    /// a = 0.05715 m, floor 8a, c₀ = 15 m/s (> 10√(g n² a) = 10.6 m/s),
    /// the recommended stabilisers. The run's
    /// domain reaches 20a up, so a splash over the 3a walls is not taken for a leak.
    pub fn standard(
        resolution: usize,
        approximation: ApproxKind,
        weighting: WeightingKind,
        walls: WallTreatment,
    ) -> Self {
        Self {
            a: WIDTH,
            resolution,
            floor: 8.0,
            c0: 15.0,
            approximation,
            weighting,
            walls,
            stabilisers: Stabilisation::recommended(),
            mass: MassTreatment::Lumped,
        }
    }

    pub fn dx(&self) -> f64 {
        self.a / self.resolution as f64
    }

    /// T = t√(2g/a) for time t (s).
    pub fn front_time(&self, t: f64) -> f64 {
        t * (2.0 * G / self.a).sqrt()
    }

    /// τ = t√(g/a).
    pub fn height_time(&self, t: f64) -> f64 {
        t * (G / self.a).sqrt()
    }

    /// The simulation at t = 0.
    pub fn build(&self) -> Simulation {
        self.scene().build().expect("the dam-break scene is valid")
    }

    /// The scene of the case (its end time is the schedule's, not the scene's).
    pub fn scene(&self) -> Scene {
        let (a, l, top) = (self.a, self.floor * self.a, 3.0 * self.a);
        let run = RunSection {
            domain: Some(BoxSpec {
                min: [-2.0 * a, -2.0 * a],
                max: [l + 2.0 * a, 20.0 * a],
            }),
            ..RunSection::new(1.0, 1.0)
        };
        let method = self.stabilisers.apply(
            MethodSection {
                h_over_dx: crate::cases::h_over_dx(KernelKind::CubicSpline, self.approximation),
                approximation: self.approximation,
                weighting: self.weighting,
                walls: self.walls,
                ..MethodSection::new(self.dx())
            }
            .with_mass(self.mass),
        );
        Scene::new(run, method, MaterialSection::preset("water_20c", self.c0))
            .with_safeguards(self.stabilisers.safeguards())
            .with_fluid(FluidRegion::rectangle([0.0, 0.0], [a, N2 * a]))
            .with_wall(
                WallSpec::polyline(vec![[0.0, top], [0.0, 0.0], [l, 0.0], [l, top]], Side::Left)
                    .with_slip(Slip::FreeSlip),
            )
    }
}

impl DamBreakCase {
    /// The case of the stability map and `galsph compare` at a/dx = `resolution`.
    pub fn study(resolution: f64, d: &Discretisation) -> Self {
        Self::standard(
            resolution.round() as usize,
            d.approximation,
            d.weighting,
            d.walls,
        )
    }
}

impl Case for DamBreakCase {
    fn scene(&self, _end_time: f64) -> Scene {
        self.scene()
    }

    /// The speed of free fall from the column's height.
    fn flow_speed(&self) -> f64 {
        (2.0 * G * N2 * self.a).sqrt()
    }

    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(FrontAndHeight {
            case: self,
            front: Vec::new(),
            height: Vec::new(),
        })
    }
}

/// The front and residual height at every output, against the experiment at the end.
struct FrontAndHeight<'a> {
    case: &'a DamBreakCase,
    front: Vec<(f64, f64)>,
    height: Vec<(f64, f64)>,
}

impl Measurer for FrontAndHeight<'_> {
    fn output(&mut self, sim: &Simulation) {
        let case = self.case;
        self.front
            .push((case.front_time(sim.time), front(case, sim)));
        self.height
            .push((case.height_time(sim.time), height(case, sim)));
    }

    fn finish(self: Box<Self>, _sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let front_exp = experiment("front");
        let raw = deviation(&self.front, &front_exp, FRONT_T_MAX, 0.0).0;
        let shifted = best_shift(&self.front, &front_exp, FRONT_T_MAX, SHIFT_SEARCH).1;
        let h = deviation(&self.height, &experiment("height"), HEIGHT_T_MAX, 0.0).0;
        Measured {
            measures: vec![("front", raw), ("front_shifted", shifted), ("height", h)],
            series: Vec::new(),
        }
    }
}

/// The front Z = x/a: the largest x of fluid particles within 2h of the floor that have another
/// fluid particle within 2h (detached droplets are ignored).
pub fn front(case: &DamBreakCase, sim: &Simulation) -> f64 {
    extreme(
        sim,
        2.0 * sim.params.h,
        |p| p.y < 2.0 * sim.params.h,
        |p| p.x,
    ) / case.a
}

/// The residual height H = h/(n²a): the highest fluid particle within 0.1a of the left wall,
/// detached droplets ignored.
pub fn height(case: &DamBreakCase, sim: &Simulation) -> f64 {
    extreme(sim, 2.0 * sim.params.h, |p| p.x < 0.1 * case.a, |p| p.y) / (N2 * case.a)
}

fn extreme(
    sim: &Simulation,
    reach: f64,
    keep: impl Fn(&galsph::Vector<2>) -> bool,
    key: impl Fn(&galsph::Vector<2>) -> f64,
) -> f64 {
    let fluid = &sim.pos[..sim.n_fluid];
    let mut cand: Vec<usize> = (0..fluid.len()).filter(|&i| keep(&fluid[i])).collect();
    cand.sort_by(|&i, &j| key(&fluid[j]).total_cmp(&key(&fluid[i])));
    for &i in &cand {
        let attached = fluid
            .iter()
            .enumerate()
            .any(|(j, q)| j != i && (q - fluid[i]).norm() < reach);
        if attached {
            return key(&fluid[i]);
        }
    }
    f64::NAN
}

/// Linear interpolation of a monotone-in-x series at x (clamped to its ends).
pub fn interpolate(series: &[(f64, f64)], x: f64) -> f64 {
    if series.is_empty() {
        return f64::NAN;
    }
    if x <= series[0].0 {
        return series[0].1;
    }
    for w in series.windows(2) {
        if x <= w[1].0 {
            let s = (x - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + s * (w[1].1 - w[0].1);
        }
    }
    f64::NAN
}

/// The relative deviation (sim(t + shift) − exp(t)) / exp(t) at each experimental point with
/// time t ≤ `t_max`, as (t, deviation).
pub fn point_deviations(
    sim: &[(f64, f64)],
    exp: &[(f64, f64)],
    t_max: f64,
    shift: f64,
) -> Vec<(f64, f64)> {
    exp.iter()
        .filter(|p| p.0 <= t_max)
        .map(|&(t, v)| (t, (interpolate(sim, t + shift) - v) / v))
        .collect()
}

/// RMS and max relative deviation of `sim` (shifted by `shift` in time) from `exp` over the
/// experimental points with time ≤ `t_max`. NaN when the simulation does not cover them.
pub fn deviation(sim: &[(f64, f64)], exp: &[(f64, f64)], t_max: f64, shift: f64) -> (f64, f64) {
    let devs: Vec<f64> = point_deviations(sim, exp, t_max, shift)
        .into_iter()
        .map(|(_, d)| d)
        .collect();
    if devs.is_empty() || devs.iter().any(|d| d.is_nan()) {
        return (f64::NAN, f64::NAN);
    }
    let rms = (devs.iter().map(|d| d * d).sum::<f64>() / devs.len() as f64).sqrt();
    (rms, devs.iter().fold(0.0, |m, d| m.max(d.abs())))
}

/// The shift ΔT in [−limit, limit] (step 0.001) that minimises the RMS deviation.
pub fn best_shift(sim: &[(f64, f64)], exp: &[(f64, f64)], t_max: f64, limit: f64) -> (f64, f64) {
    let steps = (limit / 1e-3).round() as i64;
    (-steps..=steps)
        .map(|k| {
            let s = k as f64 * 1e-3;
            (s, deviation(sim, exp, t_max, s).0)
        })
        .filter(|p| p.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((f64::NAN, f64::NAN))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_data_and_deviation_measures() {
        let f = experiment("front");
        let h = experiment("height");
        assert_eq!((f.len(), h.len()), (15, 17));
        assert_eq!(f[0], (0.41, 1.11));
        // a series compared with itself deviates by nothing, and is best unshifted
        assert_eq!(deviation(&f, &f, 2.5, 0.0).0, 0.0);
        assert_eq!(best_shift(&f, &f, 2.5, 0.4).0, 0.0);
        // a copy delayed by 0.2 is found again
        let late: Vec<(f64, f64)> = f.iter().map(|p| (p.0 + 0.2, p.1)).collect();
        assert!((best_shift(&late, &f, 2.5, 0.4).0 - 0.2).abs() < 1e-9);
        // a shift beyond the gate's 0.4 is found by the wider search, so the gate can fail
        let later: Vec<(f64, f64)> = f.iter().map(|p| (p.0 + 0.6, p.1)).collect();
        assert!((best_shift(&later, &f, 2.5, 1.0).0 - 0.6).abs() < 1e-9);
        assert!(best_shift(&later, &f, 2.5, 0.4).0.abs() <= 0.4);
    }
}
