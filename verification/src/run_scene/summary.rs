//! What `galsph run` writes and says at the end: `summary.json`, the counts of the
//! safeguards that acted, the passes' shares of the time and the throughput.

use super::Timing;
use galsph::scene::Scene;
use galsph::simulation::Simulation;
use std::path::Path;

/// The run's `summary.json`: the scene, how it ended, the variant and stabilisers, the counts,
/// the wall times and the final diagnostics.
pub(super) fn summary(
    scene: &Scene,
    scene_path: &str,
    sim: &Simulation,
    message: Option<&str>,
    timing: Timing,
    frames: usize,
) -> serde_json::Value {
    let status = if message.is_none() {
        "completed"
    } else {
        "failed"
    };
    let stabilisers = scene.method.stabilisers();
    serde_json::json!({
        "scene": scene_path,
        "name": scene.name,
        "status": status,
        "error": message,
        "variant": scene.variant(),
        "stabilisers": {
            "scheme": scene.method.scheme,
            "artificial_viscosity": stabilisers.alpha(),
            "bulk_viscosity": stabilisers.bulk(),
            "hourglass": stabilisers.beta(),
            "shifting": stabilisers.shift(),
            "density_diffusion": stabilisers.delta(),
            "density_diffusion_form": scene.method.density_diffusion_form,
            "negative_pressure": stabilisers.negative_pressure,
        },
        "dx_m": sim.params.dx,
        "h_m": sim.params.h,
        "fluid_particles": sim.n_fluid,
        "wall_particles": sim.n_walls(),
        "steps": sim.steps,
        "neighbour_rebuilds": sim.counts.rebuilds,
        "shepard_fallback_rows": sim.counts.fallback_rows,
        "wall_corrections": sim.counts.wall_corrections,
        "cg_iterations": sim.counts.cg_iterations,
        // the safeguards switched on, and every count of the step (what each safeguard did,
        // the wall penetrations counted before any correction)
        "safeguards": scene.safeguards.active(),
        "counts": sim.counters(),
        "wall_time_s": timing.wall,
        "output_time_s": timing.output,
        // wall time per pass of the step (s), in step order
        "pass_seconds": sim.pass_times().iter().map(|(k, s)| (k.to_string(), serde_json::json!(s))).collect::<serde_json::Map<_, _>>(),
        // the stepping alone: wall time less the time spent writing frames
        "particle_steps_per_second": particle_steps_per_second(sim, timing),
        "frames": frames,
        "final": sim.diagnostics(),
    })
}

/// Particle-steps per second of the stepping alone (wall time less the frames' writing).
fn particle_steps_per_second(sim: &Simulation, timing: Timing) -> f64 {
    let stepping = (timing.wall - timing.output).max(1e-9);
    sim.pos.len() as f64 * sim.steps as f64 / stepping
}

/// The run's last lines: what the safeguards did (so that a run that leaned on them says so)
/// and where the time went.
pub(super) fn print_closing_lines(sim: &Simulation) {
    let k = sim.counters();
    let acted: Vec<String> = [
        ("behind a wall before correction", k.penetrations),
        ("wall clearance moves", k.wall_corrections),
        ("Shepard fallback rows", k.fallback_rows),
        ("wall tension clamps", k.wall_tension_clamps),
        ("wall nodes without fluid", k.empty_wall_nodes),
        ("weightless dummies", k.weightless_dummies),
        ("reference-pressure clamps", k.reference_pressure_clamps),
        ("splash tension releases", k.splash_releases),
        ("capped shifts", k.shift_capped),
    ]
    .iter()
    .filter(|(_, n)| *n > 0)
    .map(|(what, n)| format!("{what} {n}"))
    .collect();
    if !acted.is_empty() {
        eprintln!("galsph: counts (node × step): {}", acted.join(", "));
    }
    eprintln!("galsph: {}", pass_shares(sim.pass_times()));
}

/// The run's last line when it completed.
pub(super) fn print_done(sim: &Simulation, timing: Timing, out: &Path) {
    eprintln!(
        "galsph: done, {} steps in {:.1} s ({:.2e} particle-steps/s, {:.1} s of it writing frames); wrote {}",
        sim.steps,
        timing.wall,
        particle_steps_per_second(sim, timing),
        timing.output,
        out.display()
    );
}

/// The passes that took the most of the stepping's time, as shares ("shift 17 %, …"), for the
/// run's last lines; all of them are in the summary's `pass_seconds`.
fn pass_shares(times: &galsph::simulation::pass_times::PassTimes) -> String {
    let total = times.total().max(f64::MIN_POSITIVE);
    let mut passes: Vec<_> = times.iter().collect();
    passes.sort_by(|a, b| b.1.total_cmp(&a.1));
    let top: Vec<String> = passes
        .iter()
        .take(5)
        .map(|(name, s)| format!("{name} {:.0} %", 100.0 * s / total))
        .collect();
    format!(
        "time in the step's passes: {} (all in summary.json)",
        top.join(", ")
    )
}

pub(super) fn variant_line(scene: &Scene) -> String {
    let v = scene.variant();
    let m = &scene.method;
    let mut line = format!(
        "{} / {} ({}) / {} walls",
        v.kernel.name(),
        v.approximation.name(),
        v.weighting.name(),
        galsph::scene::scene_name(&v.walls)
    );
    // the scheme, and the stabilisers the paper does not use that the run has
    line += &format!(" / {} scheme", m.scheme.name());
    let s = m.stabilisers();
    if let Some(x) = s.artificial_viscosity {
        line += &format!(" / artificial viscosity α = {}", x.alpha);
    }
    if let Some(x) = s.bulk_viscosity {
        line += &format!(" / bulk viscosity b = {}", x.b);
    }
    if let Some(x) = s.hourglass {
        line += &format!(" / hourglass control β = {}", x.beta);
    }
    if let Some(x) = s.shifting {
        line += &format!(" / particle shifting A = {}", x.a);
        if x.region != galsph::method::DEFAULT_SHIFTING_REGION {
            line += &format!(" (surface region {} dx)", x.region);
        }
    }
    if let Some(x) = s.density_diffusion {
        line += &format!(" / density diffusion δ = {}", x.delta);
        if x.form == galsph::physics::DensityDiffusionForm::Hydrostatic {
            line += " (hydrostatic form)";
        }
    }
    if s.negative_pressure == galsph::physics::NegativePressure::Clip {
        line += " / tension clipped";
    }
    if m.wall_velocities == galsph::walls::WallVelocities::StepStart {
        line += " / wall velocities of the step's start (a step behind)";
    }
    if m.wall_pressure == galsph::walls::WallPressure::Centripetal {
        line += " / wall pressure with the fluid's centripetal acceleration";
    }
    line
}
