//! An experiment, not a gate: the kinetic-energy trend of the hydrostatic column (H/dx = 40,
//! dummy walls, cubic spline, unless the environment says otherwise) for one stabiliser
//! configuration, its means time-weighted over every step (the pressure error at outputs every
//! 0.05 s).
//!
//! ```sh
//! cargo run --release --example column_ke -- HOURGLASS SHIFTING DELTA [END_TIME]
//! CFL=0.1 APPROX=symmetric_sph KERNEL=wendland_c2 WALLS=particle cargo run --release --example column_ke -- 0.5 4 0.1 10
//! INIT=equilibrium cargo run --release --example column_ke -- 0.5 4 0.1 10
//! ```
//!
//! `INIT=equilibrium` starts from the weakly compressible equilibrium instead of eq. 17;
//! `LID=1` closes the tank at the fluid's top (no free surface; with
//! `safeguards.wall_mirrors_tension`, without which a full tank blows up).
//!
//! Prints the mean KE/(M g H) over each eighth of the run and the hydrostatic study's gate
//! figure, the mean over the last quarter over the mean over the third.

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::scene::{InitialDensity, MethodSection, WallSpec};
use galsph::walls::{Side, Slip, WallTreatment};
use galsph_verify::cases::hydrostatic::{kinetic_per_mass_over_gh, measure, ColumnCase};
use galsph_verify::cases::Stabilisation;
use galsph_verify::runner::{run_case, schedule, watch};
use galsph_verify::studies::hydrostatic::{kinetic_quarter_ratio, time_mean_kinetic};

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| {
            s.parse()
                .expect("numbers: HOURGLASS SHIFTING DELTA [END_TIME]")
        })
        .collect();
    let [hourglass, shifting, delta] = [0, 1, 2].map(|k| args.get(k).copied().unwrap_or(0.0));
    let end_time = args.get(3).copied().unwrap_or(10.0);
    let cfl: f64 = std::env::var("CFL").map_or(0.2, |v| v.parse().expect("CFL: a number"));
    let approximation = match std::env::var("APPROX").as_deref() {
        Ok("symmetric_sph") => ApproxKind::SymmetricSph,
        Ok("classic_sph") => ApproxKind::ClassicSph,
        Ok("mls_quadratic") => ApproxKind::MlsQuadratic,
        _ => ApproxKind::MlsLinear,
    };
    let case = ColumnCase {
        // the three keys read as a scene file reads them (0 = off), bulk viscosity as
        // recommended
        stabilisers: Stabilisation {
            stabilisers: MethodSection {
                hourglass: Some(hourglass),
                shifting: Some(shifting),
                density_diffusion: Some(delta),
                ..MethodSection::new(1.0)
            }
            .stabilisers(),
            ..Stabilisation::recommended()
        },
        ..ColumnCase::standard(
            40,
            approximation,
            match std::env::var("KERNEL").as_deref() {
                Ok("wendland_c2") => KernelKind::WendlandC2,
                _ => KernelKind::CubicSpline,
            },
            match std::env::var("WALLS").as_deref() {
                Ok("particle") => WallTreatment::Particle,
                _ => WallTreatment::Dummy,
            },
        )
    };
    let start = build(&case, cfl);
    let mut steps = vec![(start.time, kinetic_per_mass_over_gh(&case, &start))];
    let mut history = Vec::new();
    let (run, _) = run_case(
        || start,
        &schedule(end_time, (end_time / 0.05) as usize, None),
        &mut watch(
            |sim| history.push(measure(&case, sim, case.depth)),
            |sim| steps.push((sim.time, kinetic_per_mass_over_gh(&case, sim))),
        ),
    );
    let mean = |lo: f64, hi: f64| time_mean_kinetic(&steps, end_time, lo, hi);
    let eighths: Vec<String> = (0..8)
        .map(|k| format!("{:.2e}", mean(k as f64 / 8.0, (k + 1) as f64 / 8.0)))
        .collect();
    println!(
        "{} β {hourglass} A {shifting} δ {delta} CFL {cfl}: {} steps, {}; KE/(MgH) by eighths {}; \
         last quarter / third {:.3}; L2 p err at the end {:.4}",
        approximation.name(),
        run.steps,
        run.status(),
        eighths.join(" "),
        kinetic_quarter_ratio(&steps, end_time),
        history.last().map_or(f64::NAN, |m| m.l2_pressure),
    );
}

/// The column's simulation, with the scene changes the environment asks for (`INIT`, `LID`)
/// and the Courant number `cfl`.
fn build(case: &ColumnCase, cfl: f64) -> galsph::simulation::Simulation {
    let mut scene = case.scene();
    if std::env::var("INIT").as_deref() == Ok("equilibrium") {
        scene.fluids[0].initial_density = Some(InitialDensity::Equilibrium);
    }
    if std::env::var("LID").is_ok() {
        // a closed box: the tank with a lid at the fluid's top, so no free surface
        let (w, d) = (case.width, case.depth);
        scene.walls = vec![WallSpec::polyline(
            vec![[0.0, d], [0.0, 0.0], [w, 0.0], [w, d], [0.0, d]],
            Side::Left,
        )
        .with_slip(Slip::FreeSlip)];
        // with the default tension floor a full tank blows up (see the README)
        scene.safeguards.wall_mirrors_tension = true;
    }
    let mut sim = scene.build().expect("the column scene is valid");
    sim.params.cfl = cfl;
    sim
}
