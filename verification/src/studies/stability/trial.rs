//! One trial of the stability map: a case's scene with a variant and a set of knobs (CFL, h/dx,
//! initial jitter, sound speed, viscosity), run through the one run loop and judged on whether
//! it completes, and if it does, its error against the case's exact or experimental reference
//! (or, for the drop impact and the mould filling, which have none, the quantities whose
//! difference to the finest run `galsph compare` takes).
//!
//! A run **completes** when it reaches its end time with
//! - no step error: no NaN or non-physical state, no particle lost from the domain, no Δt
//!   below the scene's floor (`StepError`);
//! - no Δt collapse: no step shorter than [`DT_COLLAPSE`] times the first;
//! - no penetration: no fluid particle behind a wall line, counted every step before any
//!   correction ([`galsph::simulation::Counters::penetrations`]; the mould filling's runs, which
//!   `galsph compare` runs and its study gates by this count, go on and count them);
//! - kinetic energy below twice the initial total energy (kinetic + potential above the lowest
//!   fluid particle + elastic), checked at every output (not where an inlet brings the energy
//!   in: the mould filling starts empty).
//!
//! The run stops at the first of these, so a failing trial costs only the steps up to it.

use crate::cases::dam_break::{best_shift, deviation, experiment, front, height, DamBreakCase};
use crate::cases::drop_impact::{self, ImpactCase};
use crate::cases::elliptical_drop::{self, DropCase};
use crate::cases::hydrostatic::{self, ColumnCase};
use crate::cases::mould_filling::{self as mould_case_mod, MouldCase};
use crate::cases::{h_over_dx, Stabilisers};
use crate::report::Level;
use crate::studies::mould_filling;
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::run::{run_resumable, RunError, Schedule};
use galsph::scene::Scene;
use galsph::simulation::Simulation;
use galsph::walls::WallTreatment;
use serde::Serialize;
use std::time::Instant;

/// A step shorter than this fraction of the first step is a Δt collapse.
pub const DT_COLLAPSE: f64 = 0.01;
/// Seed of the initial jitter (the same cloud for every variant of a case).
pub const JITTER_SEED: u64 = 2026;
/// Outputs per trial (energy checks and the dam break's front samples).
const OUTPUTS: usize = 40;

/// The cases of the map (the first three) and of `galsph compare` (all five).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    EllipticalDrop,
    HydrostaticColumn,
    DamBreak,
    /// The paper's first example, measured by self-convergence.
    DropImpact,
    /// The paper's mould filling, measured by self-convergence.
    MouldFilling,
}

impl CaseKind {
    pub fn name(self) -> &'static str {
        match self {
            CaseKind::EllipticalDrop => "elliptical drop",
            CaseKind::HydrostaticColumn => "hydrostatic column",
            CaseKind::DamBreak => "dam break",
            CaseKind::DropImpact => "drop impact",
            CaseKind::MouldFilling => "mould filling",
        }
    }

    /// The file-name stem of the case's plots.
    pub fn stem(self) -> &'static str {
        match self {
            CaseKind::EllipticalDrop => "elliptical_drop",
            CaseKind::HydrostaticColumn => "hydrostatic_column",
            CaseKind::DamBreak => "dam_break",
            CaseKind::DropImpact => "drop_impact",
            CaseKind::MouldFilling => "mould_filling",
        }
    }

    /// Whether the case has walls (the drops have none: the impact's pool is free).
    pub fn has_walls(self) -> bool {
        !matches!(self, CaseKind::EllipticalDrop | CaseKind::DropImpact)
    }

    /// Whether the case has no exact or experimental reference, so that its error is the
    /// difference to the same variant's finest run (its `series`, compared output by output).
    pub fn self_converging(self) -> bool {
        matches!(self, CaseKind::DropImpact | CaseKind::MouldFilling)
    }

    /// Whether a run stops at the first fluid particle behind a wall (every case but the
    /// mould filling, whose runs go on and count them: its study gates that count, and
    /// `galsph compare` shows it beside the fronts).
    pub fn stops_at_penetration(self) -> bool {
        self != CaseKind::MouldFilling
    }

    /// "dx = 0.025 m", "H/dx = 40", "a/dx = 40", "D/dx = 25", "w/dx = 28".
    pub fn resolution_label(self, resolution: f64) -> String {
        match self {
            CaseKind::EllipticalDrop => format!("dx = {resolution} m"),
            CaseKind::HydrostaticColumn => format!("H/dx = {resolution}"),
            CaseKind::DamBreak => format!("a/dx = {resolution}"),
            CaseKind::DropImpact => format!("D/dx = {resolution}"),
            CaseKind::MouldFilling => format!("w/dx = {resolution}"),
        }
    }

    /// The names of the case's error measures, the first the default ([`Trial::measures`]),
    /// with what each measures.
    pub fn measures(self) -> &'static [(&'static str, &'static str)] {
        match self {
            CaseKind::EllipticalDrop => &[
                (
                    "b_moments",
                    "relative error of b (second moments) at the end",
                ),
                (
                    "b_extreme",
                    "relative error of b (extreme particle) at the end",
                ),
            ],
            CaseKind::HydrostaticColumn => {
                &[("l2_pressure", "L2 pressure error over ρ₀gH at the end")]
            }
            CaseKind::DamBreak => &[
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
            ],
            CaseKind::DropImpact => &[
                (
                    "drop_penetration",
                    "RMS difference of the drop's penetration to the variant's finest run over \
                     the outputs, over D",
                ),
                (
                    "crater_depth",
                    "RMS difference of the crater depth to the variant's finest run over the \
                     outputs, over D",
                ),
                (
                    "crown_height",
                    "RMS difference of the crown height to the variant's finest run over the \
                     outputs, over D",
                ),
            ],
            CaseKind::MouldFilling => &[
                (
                    "front_right",
                    "RMS difference of the right front's angle φ_R to the variant's finest run \
                     over the outputs (rad)",
                ),
                (
                    "front_left",
                    "RMS difference of the left front's angle φ_L to the variant's finest run \
                     over the outputs (rad)",
                ),
                (
                    "jet_front",
                    "RMS difference of the jet front on the axis to the variant's finest run \
                     over the outputs before the impact, over R",
                ),
            ],
        }
    }

    /// What the case's default error measures.
    pub fn error_name(self) -> &'static str {
        self.measures()[0].1
    }
}

/// Where a case is run: its resolution and end time.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Setting {
    pub case: CaseKind,
    /// dx (m) for the drop, H/dx for the column, a/dx for the dam break, D/dx for the drop
    /// impact, w/dx for the mould.
    pub resolution: f64,
    /// Simulated time (s).
    pub end_time: f64,
}

/// One row of the map: approximation, weighting, kernel and wall treatment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Variant {
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    /// Ignored by the drop (no walls).
    pub walls: WallTreatment,
}

impl Variant {
    /// "MLS W_V · cubic spline · dummy" (no walls for the drop).
    pub fn label(&self, case: CaseKind) -> String {
        let approx = match (self.approximation, self.weighting) {
            (ApproxKind::SymmetricSph, _) => "symmetric SPH".to_string(),
            (ApproxKind::ClassicSph, _) => "classic SPH (Galerkin)".to_string(),
            (ApproxKind::CorrectedSph, _) => "corrected SPH".to_string(),
            (a, w) => format!(
                "{} {}",
                if a == ApproxKind::MlsLinear {
                    "MLS"
                } else {
                    "quad. MLS"
                },
                if w == WeightingKind::Volume {
                    "W_V"
                } else {
                    "W"
                }
            ),
        };
        let kernel = self.kernel.name().replace('_', " ");
        if case.has_walls() {
            format!(
                "{approx} · {kernel} · {}",
                galsph::scene::scene_name(&self.walls)
            )
        } else {
            format!("{approx} · {kernel}")
        }
    }
}

/// The knobs a trial turns away from the case's defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Knobs {
    /// Courant number (the scene default when None).
    pub cfl: Option<f64>,
    /// h/dx (the studies' choice for the kernel and approximation when None).
    pub h_over_dx: Option<f64>,
    /// Initial jitter as a fraction of dx.
    pub jitter: f64,
    /// c₀ over the case's flow speed (the case's own c₀ when None).
    pub c0_factor: Option<f64>,
    /// Dynamic viscosity (Pa·s; the case's own when None).
    pub mu: Option<f64>,
    /// c₀ as a multiple of the case's own c₀ (applied after `c0_factor`): the weakly
    /// compressible model's O(Ma²) error shows as the change of the error with it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c0_multiple: Option<f64>,
    /// The mass matrix (the case's, lumped, when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<MassTreatment>,
    /// The stabilisers and the wall clearance (the case's, the recommended scheme, when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stabilisers: Option<Stabilisers>,
    /// `method.shifting_region`, the depth of the shift's free-surface region in lattice
    /// spacings (the scene's default when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shifting_region: Option<f64>,
}

/// How a trial ended.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Trial {
    /// None when the run completed; otherwise "refused: …" or why it stopped, one line.
    pub failure: Option<String>,
    /// The case's error (NaN unless the run completed): the first of `measures`, or the one a
    /// comparison chose ([`crate::compare::plan::Plan::measure`]).
    pub error: f64,
    /// Every error measure of the case by name ([`CaseKind::measures`]; empty unless the run
    /// completed).
    pub measures: Vec<(String, f64)>,
    /// Fluid particles at the end (0 when refused).
    pub particles: usize,
    pub steps: u64,
    /// Simulated time reached (s).
    pub end_time: f64,
    pub fallback_rows: u64,
    /// Wall time (s), trials running two at a time: for the reader, not a benchmark.
    pub wall_seconds: f64,
    /// The self-converging cases' measured quantities at every output, dimensionless (over D
    /// or R; angles in radians), by measure name: what the difference to the finest run is
    /// taken of ([`crate::report::rms_difference`]). Empty for the other cases.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub series: Vec<(String, Vec<f64>)>,
    /// Fluid particles behind a wall line, counted every step before any correction
    /// (particle × step), in a case whose runs go on past them (the mould filling, whose
    /// study gates them instead); any other case's run stops at the first.
    #[serde(skip_serializing_if = "is_zero")]
    pub penetrations: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl Trial {
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }

    pub fn refused(&self) -> bool {
        self.failure
            .as_deref()
            .is_some_and(|f| f.starts_with("refused: "))
    }

    fn refused_because(reason: String) -> Self {
        Self {
            failure: Some(format!("refused: {reason}")),
            error: f64::NAN,
            ..Self::default()
        }
    }
}

/// The case's scene for `variant` at `setting`, with `knobs` applied (the sound-speed knob in
/// units of the case's flow speed U, m/s).
pub fn scene(setting: &Setting, variant: &Variant, knobs: &Knobs) -> Scene {
    let (mut scene, flow_speed) = match setting.case {
        CaseKind::EllipticalDrop => {
            let case = drop_case(setting, variant);
            (case.scene(setting.end_time), case.a0 * case.radius)
        }
        CaseKind::HydrostaticColumn => {
            let case = column_case(setting, variant);
            (case.scene(), (case.g * case.depth).sqrt())
        }
        CaseKind::DamBreak => {
            let case = dam_case(setting, variant);
            // the speed of free fall from the column's height
            let u =
                (2.0 * crate::cases::dam_break::G * crate::cases::dam_break::N2 * case.a).sqrt();
            (case.scene(), u)
        }
        CaseKind::DropImpact => {
            let case = impact_case(setting, variant);
            (case.scene(), case.speed)
        }
        CaseKind::MouldFilling => {
            let case = mould_case(setting, variant);
            (case.scene(), case.speed)
        }
    };
    scene.method.kernel = variant.kernel;
    scene.method.h_over_dx = knobs
        .h_over_dx
        .unwrap_or_else(|| h_over_dx(variant.kernel, variant.approximation));
    if let Some(cfl) = knobs.cfl {
        scene.run.cfl = cfl;
    }
    for region in &mut scene.fluids {
        region.jitter = knobs.jitter;
        region.jitter_seed = JITTER_SEED;
    }
    if let Some(f) = knobs.c0_factor {
        scene.material.c0 = Some(f * flow_speed);
        scene.material.kappa = None;
    }
    if let Some(mu) = knobs.mu {
        scene.material.mu = Some(mu);
    }
    if let (Some(m), Some(c0)) = (knobs.c0_multiple, scene.material.c0) {
        scene.material.c0 = Some(m * c0);
    }
    if let Some(mass) = knobs.mass {
        scene.method.mass = mass;
    }
    if let Some(s) = knobs.stabilisers {
        scene.method = s.apply(scene.method);
        scene.safeguards.wall_clearance = s.clearance;
    }
    if let Some(region) = knobs.shifting_region {
        scene.method.shifting_region = region;
    }
    scene
}

fn drop_case(setting: &Setting, variant: &Variant) -> DropCase {
    DropCase::monaghan(setting.resolution, variant.approximation, variant.weighting)
}

fn column_case(setting: &Setting, variant: &Variant) -> ColumnCase {
    ColumnCase {
        weighting: variant.weighting,
        ..ColumnCase::standard(
            setting.resolution.round() as usize,
            variant.approximation,
            variant.kernel,
            variant.walls,
        )
    }
}

fn dam_case(setting: &Setting, variant: &Variant) -> DamBreakCase {
    DamBreakCase::standard(
        setting.resolution.round() as usize,
        variant.approximation,
        variant.weighting,
        variant.walls,
    )
}

/// The drop impact at the study's parameters (the reconstruction of the paper's).
fn impact_case(setting: &Setting, variant: &Variant) -> ImpactCase {
    ImpactCase {
        approximation: variant.approximation,
        weighting: variant.weighting,
        kernel: variant.kernel,
        ..ImpactCase::paper(setting.resolution)
    }
}

/// The mould filling at the study's parameters (its c₀ of 10 U, not the paper's 1 000 m/s).
fn mould_case(setting: &Setting, variant: &Variant) -> MouldCase {
    MouldCase {
        approximation: variant.approximation,
        weighting: variant.weighting,
        kernel: variant.kernel,
        walls: variant.walls,
        ..mould_filling::Config::for_level(Level::Default).case(setting.resolution)
    }
}

/// The self-converging cases' quantities of a state, in the order of [`CaseKind::measures`].
enum Quantities {
    Impact(ImpactCase, usize),
    Mould(MouldCase),
}

impl Quantities {
    fn of(setting: &Setting, variant: &Variant) -> Option<Self> {
        match setting.case {
            CaseKind::DropImpact => {
                let case = impact_case(setting, variant);
                Some(Quantities::Impact(case, case.drop_particles()))
            }
            CaseKind::MouldFilling => Some(Quantities::Mould(mould_case(setting, variant))),
            _ => None,
        }
    }

    fn measure(&self, sim: &Simulation) -> [f64; 3] {
        match self {
            Quantities::Impact(case, n_drop) => {
                let m = drop_impact::measure(case, sim, *n_drop);
                [m.drop_penetration, m.crater_depth, m.crown_height].map(|x| x / case.diameter)
            }
            Quantities::Mould(case) => {
                let m = mould_case_mod::measure(case, sim);
                [m.front_right, m.front_left, m.jet_front / case.radius]
            }
        }
    }
}

/// Kinetic and total (kinetic + potential above `datum` + elastic) energy of the fluid (J/m),
/// from [`Simulation::diagnostics`] with its potential (measured from y = 0) moved to `datum`.
fn energies(sim: &Simulation, datum: f64) -> (f64, f64) {
    let d = sim.diagnostics();
    let potential = d.potential + d.mass * sim.params.gravity.y * datum;
    (d.kinetic, d.kinetic + potential + d.elastic)
}

/// The Δt-collapse judge of a run: the first full step's Δt, and every later step against it.
#[derive(Clone, Copy, Debug, Default)]
pub struct CollapseJudge {
    first: Option<f64>,
}

impl CollapseJudge {
    /// Judges the step that led to `sim`'s state. A step cut short to land on an output time
    /// (or the end: [`Simulation::dt_cap_time`]) is neither judged nor taken as the first.
    pub fn judge(&mut self, sim: &Simulation) -> Result<(), String> {
        let capped = (sim.time - sim.dt_cap_time).abs() <= 1e-12 * sim.time.abs().max(1e-300);
        if capped {
            return Ok(());
        }
        let first = *self.first.get_or_insert(sim.dt_prev);
        if sim.dt_prev < DT_COLLAPSE * first {
            return Err(format!(
                "Δt collapse: Δt = {:.3e} s at step {} (t = {:.4e} s), the first step's {:.3e} s",
                sim.dt_prev, sim.steps, sim.time, first
            ));
        }
        Ok(())
    }
}

/// Runs one trial.
pub fn run_trial(setting: &Setting, variant: &Variant, knobs: &Knobs) -> Trial {
    let start = Instant::now();
    let scene = scene(setting, variant, knobs);
    // an inlet brings the energy in (the mould starts empty): no runaway bound from t = 0
    let energy_bound = scene.inlets.is_empty();
    let mut sim = match scene.build() {
        Ok(sim) => sim,
        Err(e) => return Trial::refused_because(e.to_string()),
    };
    let x0 = sim.pos[..sim.n_fluid].to_vec();
    let top0 = x0.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    // potential energy above the lowest fluid particle at t = 0
    let datum = x0.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let (_, e0) = energies(&sim, datum);
    let dam = (setting.case == CaseKind::DamBreak).then(|| dam_case(setting, variant));
    let quantities = Quantities::of(setting, variant);
    let mut series: [Vec<f64>; 3] = Default::default();
    let stop_at_penetration = setting.case.stops_at_penetration();
    let (mut front_series, mut height_series) = (Vec::new(), Vec::new());
    let mut collapse = CollapseJudge::default();
    let sched = Schedule {
        end_time: setting.end_time,
        output_interval: setting.end_time / OUTPUTS as f64,
        max_steps: None,
    };
    let result = run_resumable(
        &mut sim,
        &sched,
        None,
        false,
        |s| {
            if let Some(case) = &dam {
                front_series.push((case.front_time(s.time), front(case, s)));
                height_series.push((case.height_time(s.time), height(case, s)));
            }
            if let Some(q) = &quantities {
                for (v, x) in series.iter_mut().zip(q.measure(s)) {
                    v.push(x);
                }
            }
            let (kinetic, _) = energies(s, datum);
            if energy_bound && kinetic > 2.0 * e0 {
                return Err(format!(
                    "kinetic energy {kinetic:.3e} J/m exceeds twice the initial total energy \
                     {e0:.3e} J/m at t = {:.4e} s",
                    s.time
                ));
            }
            Ok(())
        },
        |s, _| {
            if stop_at_penetration && s.counts.penetrations > 0 {
                return Err(format!(
                    "a fluid particle behind a wall at step {} (t = {:.4e} s)",
                    s.steps, s.time
                ));
            }
            collapse.judge(s)
        },
    );
    let failure = result.err().map(|e| match e {
        RunError::Step { error, .. } => error.to_string(),
        RunError::Output(msg) => msg,
    });
    let measures = if failure.is_some() {
        Vec::new()
    } else {
        match setting.case {
            CaseKind::EllipticalDrop => {
                let m = elliptical_drop::measure(&drop_case(setting, variant), &x0, &sim);
                vec![
                    ("b_moments", m.rel_err_b_moments),
                    ("b_extreme", m.rel_err_b_extreme),
                ]
            }
            CaseKind::HydrostaticColumn => {
                let m = hydrostatic::measure(&column_case(setting, variant), &sim, top0);
                vec![("l2_pressure", m.l2_pressure)]
            }
            CaseKind::DamBreak => {
                use crate::studies::dam_break::{FRONT_T_MAX, HEIGHT_T_MAX, SHIFT_SEARCH};
                let front_exp = experiment("front");
                let raw = deviation(&front_series, &front_exp, FRONT_T_MAX, 0.0).0;
                let shifted = best_shift(&front_series, &front_exp, FRONT_T_MAX, SHIFT_SEARCH).1;
                let h = deviation(&height_series, &experiment("height"), HEIGHT_T_MAX, 0.0).0;
                vec![("front", raw), ("front_shifted", shifted), ("height", h)]
            }
            // against the finest run, once it has run ([`crate::compare::run`])
            CaseKind::DropImpact | CaseKind::MouldFilling => Vec::new(),
        }
    };
    let error = measures.first().map_or(f64::NAN, |m| m.1);
    Trial {
        failure,
        error,
        measures: measures
            .into_iter()
            .map(|(name, value)| (name.to_string(), value))
            .collect(),
        particles: sim.n_fluid,
        steps: sim.steps,
        end_time: sim.time,
        fallback_rows: sim.counts.fallback_rows,
        wall_seconds: start.elapsed().as_secs_f64(),
        series: if quantities.is_some() {
            setting
                .case
                .measures()
                .iter()
                .zip(series)
                .map(|(m, v)| (m.0.to_string(), v))
                .collect()
        } else {
            Vec::new()
        },
        penetrations: if stop_at_penetration {
            0
        } else {
            sim.counts.penetrations
        },
    }
}
