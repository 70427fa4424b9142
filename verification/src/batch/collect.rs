//! Collecting: the records of a plan's tasks into the report the in-process command writes, and
//! the in-process command itself as plan, every task, collect ([`run_in_process`]).

use super::task::run_task;
use super::{artefacts_dir, read_record, Job, Outcome, PlanFile, Record, Work};
use crate::compare::plan::Plan as ComparePlan;
use crate::compare::{assemble, run_specs, Comparison};
use crate::report::Level;
use crate::runner::Progress;
use crate::studies::find;
use crate::trial::Trial;
use std::path::Path;

pub use crate::report::Collected;

/// Runs every task of `plan` in this process and returns their records, each read back from
/// its JSON form as a collection from disk reads it. A comparison's runs go one after the
/// other, each on the whole thread pool (their wall times are what it compares); a report's
/// studies go side by side, sharing the pool, and those whose figures are wall times
/// ([`crate::studies::Study::TIMED`]) alone afterwards. A study writes its folder under
/// `out` as soon as it is done.
pub fn run_in_process(
    plan: &PlanFile,
    out: &Path,
    progress: Progress,
) -> Result<Vec<Record>, String> {
    match &plan.job {
        Job::Compare { .. } => {
            let mut records: Vec<Record> = Vec::with_capacity(plan.tasks.len());
            for task in &plan.tasks {
                let needed = match task.work {
                    Work::Run { needs: Some(k), .. } => records.get(k),
                    _ => None,
                };
                let record = run_task(plan, task.index, out, needed, progress)?;
                records.push(record.through_json()?);
            }
            Ok(records)
        }
        Job::Report { .. } => {
            let timed = |t: &&super::Task| match &t.work {
                Work::Study { name } => find(name).is_some_and(|s| s.timed),
                Work::Run { .. } => false,
            };
            let (alone, shared): (Vec<&super::Task>, Vec<&super::Task>) =
                plan.tasks.iter().partition(timed);
            let run = |t: &super::Task| {
                run_task(plan, t.index, out, None, progress).and_then(|r| r.through_json())
            };
            let mut records: Vec<Result<Record, String>> = std::thread::scope(|scope| {
                let handles: Vec<_> = shared.iter().map(|t| scope.spawn(move || run(t))).collect();
                handles
                    .into_iter()
                    .map(|h| h.join().unwrap_or_else(|_| Err("a study panicked".into())))
                    .collect()
            });
            records.extend(alone.iter().map(|t| run(t)));
            let mut records = records.into_iter().collect::<Result<Vec<_>, _>>()?;
            records.sort_by_key(|r| r.task);
            Ok(records)
        }
    }
}

/// The records of every task of the plan in `dir`, None where a task has none. Missing
/// records are an error naming them unless `allow_missing`; a record of another plan is one
/// always.
pub fn collect_from_disk(
    dir: &Path,
    allow_missing: bool,
) -> Result<(PlanFile, Vec<Option<Record>>, Collected), String> {
    let plan = PlanFile::read(dir)?;
    let mut records = Vec::with_capacity(plan.tasks.len());
    for task in &plan.tasks {
        let record = read_record(dir, &plan, task.index)?;
        let whole = match (&record, &task.work) {
            (Some(_), Work::Study { .. }) => artefacts_dir(dir, task.index).is_dir(),
            (r, _) => r.is_some(),
        };
        records.push(record.filter(|_| whole));
    }
    let missing: Vec<usize> = (0..records.len())
        .filter(|&n| records[n].is_none())
        .collect();
    if !missing.is_empty() && !allow_missing {
        let shown: Vec<String> = missing.iter().take(20).map(|n| n.to_string()).collect();
        return Err(format!(
            "{} of {} tasks have no record: {}{} (run them with `galsph task {} N`, or \
             collect without them with --allow-missing)",
            missing.len(),
            records.len(),
            shown.join(", "),
            if missing.len() > 20 { ", …" } else { "" },
            dir.display()
        ));
    }
    let done = records.iter().flatten();
    let collected = Collected {
        plan_dir: dir.display().to_string(),
        plan_hash: plan.hash.clone(),
        tasks: plan.tasks.len(),
        missing,
        longest_task_seconds: done.clone().map(|r| r.wall_seconds).fold(0.0, f64::max),
        task_seconds: done.clone().map(|r| r.wall_seconds).sum(),
        elapsed_seconds: done
            .clone()
            .map(|r| r.finished_unix_seconds)
            .fold(f64::NEG_INFINITY, f64::max)
            - done
                .map(|r| r.finished_unix_seconds - r.wall_seconds)
                .fold(f64::INFINITY, f64::min),
    };
    Ok((plan, records, collected))
}

/// The comparison `plan` (of `job`) makes from its tasks' `records` (a missing one is a run not
/// made, which says so).
pub fn comparison_from_records(
    plan: &PlanFile,
    records: &[Option<Record>],
    collected: Option<Collected>,
) -> Result<Comparison, String> {
    let Job::Compare { plan: cp, .. } = &plan.job else {
        return Err(
            "the plan is a report's, not a comparison's: use `galsph report --collect`".into(),
        );
    };
    let specs = run_specs(cp);
    check_tasks(cp, plan, specs.len())?;
    let mut trials = Vec::with_capacity(specs.len());
    for (n, record) in records.iter().enumerate() {
        trials.push(match record.as_ref().map(|r| &r.outcome) {
            Some(Outcome::Run { trial }) => trial.clone(),
            Some(Outcome::Study { .. }) => return Err(format!("task {n}'s record is a study's")),
            None => Trial {
                failure: Some(format!(
                    "not run: task {n} has no record (a partial collection)"
                )),
                error: f64::NAN,
                ..Trial::default()
            },
        });
    }
    let threads = records
        .iter()
        .flatten()
        .map(|r| r.threads)
        .max()
        .unwrap_or(0);
    let mut comparison = assemble(cp, &specs, trials, threads);
    comparison.collected = collected;
    Ok(comparison)
}

/// The plan's tasks are its comparison's runs, in order.
fn check_tasks(cp: &ComparePlan, plan: &PlanFile, runs: usize) -> Result<(), String> {
    let specs = run_specs(cp);
    let agree = plan.tasks.len() == runs
        && plan.tasks.iter().zip(&specs).all(|(t, s)| match &t.work {
            Work::Run {
                variant,
                resolution,
                c0_multiple,
                needs,
                ..
            } => {
                (*variant, *resolution, *c0_multiple, *needs)
                    == (s.variant, s.resolution, s.c0_multiple, s.needs)
            }
            Work::Study { .. } => false,
        });
    if agree {
        Ok(())
    } else {
        Err("the plan's tasks are not its comparison's runs (a plan of another build?)".into())
    }
}

/// The level and studies of a report's plan.
pub fn report_job(plan: &PlanFile) -> Result<(Level, &[String]), String> {
    match &plan.job {
        Job::Report { level, studies } => Ok((*level, studies)),
        Job::Compare { .. } => {
            Err("the plan is a comparison's, not a report's: use `galsph compare --collect`".into())
        }
    }
}

/// Copies each study's folder from the plan's records (`records/N/<study>/`) to `out/<study>/`,
/// removing the pictures there that the record does not have (as writing it in place would).
pub fn install_studies(dir: &Path, records: &[Option<Record>], out: &Path) -> Result<(), String> {
    for record in records.iter().flatten() {
        let Outcome::Study { name, .. } = &record.outcome else {
            continue;
        };
        let from = artefacts_dir(dir, record.task).join(name);
        let to = out.join(name);
        copy_folder(&from, &to)?;
    }
    Ok(())
}

fn copy_folder(from: &Path, to: &Path) -> Result<(), String> {
    let io = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    std::fs::create_dir_all(to).map_err(|e| io(to, e))?;
    let names = |d: &Path| -> Result<Vec<std::ffi::OsString>, String> {
        Ok(std::fs::read_dir(d)
            .map_err(|e| io(d, e))?
            .flatten()
            .filter(|e| e.path().is_file())
            .map(|e| e.file_name())
            .collect())
    };
    let theirs = names(from)?;
    for name in names(to)? {
        let path = to.join(&name);
        let image = matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("png" | "svg")
        );
        if image && !theirs.contains(&name) {
            std::fs::remove_file(&path).map_err(|e| io(&path, e))?;
        }
    }
    for name in theirs {
        let (a, b) = (from.join(&name), to.join(&name));
        std::fs::copy(&a, &b).map_err(|e| io(&b, e))?;
    }
    Ok(())
}
