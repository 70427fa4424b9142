//! The paper's mould filling (§4, Figures 4–7): a jet enters a circular mould with a circular
//! core through a gate at 18 m/s, μ = 0.01 kg/(m·s), the wave celerity 1 000 m/s, 14 314
//! particles. The paper's Figure 4 (the dimensions) and the Schmid & Klein die drawing are not
//! available; the geometry here is a reconstruction consistent with the text, every number with
//! its reason in `references/mould_filling/README.md`. The geometry is scene data
//! ([`MouldCase::scene`], `scenes/mould_filling.toml`), so a user with the drawing can type it in.
//!
//! The cavity is a circle of radius R about the origin with a concentric core of radius r_c;
//! the gate is a gap of width w in the outer wall at the bottom, and the jet enters upwards,
//! aimed at the core, through an inlet ([`galsph::inlet`]) on the gap's chord.
//!
//! There is no exact solution; the study measures the jet front before the impact, the impact
//! time, the two fronts going round the core and their symmetry, when they meet, the filled area
//! against the injected volume, and pressures at probes ([`measure`]).

use crate::cases::indicator::{Indicator, SURFACE_LEVEL};
use crate::cases::{Case, Discretisation, Measurer, Series, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::scene::{
    BoxSpec, InletSpec, MaterialSection, MethodSection, RunSection, Scene, WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallPressure, WallTreatment};
use galsph::Vector;
use rayon::prelude::*;

type V2 = Vector<2>;

/// Parameters of the case (SI).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct MouldCase {
    /// Cavity radius R (m).
    pub radius: f64,
    /// Core radius r_c (m).
    pub core_radius: f64,
    /// Gate width w (m).
    pub gate_width: f64,
    /// Jet speed at the gate U (m/s), upwards.
    pub speed: f64,
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Dynamic viscosity (Pa·s).
    pub mu: f64,
    /// Gravity along −y (m/s²).
    pub gravity: f64,
    /// w/dx, the particle columns across the gate.
    pub resolution: f64,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub walls: WallTreatment,
    /// The fluid acceleration in the wall pressure's extrapolation (the scene's default: g
    /// only, Adami et al.'s eq. 27 as published).
    pub wall_pressure: WallPressure,
    pub stabilisers: Stabilisation,
    /// How far each runner wall turns out along the outer wall at the gate (m; 0: straight).
    pub runner_flange: f64,
}

/// w/dx of the paper's 14 314 particles at [`END_TIME`] in this geometry: w/dx columns of
/// ⌊U t/dx + ½⌋ particles have entered by t, 14 392 at w/dx = 28 (+0.5 %).
pub const PAPER_RESOLUTION: f64 = 28.0;
/// The end of a run, from the opening of the gate (s): past the time the fronts meet behind
/// the core (9.4 ms at w/dx = 16 in a trial run).
pub const END_TIME: f64 = 0.0102;
/// The sound speed of the studies' runs (m/s): 10 U; the paper's 1 000 m/s costs 5.5 times the
/// steps (the mould study measures what that changes).
pub const STUDY_C0: f64 = 180.0;

/// The error measures, the first the default: each against the variant's finest run.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "front_right",
        "RMS difference of the right front's angle φ_R to the variant's finest run over the \
         outputs (rad)",
    ),
    (
        "front_left",
        "RMS difference of the left front's angle φ_L to the variant's finest run over the \
         outputs (rad)",
    ),
    (
        "jet_front",
        "RMS difference of the jet front on the axis to the variant's finest run over the \
         outputs before the impact, over R",
    ),
];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "There is no exact or experimental reference: the error is each \
    run's difference to the same variant's finest run (the fronts' angles, RMS over the \
    outputs, in radians), which is the reference and has no error of its own, so a line has one \
    point fewer than the resolutions. The runs go on past a fluid particle behind a wall and \
    count them (the status column; the mould study gates that count). c₀ is the study's \
    180 m/s (10 U). `--measure front_left` and `--measure jet_front` are the other measures.";
/// Length of the runner below the gate (m): more than the inlet particles' depth at the
/// coarsest resolution the study runs (5 layers of w/8 for quadratic MLS).
pub const RUNNER_LENGTH: f64 = 0.008;
/// How far each runner wall turns out along the outer wall at the gate (m): more than a
/// support radius at w/dx = 8.
pub const RUNNER_FLANGE: f64 = 0.004;
/// The time after the impact of the paper's Figure 6 (s).
pub const FIGURE6_AFTER_IMPACT: f64 = 5.76e-3;

impl MouldCase {
    /// The reconstruction: R = 50 mm, r_c = 15 mm, w = 10 mm, U = 18 m/s, ρ₀ = 1000 kg/m³,
    /// μ = 0.01 Pa·s, c₀ = 1000 m/s, g = 9.81 m/s² against the jet, at w/dx = `resolution`;
    /// linear MLS (W_V), cubic spline, dummy walls (no slip), the recommended stabilisers.
    pub fn paper(resolution: f64) -> Self {
        Self {
            radius: 0.05,
            core_radius: 0.015,
            gate_width: 0.01,
            speed: 18.0,
            rho0: 1000.0,
            c0: 1000.0,
            mu: 0.01,
            gravity: 9.81,
            resolution,
            kernel: KernelKind::CubicSpline,
            approximation: ApproxKind::MlsLinear,
            weighting: WeightingKind::Volume,
            walls: WallTreatment::Dummy,
            wall_pressure: WallPressure::default(),
            stabilisers: Stabilisation::recommended(),
            runner_flange: RUNNER_FLANGE,
        }
    }

    pub fn dx(&self) -> f64 {
        self.gate_width / self.resolution
    }

    /// The gate line's height: the chord of the gap in the outer wall (m).
    pub fn gate_y(&self) -> f64 {
        -(self.radius.powi(2) - 0.25 * self.gate_width.powi(2)).sqrt()
    }

    /// The half-angle of the gap seen from the centre (rad).
    pub fn gap_half_angle(&self) -> f64 {
        (0.5 * self.gate_width / self.radius).asin()
    }

    /// The time the jet would reach the core at the gate speed (s).
    pub fn free_flight_impact(&self) -> f64 {
        (self.gate_y().abs() - self.core_radius) / self.speed
    }

    /// The scene (its end time is the schedule's, not the scene's).
    pub fn scene(&self) -> Scene {
        let r = self.radius;
        let run = RunSection {
            domain: Some(BoxSpec {
                min: [-1.5 * r, -1.5 * r],
                max: [1.5 * r, 1.5 * r],
            }),
            ..RunSection::new(END_TIME, END_TIME)
        };
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            kernel: self.kernel,
            approximation: self.approximation,
            weighting: self.weighting,
            walls: self.walls,
            wall_pressure: self.wall_pressure,
            ..MethodSection::new(self.dx())
        });
        let gap = self.gap_half_angle().to_degrees();
        let (half, y) = (0.5 * self.gate_width, self.gate_y());
        // the runner: free-slip walls along the jet's sides below the gate, each turning out
        // along the outer wall at the gate's corner, so that nothing in the cavity lies beyond
        // their ends
        let (depth, flange) = (RUNNER_LENGTH, self.runner_flange);
        let runner = |x: f64, side: Side| {
            let mut points = vec![[x, y - depth], [x, y]];
            if flange > 0.0 {
                points.push([x + x.signum() * flange, y]);
            }
            WallSpec::polyline(points, side).with_slip(Slip::FreeSlip)
        };
        Scene::new(
            run,
            method,
            MaterialSection::new(self.rho0, self.c0, self.mu),
        )
        .with_gravity([0.0, -self.gravity])
        .with_safeguards(self.stabilisers.safeguards())
        .with_wall(runner(-half, Side::Right))
        .with_wall(runner(half, Side::Left))
        .with_wall(WallSpec::arc(
            [0.0, 0.0],
            r,
            -90.0 + gap,
            270.0 - gap,
            Side::Inside,
        ))
        .with_wall(WallSpec::circle(
            [0.0, 0.0],
            self.core_radius,
            Side::Outside,
        ))
        .with_inlet(InletSpec::new([-half, y], [half, y], [0.0, self.speed]))
    }

    /// Why the scene refuses this case, if it does.
    pub fn refusal(&self) -> Option<String> {
        self.scene().validate().err().map(|e| e.to_string())
    }

    /// The simulation at t = 0.
    pub fn build(&self) -> Simulation {
        self.scene().build().expect("the mould scene is valid")
    }

    /// The pressure probes (name, point in m): below the core where the jet hits it, beside
    /// the core on either side, above the core where the fronts meet, and on the outer wall
    /// level with the centre.
    pub fn probes(&self) -> Vec<(&'static str, V2)> {
        let (rc, r) = (self.core_radius, self.radius);
        let near = 2.0 * self.dx();
        vec![
            ("core bottom", V2::new(0.0, -rc - near)),
            ("core right", V2::new(rc + near, 0.0)),
            ("core left", V2::new(-rc - near, 0.0)),
            ("core top", V2::new(0.0, rc + near)),
            ("wall right", V2::new(r - near, 0.0)),
        ]
    }
}

/// The fronts and budgets of one state (SI; angles in radians from the bottom of the core,
/// φ = atan2(x, −y): 0 below the core, π/2 to its right, π above it).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct MouldState {
    pub time: f64,
    /// Free fluid particles.
    pub particles: usize,
    /// The top of the jet on the axis x = 0 below the core: the highest point of the lowest
    /// stretch of the axis where the indicator is ≥ ½ (m), NaN before the jet has entered.
    pub jet_front: f64,
    /// The angular positions of the right (x > 0) and left fronts (rad): the largest |φ| on
    /// each side of the wet region (cells of dx/2 where the indicator is ≥ ½) connected to the
    /// gate; NaN while the jet has not entered.
    pub front_right: f64,
    pub front_left: f64,
    /// Their left–right asymmetry as an arc length at the cavity radius, R |φ_R − φ_L| (m).
    pub asymmetry: f64,
    /// Area inside the cavity where the indicator is ≥ ½ (m², per metre of depth).
    pub filled_area: f64,
    /// Length of that area's boundary (m): the edges between its cells and the others, free
    /// surface and walls alike (a staircase: up to 4/π of a slanted line's length).
    pub wet_boundary: f64,
    /// Injected volume at ρ₀, injected mass / ρ₀ (m²).
    pub injected_volume: f64,
    /// The free fluid's volume Σ m/ρ (m²): the injected volume less its compression.
    pub volume: f64,
    /// Mass of the free fluid (kg/m) and the inlets' injected mass.
    pub mass: f64,
    pub injected_mass: f64,
    /// Pressure at each probe (Pa): the Shepard mean of the fluid's pressure there, NaN where
    /// the indicator is below ½ (dry).
    pub probes: [f64; 5],
    /// Fluid particles behind a wall, counted before any correction, so far.
    pub penetrations: u64,
}

/// The wet cells connected to the gate: a flood fill over the 8 neighbours of each cell,
/// from the wet cells within 2 dx above the gate's chord.
fn connected_to_gate(wet: &[bool], side: usize, n: i64, cell: f64, case: &MouldCase) -> Vec<bool> {
    let mut seen = vec![false; wet.len()];
    let mut stack = Vec::new();
    // the rows of cells up to 2 dx above the gate's line, across the gate
    let j0 = (case.gate_y() / cell).floor() as i64 + n;
    let half = (0.5 * case.gate_width / cell).ceil() as i64;
    for j in j0..j0 + 5 {
        for i in -half..half {
            let k = j as usize * side + (i + n) as usize;
            if wet[k] && !seen[k] {
                seen[k] = true;
                stack.push(k);
            }
        }
    }
    while let Some(k) = stack.pop() {
        let (i, j) = ((k % side) as i64, (k / side) as i64);
        for (di, dj) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= side as i64 || b >= side as i64 {
                continue;
            }
            let m = b as usize * side + a as usize;
            if wet[m] && !seen[m] {
                seen[m] = true;
                stack.push(m);
            }
        }
    }
    seen
}

/// Measures `sim`'s state.
pub fn measure(case: &MouldCase, sim: &Simulation) -> MouldState {
    let nf = sim.fluid_end();
    let dx = case.dx();
    let pos = &sim.pos[..nf];
    let vol: Vec<f64> = (0..nf).map(|i| sim.mass[i] / sim.rho[i]).collect();
    let c = Indicator::new(pos, &vol, dx);
    let rc = case.core_radius;
    // the jet front: the top of the lowest wet stretch of the axis, scanned up from dx below
    // the gate towards the core's bottom, so that drops the jet's tip sheds ahead of it do not
    // count (as for the fronts below; scanning down from the core, a drop on the axis 4 mm
    // ahead of the tip at 1.6 ms was taken for the front at w/dx = 28). The points are those
    // of that downward scan, −r_c − k dx/4: the jet stalls about dx short of the core, where
    // the impact's "within dx" is decided to a quarter of dx
    let jet_front = jet_front(case, &c, dx);
    // the wet cells (c ≥ ½, cells of dx/2 over the cavity), the filled area, and the fronts:
    // the furthest angle either side reached by the wet region connected to the gate (splashed
    // drops, which are not connected to it, do not count)
    let cell = 0.5 * dx;
    let n = (case.radius / cell).ceil() as i64;
    let side = (2 * n) as usize;
    let centre_of = |i: i64, j: i64| V2::new((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
    let in_cavity = |q: &V2| q.norm() < case.radius && q.norm() > rc;
    let wet: Vec<bool> = (0..side * side)
        .into_par_iter()
        .map(|k| {
            let q = centre_of((k % side) as i64 - n, (k / side) as i64 - n);
            in_cavity(&q) && c.value(&q) >= SURFACE_LEVEL
        })
        .collect();
    let filled = wet.iter().filter(|&&w| w).count();
    let wet_boundary = boundary_edges(&wet, side) as f64 * cell;
    let connected = connected_to_gate(&wet, side, n, cell, case);
    let (front_right, front_left) = fronts(&connected, side, n, cell);
    let asymmetry = case.radius * (front_right - front_left).abs();
    let injected_mass = sim.inlets().map_or(0.0, |i| i.injected_mass);
    let pressures = sim.pressures();
    let probes = case.probes();
    let mut probe_p = [f64::NAN; 5];
    for (k, (_, x)) in probes.iter().enumerate() {
        if c.value(x) >= SURFACE_LEVEL {
            probe_p[k] = c.mean(x, &pressures[..nf]);
        }
    }
    MouldState {
        time: sim.time,
        particles: nf,
        jet_front,
        front_right,
        front_left,
        asymmetry,
        filled_area: filled as f64 * cell * cell,
        wet_boundary,
        injected_volume: injected_mass / case.rho0,
        volume: vol.iter().sum(),
        mass: sim.diagnostics().mass,
        injected_mass,
        probes: probe_p,
        penetrations: sim.counters().penetrations,
    }
}

/// The edges between wet cells and the others (the grid's edge counts as dry) on a `side` ×
/// `side` grid.
fn boundary_edges(wet: &[bool], side: usize) -> usize {
    let at = |i: i64, j: i64| {
        (0..side as i64).contains(&i) && (0..side as i64).contains(&j) && {
            wet[j as usize * side + i as usize]
        }
    };
    let mut edges = 0;
    for (k, _) in wet.iter().enumerate().filter(|(_, &w)| w) {
        let (i, j) = ((k % side) as i64, (k / side) as i64);
        edges += [(-1, 0), (1, 0), (0, -1), (0, 1)]
            .iter()
            .filter(|(di, dj)| !at(i + di, j + dj))
            .count();
    }
    edges
}

/// The jet front on the axis (m): the top of the lowest wet stretch, scanned up in steps of
/// dx/4 from dx below the gate towards the core's bottom (see [`measure`]).
fn jet_front(case: &MouldCase, c: &Indicator, dx: f64) -> f64 {
    let rc = case.core_radius;
    let wet_at = |y: f64| c.value(&V2::new(0.0, y)) >= SURFACE_LEVEL;
    let step = 0.25 * dx;
    let lowest = ((-rc - (case.gate_y() - dx)) / step).ceil() as i64 - 1;
    let mut jet_front = f64::NAN;
    for k in (0..=lowest).rev() {
        let y = -rc - k as f64 * step;
        if wet_at(y) {
            jet_front = y;
        } else if jet_front.is_finite() {
            break;
        }
    }
    jet_front
}

/// The furthest angles φ_R, φ_L (rad from the bottom) either side that the wet cells
/// `connected` to the gate reach.
fn fronts(connected: &[bool], side: usize, n: i64, cell: f64) -> (f64, f64) {
    let centre_of = |i: i64, j: i64| V2::new((i as f64 + 0.5) * cell, (j as f64 + 0.5) * cell);
    let phi = |q: &V2| q.x.atan2(-q.y);
    let (mut front_right, mut front_left) = (f64::NAN, f64::NAN);
    for (k, _) in connected.iter().enumerate().filter(|(_, &c)| c) {
        let q = centre_of((k % side) as i64 - n, (k / side) as i64 - n);
        let f = phi(&q);
        if q.x >= 0.0 {
            front_right = if front_right.is_nan() {
                f
            } else {
                front_right.max(f)
            };
        } else {
            front_left = if front_left.is_nan() {
                -f
            } else {
                front_left.max(-f)
            };
        }
    }
    (front_right, front_left)
}

impl MouldCase {
    /// The case of the stability map and `galsph compare` at w/dx = `resolution`, at the
    /// studies' c₀ ([`STUDY_C0`]).
    pub fn study(resolution: f64, d: &Discretisation) -> Self {
        MouldCase {
            approximation: d.approximation,
            weighting: d.weighting,
            kernel: d.kernel,
            walls: d.walls,
            c0: STUDY_C0,
            ..MouldCase::paper(resolution)
        }
    }
}

impl Case for MouldCase {
    fn scene(&self, _end_time: f64) -> Scene {
        self.scene()
    }

    /// The inflow speed U.
    fn flow_speed(&self) -> f64 {
        self.speed
    }

    /// The fronts' angles and the jet front over R.
    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(Series::new(move |sim: &Simulation| {
            let m = measure(self, sim);
            [m.front_right, m.front_left, m.jet_front / self.radius]
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A k × k block of wet cells has a boundary of 4k edges wherever it lies, the grid's
    /// edge counting as dry; a hole inside it adds its own four.
    #[test]
    fn the_wet_boundary_counts_the_edges_to_dry_cells() {
        let side = 6;
        for (i0, j0) in [(0, 0), (1, 2), (3, 3)] {
            let mut wet = vec![false; side * side];
            for j in j0..j0 + 3 {
                for i in i0..i0 + 3 {
                    wet[j * side + i] = true;
                }
            }
            assert_eq!(boundary_edges(&wet, side), 12, "at ({i0}, {j0})");
            wet[(j0 + 1) * side + i0 + 1] = false;
            assert_eq!(boundary_edges(&wet, side), 16, "hole at ({i0}, {j0})");
        }
    }

    /// At the paper's resolution the particles that have entered by the end of a run are the
    /// paper's 14 314 within 1 %: w/dx columns, each passing a particle every dx/U, the first
    /// after dx/(2U).
    #[test]
    fn the_paper_resolution_has_the_papers_particle_count() {
        let case = MouldCase::paper(PAPER_RESOLUTION);
        let sim = case.build();
        let inlets = sim.inlets().expect("the mould has an inlet");
        let columns = inlets.columns.len() as f64;
        assert_eq!(columns, PAPER_RESOLUTION);
        let n = columns * (case.speed * END_TIME / case.dx() + 0.5).floor();
        assert!((n / 14314.0 - 1.0).abs() < 0.01, "{n} particles");
        // no fluid at t = 0, and no wall node where the inlet particles pass
        assert_eq!(sim.fluid_end(), 0);
        let depth = (sim.n_buffer() as f64 / columns + 1.0) * case.dx();
        let gate = inlets.gates[0];
        assert!(sim.pos[sim.n_fluid..]
            .iter()
            .all(|p| !gate.in_buffer(p, depth)));
    }

    /// The example scene file is the case at the paper's resolution but for c₀: the same
    /// particles (to the round-off of the angles written in degrees) and parameters.
    #[test]
    fn the_scene_file_is_the_case() {
        let file =
            galsph::scene::Scene::from_toml(include_str!("../../../scenes/mould_filling.toml"))
                .unwrap()
                .build()
                .unwrap();
        let case = MouldCase::paper(PAPER_RESOLUTION).build();
        assert_eq!(file.pos.len(), case.pos.len());
        assert_eq!(file.n_fluid, case.n_fluid);
        let worst = file
            .pos
            .iter()
            .zip(&case.pos)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "positions differ by {worst:e} m");
        assert_eq!(file.vel, case.vel);
        assert_eq!(file.mass, case.mass);
        assert_eq!(file.params.material, case.params.material);
        assert_eq!(file.params.gravity, case.params.gravity);
        assert_eq!(
            format!("{:?}", file.params.variant),
            format!("{:?}", case.params.variant)
        );
        assert_eq!(file.params.h, case.params.h);
    }
}
