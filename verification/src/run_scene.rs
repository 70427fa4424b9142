//! `galsph run SCENE.toml --out DIR`: builds the scene, runs it through the shared run loop and
//! writes frames, diagnostics and a summary as it goes.

use crate::output::frames_data;
use crate::output::{
    diagnostics_row, frame_csv, frame_vtu, pvd_index, write_text, DIAGNOSTICS_HEADER,
};
use galsph::run::{run, RunError, Snapshot};
use galsph::scene::Scene;
use galsph::simulation::Simulation;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How a run ended, for the exit status.
pub enum Outcome {
    /// Finished: exit 0.
    Done,
    /// The scene was refused before any step: exit 2.
    BadInput(String),
    /// A step or an output failed: exit 1.
    Failed(String),
}

/// Reads and validates a scene file: one-line errors naming the file, the key and the reason.
pub fn load_scene(path: &Path) -> Result<(Scene, Simulation), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read scene {}: {e}", path.display()))?;
    let scene = Scene::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let sim = scene
        .build()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((scene, sim))
}

struct Writer {
    out: PathBuf,
    csv: bool,
    frames: Vec<(f64, String)>,
    diagnostics: String,
}

impl Writer {
    fn frame(
        &mut self,
        sim: &Simulation,
        data: &crate::output::FrameData,
        name: &str,
        time: f64,
    ) -> Result<(), String> {
        let file = format!("{name}.vtu");
        let bytes = frame_vtu(sim, data, time)?;
        let path = self.out.join(&file);
        crate::report::write_atomic(&path, &bytes)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        if self.csv {
            write_text(&self.out.join(format!("{name}.csv")), &frame_csv(sim, data))?;
        }
        self.frames.push((time, file));
        write_text(&self.out.join("particles.pvd"), &pvd_index(&self.frames))
    }

    fn output(&mut self, sim: &Simulation) -> Result<(), String> {
        let name = format!("frame_{:05}", self.frames.len());
        self.frame(sim, &frames_data(sim), &name, sim.time)?;
        self.diagnostics += &diagnostics_row(&sim.diagnostics());
        self.diagnostics.push('\n');
        write_text(&self.out.join("diagnostics.csv"), &self.diagnostics)
    }
}

/// Runs the scene at `path`, writing into `out`.
pub fn run_scene(path: &Path, out: &Path, csv: bool) -> Outcome {
    let (scene, mut sim) = match load_scene(path) {
        Ok(s) => s,
        Err(e) => return Outcome::BadInput(e),
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        return Outcome::BadInput(format!("cannot create {}: {e}", out.display()));
    }
    let schedule = scene.schedule();
    let mut writer = Writer {
        out: out.to_path_buf(),
        csv,
        frames: Vec::new(),
        diagnostics: format!("{DIAGNOSTICS_HEADER}\n"),
    };
    eprintln!(
        "galsph: {} — {} fluid + {} wall particles, dx = {:.6e} m, h = {:.6e} m, {}",
        path.display(),
        sim.n_fluid,
        sim.n_walls(),
        sim.params.dx,
        sim.params.h,
        variant_line(&scene)
    );
    let start = Instant::now();
    let end = schedule.end_time;
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {percent:>3}% t = {msg} [{elapsed_precise} < {eta_precise}]",
            )
            .expect("progress template"),
        );
        bar
    });
    let mut last_line = Instant::now();
    let mut last_percent = 0u64;
    // time spent writing frames, kept apart so that the throughput measures the stepping alone
    let mut output_seconds = 0.0;
    let result = run(
        &mut sim,
        &schedule,
        true,
        |s| {
            let t = Instant::now();
            let written = writer.output(s);
            output_seconds += t.elapsed().as_secs_f64();
            written
        },
        |s| {
            let frac = (s.time / end).clamp(0.0, 1.0);
            if let Some(bar) = &bar {
                if s.steps % 10 == 0 {
                    bar.set_position((frac * 1000.0) as u64);
                    bar.set_message(format!("{:.4e} s, step {}", s.time, s.steps));
                }
            } else {
                let percent = (frac * 100.0) as u64;
                if percent >= last_percent + 10 || last_line.elapsed().as_secs() >= 30 {
                    eprintln!(
                        "galsph: t = {:.4e} s ({percent}%), step {}, dt = {:.3e} s, {:.0} s elapsed",
                        s.time,
                        s.steps,
                        s.dt_prev,
                        start.elapsed().as_secs_f64()
                    );
                    last_percent = percent - percent % 10;
                    last_line = Instant::now();
                }
            }
        },
    );
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    let wall = start.elapsed().as_secs_f64();
    let (status, message) = match &result {
        Ok(()) => ("completed", None),
        Err(RunError::Step { error, last_good }) => {
            if let Some(snap) = last_good {
                let _ = write_last_good(&mut writer, &sim, snap);
            }
            ("failed", Some(error.to_string()))
        }
        Err(RunError::Output(e)) => ("failed", Some(e.clone())),
    };
    let n = sim.pos.len() as f64;
    let stepping = (wall - output_seconds).max(1e-9);
    let summary = serde_json::json!({
        "scene": path.display().to_string(),
        "name": scene.name,
        "status": status,
        "error": message,
        "variant": scene.variant(),
        "stabilisers": {
            "artificial_viscosity": scene.method.artificial_viscosity,
            "density_diffusion": scene.method.density_diffusion,
            "negative_pressure": scene.method.negative_pressure,
        },
        "dx_m": sim.params.dx,
        "h_m": sim.params.h,
        "fluid_particles": sim.n_fluid,
        "wall_particles": sim.n_walls(),
        "steps": sim.steps,
        "neighbour_rebuilds": sim.rebuilds,
        "shepard_fallback_rows": sim.fallback_rows,
        "wall_corrections": sim.wall_corrections,
        "cg_iterations": sim.cg_iterations,
        // the safeguards switched on, and every count of the step (what each safeguard did,
        // the wall penetrations counted before any correction)
        "safeguards": scene.safeguards.active(),
        "counts": sim.counters(),
        "wall_time_s": wall,
        "output_time_s": output_seconds,
        // the stepping alone: wall time less the time spent writing frames
        "particle_steps_per_second": n * sim.steps as f64 / stepping,
        "frames": writer.frames.len(),
        "final": sim.diagnostics(),
    });
    let summary_text = serde_json::to_string_pretty(&summary).unwrap();
    if let Err(e) = write_text(&out.join("summary.json"), &summary_text) {
        return Outcome::Failed(e);
    }
    match message {
        None => {
            eprintln!(
                "galsph: done, {} steps in {wall:.1} s ({:.2e} particle-steps/s, {output_seconds:.1} s of it writing frames); wrote {}",
                sim.steps,
                n * sim.steps as f64 / stepping,
                out.display()
            );
            Outcome::Done
        }
        Some(m) => Outcome::Failed(format!(
            "run stopped: {m} (last good frame and summary.json in {})",
            out.display()
        )),
    }
}

fn write_last_good(writer: &mut Writer, sim: &Simulation, snap: &Snapshot) -> Result<(), String> {
    let data = crate::output::FrameData {
        pos: &snap.pos,
        vel: &snap.vel,
        rho: &snap.rho,
    };
    writer.frame(sim, &data, "last_good", snap.time)
}

fn variant_line(scene: &Scene) -> String {
    let v = scene.variant();
    let m = &scene.method;
    let mut line = format!(
        "{} / {} ({}) / {} walls",
        v.kernel.name(),
        v.approximation.name(),
        v.weighting.name(),
        galsph::scene::scene_name(&v.walls)
    );
    // the stabilisers the paper does not use, where the scene asks for them
    if m.artificial_viscosity > 0.0 {
        line += &format!(" / artificial viscosity α = {}", m.artificial_viscosity);
    }
    if m.density_diffusion > 0.0 {
        line += &format!(" / density diffusion δ = {}", m.density_diffusion);
    }
    if m.negative_pressure == galsph::physics::NegativePressure::Clip {
        line += " / tension clipped";
    }
    line
}
