//! Sweeps as job lists: `galsph compare` and `galsph report` as a **plan** of independent tasks,
//! each run on its own (`galsph task DIR N`, by Slurm, GNU parallel or `xargs -P`) into a record
//! on disk, then **collected** into the same report as the in-process command writes. The
//! in-process commands take the same path: plan, run every task, collect
//! ([`run_in_process`]), with each record passed through its JSON form on the way, so that a
//! collected report and an in-process one are made from the same bits.
//!
//! A plan directory holds
//! - `plan.json`: the job, every task (its scene and variant for a run of `compare`, its study
//!   for `report`) with an estimated cost, and the plan's hash;
//! - `tasks.txt`: one command line per task, the costliest first;
//! - `slurm.sbatch`: a job array over the tasks ([`sbatch`]);
//! - `records/N.json`: task N's record, written atomically (a temporary name, then a rename),
//!   with the plan's hash; a study task's report folder beside it in `records/N/`.
//!
//! The hash covers the job, the tasks and the identity of the `galsph` build (a hash of its
//! executable): a record of another plan, or of another build, is never taken for this one's.

pub mod collect;
pub mod floats;
pub mod plan;
pub mod sbatch;
pub mod task;

use crate::compare::plan::Plan as ComparePlan;
use crate::report::Level;
use crate::trial::Trial;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

pub use collect::{collect_from_disk, run_in_process, Collected};
pub use plan::{plan_compare, plan_report, write_plan_dir};
pub use sbatch::PlanOptions;
pub use task::run_task_on_disk;

/// Particle-steps a second on one core that the time limits assume: about half of what the
/// recommended scheme ran at on one thread of this project's machine (3.98e5 on the elliptical
/// drop, `reports/performance/peers.md`), since a quadratic MLS or a mass-matrix variant costs
/// more a step and Δt shrinks below CFL h / c₀ once the fluid moves.
pub const PARTICLE_STEPS_PER_CORE_SECOND: f64 = 2e5;

/// The version of the plan directory's layout.
pub const FORMAT: u32 = 1;

/// What a plan runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "job", rename_all = "snake_case")]
pub enum Job {
    /// `galsph compare`: its plan, as the command line made it.
    Compare {
        plan: ComparePlan,
        /// The command line, as the report quotes it.
        command: String,
    },
    /// `galsph report`: its studies at one level.
    Report { level: Level, studies: Vec<String> },
}

/// One task: one run of a comparison, or one study of a report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// Its index in the plan (the Slurm array index).
    pub index: usize,
    /// One line for a person ("MLS W_V · cubic spline, dx = 0.1 m, c₀ × 1").
    pub label: String,
    pub work: Work,
    /// What the task is estimated to cost (not part of the hash: it does not change a result).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost: Option<Cost>,
}

/// What a task does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Work {
    /// One trial of a comparison: variant `variant` of the plan at `resolution`, its c₀ times
    /// `c0_multiple`.
    Run {
        variant: usize,
        resolution: f64,
        c0_multiple: f64,
        /// The task whose run must complete for this one to count (a c₀ multiple needs the
        /// run at c₀): when its record says it failed, this one is not run.
        #[serde(skip_serializing_if = "Option::is_none")]
        needs: Option<usize>,
        /// The run's scene, as `galsph run` would read it (the task checks that it builds the
        /// same one).
        scene: Box<galsph::scene::Scene>,
        /// The case's error measures, by name.
        measures: Vec<String>,
    },
    /// One study of a report, whole.
    Study { name: String },
}

/// A task's estimated cost.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Fluid particles: at t = 0, plus half of what the inlets bring in by the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub particles: Option<f64>,
    /// Particle-steps: particles × end time / (CFL h / c₀).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub particle_steps: Option<f64>,
    /// Seconds on one core: particle-steps at [`PARTICLE_STEPS_PER_CORE_SECOND`], or a
    /// study's wall time from its last report at the same level times the threads it had.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub core_seconds: Option<f64>,
}

/// A plan on disk: `plan.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanFile {
    pub format: u32,
    /// The galsph version that made it.
    pub galsph: String,
    /// A hash of the executable that made it ([`build_id`]).
    pub build: String,
    /// The hash of `format`, `galsph`, `build`, `job` and every task's `work` ([`PlanFile::digest`]).
    pub hash: String,
    pub job: Job,
    pub tasks: Vec<Task>,
    /// Worker threads per task of `tasks.txt` and `slurm.sbatch`.
    pub threads_per_task: usize,
}

impl PlanFile {
    /// A plan of `job` with `tasks`, hashed.
    pub fn new(job: Job, tasks: Vec<Task>, threads_per_task: usize) -> Result<Self, String> {
        let mut plan = Self {
            format: FORMAT,
            galsph: env!("CARGO_PKG_VERSION").into(),
            build: build_id()?,
            hash: String::new(),
            job,
            tasks,
            threads_per_task,
        };
        plan.hash = plan.digest();
        Ok(plan)
    }

    /// The SHA-256 (hex) of the plan's canonical JSON without its costs and thread count.
    pub fn digest(&self) -> String {
        let works: Vec<&Work> = self.tasks.iter().map(|t| &t.work).collect();
        let canonical = serde_json::json!({
            "format": self.format,
            "galsph": self.galsph,
            "build": self.build,
            "job": self.job,
            "works": works,
        });
        hex(&Sha256::digest(canonical.to_string().as_bytes()))
    }

    /// Reads `DIR/plan.json` and checks it: its format, its hash, and that this executable is
    /// the build that made it.
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let plan: PlanFile = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a galsph plan: {e}", path.display()))?;
        if plan.format != FORMAT {
            return Err(format!(
                "{}: plan format {} (this galsph reads {FORMAT})",
                path.display(),
                plan.format
            ));
        }
        if plan.digest() != plan.hash {
            return Err(format!(
                "{}: its hash does not match its contents (edited by hand?)",
                path.display()
            ));
        }
        let build = build_id()?;
        if plan.build != build {
            return Err(format!(
                "{} was made by another galsph build ({}) than this one ({}): make the plan \
                 again with this build, or run the build that made it",
                path.display(),
                short(&plan.build),
                short(&build)
            ));
        }
        Ok(plan)
    }

    /// Task `n`, or why there is none.
    pub fn task(&self, n: usize) -> Result<&Task, String> {
        self.tasks.get(n).ok_or_else(|| {
            format!(
                "task {n} is not in the plan (it has tasks 0 to {})",
                self.tasks.len().saturating_sub(1)
            )
        })
    }
}

/// What one task produced, as `records/N.json` holds it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    /// The hash of the plan the task belongs to.
    pub plan_hash: String,
    pub task: usize,
    pub label: String,
    /// Worker threads of the run.
    pub threads: usize,
    /// Wall time of the task (s).
    pub wall_seconds: f64,
    /// When it finished (s since the Unix epoch): with the wall times, how long a whole sweep
    /// took from its first task's start to its last task's end.
    pub finished_unix_seconds: f64,
    pub outcome: Outcome,
}

/// A task's result.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Outcome {
    /// A run of a comparison.
    Run { trial: Trial },
    /// A study, whose report folder is beside the record (`records/N/`) or already in place.
    Study {
        name: String,
        /// Gates, and a line for each failing one.
        gates: usize,
        failing: Vec<String>,
    },
}

impl Record {
    /// The record as its file holds it, and read back: what a collection reads.
    pub fn through_json(&self) -> Result<Self, String> {
        let text = serde_json::to_string(self).expect("a record serialises");
        serde_json::from_str(&text).map_err(|e| format!("a record does not read back: {e}"))
    }
}

/// The plan's file in its directory.
pub const PLAN_FILE: &str = "plan.json";

/// `DIR/records/`.
pub fn records_dir(dir: &Path) -> PathBuf {
    dir.join("records")
}

/// `DIR/records/N.json`.
pub fn record_path(dir: &Path, n: usize) -> PathBuf {
    records_dir(dir).join(format!("{n}.json"))
}

/// `DIR/records/N/`: a study task's report folder.
pub fn artefacts_dir(dir: &Path, n: usize) -> PathBuf {
    records_dir(dir).join(n.to_string())
}

/// Reads `records/N.json`: None when it does not exist, an error when it is unreadable or
/// belongs to another plan.
pub fn read_record(dir: &Path, plan: &PlanFile, n: usize) -> Result<Option<Record>, String> {
    let path = record_path(dir, n);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let record: Record = serde_json::from_str(&text)
        .map_err(|e| format!("{}: not a task record: {e}", path.display()))?;
    if record.plan_hash != plan.hash || record.task != n {
        return Err(format!(
            "{} is a record of another plan (task {} of plan {}; this is task {n} of plan {})",
            path.display(),
            record.task,
            short(&record.plan_hash),
            short(&plan.hash)
        ));
    }
    Ok(Some(record))
}

/// The SHA-256 (hex) of the running executable: two builds with the same bits are one build.
pub fn build_id() -> Result<String, String> {
    static ID: std::sync::OnceLock<Result<String, String>> = std::sync::OnceLock::new();
    ID.get_or_init(|| {
        let exe =
            std::env::current_exe().map_err(|e| format!("cannot find this executable: {e}"))?;
        let bytes =
            std::fs::read(&exe).map_err(|e| format!("cannot read {}: {e}", exe.display()))?;
        Ok(hex(&Sha256::digest(&bytes)))
    })
    .clone()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The first 12 hex digits of a hash, for messages.
pub fn short(hash: &str) -> &str {
    &hash[..hash.len().min(12)]
}
