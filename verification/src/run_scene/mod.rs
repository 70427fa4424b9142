//! `galsph run SCENE.toml --out DIR`: builds the scene, runs it through the shared run loop and
//! writes frames, diagnostics and a summary as it goes.

use crate::cli::CheckpointEvery;
use crate::output::frames_data;
use crate::output::{
    diagnostics_row, frame_csv, frame_vtu, pvd_index, write_text, DIAGNOSTICS_HEADER,
};
use crate::runner::{run_observed, Hooks, Start};
use galsph::run::{RunError, Snapshot};
use galsph::scene::Scene;
use galsph::simulation::{Checkpoint, Simulation};
use progress::ProgressLine;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod progress;
mod summary;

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
    let text = read_scene(path)?;
    scene_from_text(&text, &path.display().to_string())
}

fn read_scene(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("cannot read scene {}: {e}", path.display()))
}

fn scene_from_text(text: &str, name: &str) -> Result<(Scene, Simulation), String> {
    let scene = Scene::from_toml(text).map_err(|e| format!("{name}: {e}"))?;
    let sim = scene.build().map_err(|e| format!("{name}: {e}"))?;
    Ok((scene, sim))
}

/// What `galsph run` does besides running: CSV frames, checkpoints.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct RunOptions {
    pub csv: bool,
    pub checkpoint_every: Option<CheckpointEvery>,
}

/// The file `--checkpoint-every` writes into the output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.json";

/// A checkpoint of a `galsph run`: the simulation's state, the scene it was built from, where
/// the run loop and the writers were.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct RunCheckpoint {
    /// The galsph version that wrote it; another version's checkpoint is refused.
    galsph_version: String,
    /// The scene file and its text.
    scene_path: String,
    scene_text: String,
    options: RunOptions,
    /// The run loop's next output time and the next checkpoint time (bit patterns).
    next_output: u64,
    next_checkpoint: u64,
    /// Frames written so far (time bits, file name) and rows of diagnostics.csv.
    frames: Vec<(u64, String)>,
    diagnostics_rows: usize,
    state: Checkpoint,
}

/// Where a resumed run continues from.
struct ResumeFrom {
    next_output: f64,
    next_checkpoint: f64,
    frames: Vec<(f64, String)>,
    diagnostics: String,
}

struct Writer {
    out: PathBuf,
    csv: bool,
    frames: Vec<(f64, String)>,
    diagnostics: String,
    diagnostics_rows: usize,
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
        self.diagnostics_rows += 1;
        write_text(&self.out.join("diagnostics.csv"), &self.diagnostics)
    }
}

/// Continues the run whose checkpoint is in `dir` (`galsph run --resume DIR [SCENE]`), writing
/// into `dir`: the frames and diagnostics rows written after the checkpoint are replaced, so
/// the folder ends as an uninterrupted run would have left it.
/// The checkpoint's own options carry on; `--csv` and `--checkpoint-every` given with
/// `--resume` are added to them (a new interval in seconds counts from the checkpoint's time).
pub fn resume(dir: &Path, scene: Option<&Path>, options: &RunOptions) -> Outcome {
    match load_checkpoint(dir, scene) {
        Ok((parsed, c, sim, mut from)) => {
            let merged = RunOptions {
                csv: c.options.csv || options.csv,
                checkpoint_every: options.checkpoint_every.or(c.options.checkpoint_every),
            };
            if let Some(CheckpointEvery::Seconds(dt)) = options.checkpoint_every {
                from.next_checkpoint = sim.time + dt;
            }
            let text = (c.scene_text.as_str(), c.scene_path.as_str());
            execute(&parsed, text, sim, dir, &merged, Some(from))
        }
        Err(e) => Outcome::BadInput(e),
    }
}

fn load_checkpoint(
    dir: &Path,
    scene: Option<&Path>,
) -> Result<(Scene, RunCheckpoint, Simulation, ResumeFrom), String> {
    let file = dir.join(CHECKPOINT_FILE);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let c: RunCheckpoint = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a galsph checkpoint ({e})", file.display()))?;
    let version = env!("CARGO_PKG_VERSION");
    if c.galsph_version != version {
        return Err(format!(
            "{}: written by galsph {}, this is galsph {version}; rerun the scene",
            file.display(),
            c.galsph_version
        ));
    }
    if let Some(path) = scene {
        if read_scene(path)? != c.scene_text {
            return Err(format!(
                "{}: the checkpoint was written for another scene ({}), not {}",
                file.display(),
                c.scene_path,
                path.display()
            ));
        }
    }
    let (parsed, mut sim) = scene_from_text(&c.scene_text, &c.scene_path)?;
    sim.restore(&c.state)
        .map_err(|e| format!("{}: {e}", file.display()))?;
    let csv_path = dir.join("diagnostics.csv");
    let old = std::fs::read_to_string(&csv_path)
        .map_err(|e| format!("cannot read {}: {e}", csv_path.display()))?;
    let mut lines = old.lines();
    if lines.next() != Some(DIAGNOSTICS_HEADER) {
        return Err(format!(
            "{}: its header is not this galsph's diagnostics header (another version's \
             columns, or not galsph diagnostics); resume with the version that wrote it",
            csv_path.display()
        ));
    }
    let rows: Vec<&str> = lines.take(c.diagnostics_rows).collect();
    if rows.len() != c.diagnostics_rows {
        return Err(format!(
            "{}: holds {} rows, the checkpoint counts {}",
            csv_path.display(),
            rows.len(),
            c.diagnostics_rows
        ));
    }
    let mut diagnostics = format!("{DIAGNOSTICS_HEADER}\n");
    for r in rows {
        diagnostics += r;
        diagnostics.push('\n');
    }
    let from = ResumeFrom {
        next_output: f64::from_bits(c.next_output),
        next_checkpoint: f64::from_bits(c.next_checkpoint),
        frames: c
            .frames
            .iter()
            .map(|(t, f)| (f64::from_bits(*t), f.clone()))
            .collect(),
        diagnostics,
    };
    Ok((parsed, c, sim, from))
}

/// Runs the scene at `path`, writing into `out`.
pub fn run_scene(path: &Path, out: &Path, options: &RunOptions) -> Outcome {
    let text = match read_scene(path) {
        Ok(t) => t,
        Err(e) => return Outcome::BadInput(e),
    };
    let name = path.display().to_string();
    let (scene, sim) = match scene_from_text(&text, &name) {
        Ok(s) => s,
        Err(e) => return Outcome::BadInput(e),
    };
    if let Err(e) = std::fs::create_dir_all(out) {
        return Outcome::BadInput(format!("cannot create {}: {e}", out.display()));
    }
    execute(&scene, (&text, &name), sim, out, options, None)
}

/// The run itself, fresh or resumed: `source` is the scene's text and path, which a checkpoint
/// keeps.
fn execute(
    scene: &Scene,
    source: (&str, &str),
    mut sim: Simulation,
    out: &Path,
    options: &RunOptions,
    from: Option<ResumeFrom>,
) -> Outcome {
    let schedule = scene.schedule();
    let resume_at = from.as_ref().map(|f| f.next_output);
    let (mut next_checkpoint, writer) = writer_state(from, out, options);
    let writer = RefCell::new(writer);
    announce(scene, source.1, &sim, resume_at);
    let start = Instant::now();
    let mut progress = ProgressLine::new(schedule.end_time, start);
    // time spent writing frames, kept apart so that the throughput measures the stepping alone
    let mut output_seconds = 0.0;
    let checkpoint = |s: &Simulation, next_output: f64, next_checkpoint: f64| {
        let at = Resumable {
            next_output,
            next_checkpoint,
        };
        write_checkpoint(source, options, &writer.borrow(), s, at, out)
    };
    let start_at = Start {
        resume: resume_at,
        keep_last_good: true,
    };
    let mut observer = Hooks {
        output: |s: &Simulation| {
            let t = Instant::now();
            let written = writer.borrow_mut().output(s);
            output_seconds += t.elapsed().as_secs_f64();
            written
        },
        step: |s: &Simulation, next_output: f64| {
            progress.update(s);
            match options.checkpoint_every {
                Some(CheckpointEvery::Steps(n)) if s.steps.is_multiple_of(n) => {
                    checkpoint(s, next_output, next_checkpoint)?
                }
                Some(CheckpointEvery::Seconds(dt)) if s.time >= next_checkpoint => {
                    while next_checkpoint <= s.time {
                        next_checkpoint += dt;
                    }
                    checkpoint(s, next_output, next_checkpoint)?
                }
                _ => {}
            }
            Ok(())
        },
    };
    let result = run_observed(&mut sim, &schedule, start_at, &mut observer);
    progress.finish();
    let timing = Timing {
        wall: start.elapsed().as_secs_f64(),
        output: output_seconds,
    };
    let message = failure(&result, &mut writer.borrow_mut(), &sim);
    let frames = writer.borrow().frames.len();
    let summary = summary::summary(scene, source.1, &sim, message.as_deref(), timing, frames);
    let summary_text = serde_json::to_string_pretty(&summary).unwrap();
    if let Err(e) = write_text(&out.join("summary.json"), &summary_text) {
        return Outcome::Failed(e);
    }
    summary::print_closing_lines(&sim);
    match message {
        None => {
            summary::print_done(&sim, timing, out);
            Outcome::Done
        }
        Some(m) => Outcome::Failed(format!(
            "run stopped: {m} (last good frame and summary.json in {})",
            out.display()
        )),
    }
}

/// Why the run stopped (None when it completed), with the last good state written as a frame
/// when a step failed.
fn failure(
    result: &Result<(), RunError<String>>,
    writer: &mut Writer,
    sim: &Simulation,
) -> Option<String> {
    match result {
        Ok(()) => None,
        Err(RunError::Step { error, last_good }) => {
            if let Some(snap) = last_good {
                let _ = write_last_good(writer, sim, snap);
            }
            Some(error.to_string())
        }
        Err(RunError::Output(e)) => Some(e.clone()),
    }
}

/// The checkpoint's next times: where a resumed run's loop and checkpoints carry on.
#[derive(Clone, Copy)]
struct Resumable {
    next_output: f64,
    next_checkpoint: f64,
}

/// Wall time of a run and the part of it spent writing frames (s).
#[derive(Clone, Copy)]
struct Timing {
    wall: f64,
    output: f64,
}

/// The first checkpoint time and the writer, fresh or as the checkpoint left them.
fn writer_state(from: Option<ResumeFrom>, out: &Path, options: &RunOptions) -> (f64, Writer) {
    let (next_checkpoint, frames, diagnostics) = match from {
        Some(f) => (f.next_checkpoint, f.frames, f.diagnostics),
        None => {
            let first = match options.checkpoint_every {
                Some(CheckpointEvery::Seconds(t)) => t,
                _ => f64::INFINITY,
            };
            (first, Vec::new(), format!("{DIAGNOSTICS_HEADER}\n"))
        }
    };
    let diagnostics_rows = diagnostics.lines().count() - 1;
    let writer = Writer {
        out: out.to_path_buf(),
        csv: options.csv,
        frames,
        diagnostics,
        diagnostics_rows,
    };
    (next_checkpoint, writer)
}

/// The run's first lines: where it resumes, the particles, the spacing and the variant.
fn announce(scene: &Scene, scene_path: &str, sim: &Simulation, resume_at: Option<f64>) {
    let path = Path::new(scene_path);
    if let Some(next) = resume_at {
        eprintln!(
            "galsph: resuming {} at step {}, t = {:.6e} s (next output at {next:.6e} s)",
            path.display(),
            sim.steps,
            sim.time
        );
    }
    eprintln!(
        "galsph: {} — {} fluid + {} wall particles, dx = {:.6e} m, h = {:.6e} m, {}",
        path.display(),
        sim.n_fluid,
        sim.n_walls(),
        sim.params.dx,
        sim.params.h,
        summary::variant_line(scene)
    );
}

/// Writes the checkpoint of the run at `s` into `out` (atomically).
fn write_checkpoint(
    (scene_text, scene_path): (&str, &str),
    options: &RunOptions,
    w: &Writer,
    s: &Simulation,
    at: Resumable,
    out: &Path,
) -> Result<(), String> {
    let c = RunCheckpoint {
        galsph_version: env!("CARGO_PKG_VERSION").into(),
        scene_path: scene_path.into(),
        scene_text: scene_text.into(),
        options: *options,
        next_output: at.next_output.to_bits(),
        next_checkpoint: at.next_checkpoint.to_bits(),
        frames: w
            .frames
            .iter()
            .map(|(t, f)| (t.to_bits(), f.clone()))
            .collect(),
        diagnostics_rows: w.diagnostics_rows,
        state: s.checkpoint(),
    };
    let text = serde_json::to_string(&c).map_err(|e| format!("checkpoint: {e}"))?;
    write_text(&out.join(CHECKPOINT_FILE), &text)
}

fn write_last_good(writer: &mut Writer, sim: &Simulation, snap: &Snapshot) -> Result<(), String> {
    let data = crate::output::FrameData {
        pos: &snap.pos,
        vel: &snap.vel,
        rho: &snap.rho,
        mass: &snap.mass,
        fluid_end: snap.fluid_end,
        n_fluid: snap.n_fluid,
    };
    writer.frame(sim, &data, "last_good", snap.time)
}
