//! Making a plan: the tasks of a comparison (one per run) and of a report (one per study), with
//! their estimated costs, and the plan directory that a scheduler is handed (`plan.json`,
//! `tasks.txt`, `slurm.sbatch`).

use super::sbatch::{self, task_command, PlanOptions};
use super::{Cost, Job, PlanFile, Task, Work, PARTICLE_STEPS_PER_CORE_SECOND, PLAN_FILE};
use crate::compare::plan::Plan as ComparePlan;
use crate::compare::{knobs, run_specs};
use crate::report::{write_atomic, Level, WHOLE_RUN};
use crate::studies::find;
use crate::trial;
use galsph::scene::Scene;
use std::path::{Path, PathBuf};

/// The plan of a comparison: one task per run, in [`run_specs`]'s order, each with its scene
/// and (when `costs`) its estimated cost, which builds the scene once.
pub fn plan_compare(
    plan: &ComparePlan,
    command: &str,
    costs: bool,
    threads_per_task: usize,
) -> Result<PlanFile, String> {
    let measures: Vec<String> = plan.case.measures().iter().map(|m| m.0.into()).collect();
    let tasks = run_specs(plan)
        .iter()
        .enumerate()
        .map(|(index, spec)| {
            let variant = &plan.variants[spec.variant];
            let scene = trial::scene(
                &plan.setting(spec.resolution),
                &variant.base,
                &knobs(plan, spec),
            );
            Task {
                index,
                label: format!(
                    "{}, {}, c₀ × {}",
                    variant.label(plan.case),
                    plan.resolution_label(spec.resolution),
                    spec.c0_multiple
                ),
                cost: costs.then(|| run_cost(&scene)),
                work: Work::Run {
                    variant: spec.variant,
                    resolution: spec.resolution,
                    c0_multiple: spec.c0_multiple,
                    needs: spec.needs,
                    scene: Box::new(scene),
                    measures: measures.clone(),
                },
            }
        })
        .collect();
    let job = Job::Compare {
        plan: plan.clone(),
        command: command.into(),
    };
    PlanFile::new(job, tasks, threads_per_task)
}

/// The estimated cost of a run of `scene`: its fluid particles at t = 0 plus half of what its
/// inlets bring in by the end, times the steps at Δt = CFL h / c₀. None for a scene that does
/// not build (its task will say why).
fn run_cost(scene: &Scene) -> Cost {
    let Ok(sim) = scene.build() else {
        return Cost {
            particles: None,
            particle_steps: None,
            core_seconds: None,
        };
    };
    let p = &sim.params;
    let end = scene.run.end_time;
    let c0 = (p.material.gamma * p.material.kappa / p.material.rho0).sqrt();
    let steps = end / (p.cfl * p.h / c0);
    let inflow: f64 = sim.inlets().map_or(0.0, |inlets| {
        inlets
            .gates
            .iter()
            .map(|g| {
                let open = (g.end.min(end) - g.start.max(0.0)).max(0.0);
                g.width() * g.velocity.dot(&g.normal()).abs() * open / (p.dx * p.dx)
            })
            .sum()
    });
    let particles = sim.n_fluid as f64 + 0.5 * inflow;
    Cost {
        particles: Some(particles),
        particle_steps: Some(particles * steps),
        core_seconds: Some(particles * steps / PARTICLE_STEPS_PER_CORE_SECOND),
    }
}

/// The plan of a report: one task per study of `studies` (every study when empty) at `level`.
/// A study's cost is its wall time in `reports/<study>/metrics.json` under `previous` when
/// that report is of the same level, times the threads that run had.
pub fn plan_report(
    studies: &[String],
    level: Level,
    previous: &Path,
    threads_per_task: usize,
) -> Result<PlanFile, String> {
    let threads = std::fs::read_to_string(previous.join(WHOLE_RUN))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["threads"].as_f64())
        .unwrap_or(2.0);
    let tasks = studies
        .iter()
        .enumerate()
        .map(|(index, name)| {
            let study = find(name).ok_or_else(|| format!("unknown study '{name}'"))?;
            let core_seconds = std::fs::read_to_string(previous.join(name).join("metrics.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                .filter(|m| m["level"] == serde_json::to_value(level).unwrap())
                .and_then(|m| m["wall_seconds"].as_f64())
                .map(|s| s * threads);
            Ok(Task {
                index,
                label: format!("study {} ({})", study.name, study.about),
                work: Work::Study {
                    name: study.name.into(),
                },
                cost: Some(Cost {
                    particles: None,
                    particle_steps: None,
                    core_seconds,
                }),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let job = Job::Report {
        level,
        studies: studies.to_vec(),
    };
    PlanFile::new(job, tasks, threads_per_task)
}

/// Writes the plan directory `dir`: `plan.json`, `tasks.txt`, `slurm.sbatch`, and the empty
/// `records/` and `logs/`. A directory that holds another plan's records is refused; the same
/// plan again keeps its records (an interrupted sweep goes on).
pub fn write_plan_dir(
    dir: &Path,
    plan: &PlanFile,
    options: &PlanOptions,
) -> Result<PathBuf, String> {
    if let Ok(text) = std::fs::read_to_string(dir.join(PLAN_FILE)) {
        let old: Option<PlanFile> = serde_json::from_str(&text).ok();
        let has_records = std::fs::read_dir(super::records_dir(dir))
            .map(|mut d| d.next().is_some())
            .unwrap_or(false);
        if old.is_none_or(|o| o.hash != plan.hash) && has_records {
            return Err(format!(
                "{} holds the records of another plan: give another --out, or remove its \
                 records/",
                dir.display()
            ));
        }
    }
    for d in [super::records_dir(dir), dir.join("logs")] {
        std::fs::create_dir_all(&d).map_err(|e| format!("cannot create {}: {e}", d.display()))?;
    }
    let dir = dir
        .canonicalize()
        .map_err(|e| format!("cannot resolve {}: {e}", dir.display()))?;
    let exe = std::env::current_exe()
        .and_then(|e| e.canonicalize())
        .map_err(|e| format!("cannot find this executable: {e}"))?;
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    write(
        PLAN_FILE,
        &serde_json::to_string_pretty(plan).expect("a plan serialises"),
    )?;
    // the costliest first (unknown costs before all), so that `xargs -P` or GNU parallel,
    // which start the lines in order, do not leave the longest task to run alone at the end
    let mut by_cost: Vec<&super::Task> = plan.tasks.iter().collect();
    let cost = |t: &super::Task| t.cost.as_ref().and_then(|c| c.core_seconds);
    by_cost.sort_by(|a, b| match (cost(a), cost(b)) {
        (Some(x), Some(y)) => y.total_cmp(&x),
        (None, Some(_)) => std::cmp::Ordering::Less,
        (Some(_), None) => std::cmp::Ordering::Greater,
        (None, None) => std::cmp::Ordering::Equal,
    });
    let mut lines = String::new();
    for t in by_cost {
        lines += &task_command(&exe, plan.threads_per_task, &dir, &t.index.to_string());
        lines += "\n";
    }
    write("tasks.txt", &lines)?;
    write("slurm.sbatch", &sbatch::script(plan, &dir, &exe, options))?;
    Ok(dir)
}
