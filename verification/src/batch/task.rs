//! Running one task of a plan: in memory ([`run_task`]), and `galsph task DIR N`
//! ([`run_task_on_disk`]), which skips a task whose record is there and writes its record
//! atomically, so that a task killed mid-run leaves none.

use super::{
    artefacts_dir, read_record, record_path, records_dir, Job, Outcome, PlanFile, Record, Work,
};
use crate::compare::{knobs, not_run, run_spec, RunSpec};
use crate::report::{failing_gates, write_atomic, write_study};
use crate::runner::Progress;
use crate::studies::find;
use crate::trial;
use std::path::Path;
use std::time::Instant;

/// Runs task `n` of `plan`. A study writes its report folder under `artefacts`; a run whose
/// `needed` run at c₀ did not complete is not run.
pub fn run_task(
    plan: &PlanFile,
    n: usize,
    artefacts: &Path,
    needed: Option<&Record>,
    progress: Progress,
) -> Result<Record, String> {
    let task = plan.task(n)?;
    let start = Instant::now();
    let outcome = match (&plan.job, &task.work) {
        (
            Job::Compare { plan: cp, .. },
            Work::Run {
                variant,
                resolution,
                c0_multiple,
                needs,
                scene,
                ..
            },
        ) => {
            let spec = RunSpec {
                variant: *variant,
                resolution: *resolution,
                c0_multiple: *c0_multiple,
                needs: *needs,
            };
            let line = cp
                .variants
                .get(spec.variant)
                .ok_or_else(|| format!("task {n}: the plan has no variant {}", spec.variant))?;
            let built = trial::scene(&cp.setting(spec.resolution), &line.base, &knobs(cp, &spec));
            if built != **scene {
                return Err(format!(
                    "task {n}: this build makes another scene than the plan's for {}",
                    task.label
                ));
            }
            let failed_before = needed.is_some_and(|r| match &r.outcome {
                Outcome::Run { trial } => !trial.completed(),
                Outcome::Study { .. } => false,
            });
            let trial = if failed_before {
                not_run()
            } else {
                run_spec(cp, &spec, progress)
            };
            Outcome::Run { trial }
        }
        (Job::Report { level, .. }, Work::Study { name }) => {
            let study = find(name).ok_or_else(|| format!("task {n}: unknown study '{name}'"))?;
            let study_progress = |line: &str| progress(&format!("{} {line}", study.name));
            let report = (study.run)(*level, &study_progress);
            let folder = write_study(artefacts, &report)?;
            study_progress(&format!(
                "wrote {} ({} of {} gates pass, {:.1} min)",
                folder.display(),
                report.gates.iter().filter(|g| g.pass).count(),
                report.gates.len(),
                report.wall_seconds / 60.0
            ));
            Outcome::Study {
                name: study.name.into(),
                gates: report.gates.len(),
                failing: failing_gates(&report.gates),
            }
        }
        _ => {
            return Err(format!(
                "task {n}: its work does not belong to the plan's job"
            ))
        }
    };
    Ok(Record {
        plan_hash: plan.hash.clone(),
        task: n,
        label: task.label.clone(),
        threads: rayon::current_num_threads(),
        wall_seconds: start.elapsed().as_secs_f64(),
        finished_unix_seconds: std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(f64::NAN, |d| d.as_secs_f64()),
        outcome,
    })
}

/// What `galsph task` did.
pub enum TaskDone {
    /// The record was there already, for this plan.
    Skipped(Record),
    Ran(Record),
}

/// `galsph task DIR N`: runs task `n` of the plan in `dir` unless its record is there, and
/// writes `records/N.json` (and a study's `records/N/`) atomically.
pub fn run_task_on_disk(dir: &Path, n: usize, progress: Progress) -> Result<TaskDone, String> {
    let plan = PlanFile::read(dir)?;
    let task = plan.task(n)?;
    let artefacts = artefacts_dir(dir, n);
    let is_study = matches!(task.work, Work::Study { .. });
    if let Some(record) = read_record(dir, &plan, n)? {
        if !is_study || artefacts.is_dir() {
            return Ok(TaskDone::Skipped(record));
        }
    }
    let needed = match &task.work {
        Work::Run { needs: Some(k), .. } => read_record(dir, &plan, *k)?,
        _ => None,
    };
    let io = |path: &Path, e: std::io::Error| format!("{}: {e}", path.display());
    std::fs::create_dir_all(records_dir(dir)).map_err(|e| io(&records_dir(dir), e))?;
    // a study writes into a partial folder, renamed into place once it is whole
    let partial = records_dir(dir).join(format!("{n}.partial"));
    if is_study {
        if partial.exists() {
            std::fs::remove_dir_all(&partial).map_err(|e| io(&partial, e))?;
        }
        std::fs::create_dir_all(&partial).map_err(|e| io(&partial, e))?;
    }
    let record = run_task(&plan, n, &partial, needed.as_ref(), progress)?;
    if is_study {
        if artefacts.exists() {
            std::fs::remove_dir_all(&artefacts).map_err(|e| io(&artefacts, e))?;
        }
        std::fs::rename(&partial, &artefacts).map_err(|e| io(&artefacts, e))?;
    }
    let path = record_path(dir, n);
    let text = serde_json::to_string_pretty(&record).expect("a record serialises");
    write_atomic(&path, text.as_bytes()).map_err(|e| io(&path, e))?;
    Ok(TaskDone::Ran(record))
}
