//! The `galsph` command line: `galsph report [STUDY…]` regenerates the verification reports.

use clap::Parser;
use galsph_verify::batch::collect::{comparison_from_records, install_studies, report_job};
use galsph_verify::batch::task::TaskDone;
use galsph_verify::batch::{self, Outcome as TaskOutcome, PlanFile, PlanOptions, Record};
use galsph_verify::cases::CaseKind;
use galsph_verify::cli::{CheckpointEvery, Cli, Command, SweepArgs};
use galsph_verify::compare::plan::{default_variants, Axes, Plan};
use galsph_verify::compare::{load_peers, write::write_comparison};
use galsph_verify::report::{fmt_num, write_atomic, write_index, Collected, Level, WHOLE_RUN};
use galsph_verify::run_scene::{run_scene, Outcome, RunOptions};
use galsph_verify::studies::{find, STUDIES};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// A user-facing failure: one line on stderr and exit status 2.
fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("galsph: error: {msg}");
    ExitCode::from(2)
}

/// The command line as the reports quote it.
fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("galsph {}", args.join(" "))
}

/// A line of progress with the time since `start`.
fn progress_line(start: Instant, line: &str) {
    eprintln!("  [{:7.1} s] {line}", start.elapsed().as_secs_f64());
}

/// `--out` where --plan-only needs it.
fn plan_dir(out: Option<&Path>) -> Result<&Path, String> {
    out.ok_or_else(|| "--plan-only needs --out DIR, the folder to write the plan into".into())
}

/// Writes `plan` into `dir` and says how to run it.
fn write_plan(plan: &PlanFile, dir: &Path, sweep: &SweepArgs, collect: &str) -> ExitCode {
    let options = PlanOptions {
        threads_per_task: sweep.cpus_per_task,
        max_parallel: sweep.max_parallel,
    };
    match batch::write_plan_dir(dir, plan, &options) {
        Ok(dir) => {
            let known: Vec<f64> = plan
                .tasks
                .iter()
                .filter_map(|t| t.cost.as_ref().and_then(|c| c.core_seconds))
                .collect();
            let core_hours = known.iter().sum::<f64>() / 3600.0;
            let cost = match plan.tasks.len() - known.len() {
                0 => format!("about {} core-hours", fmt_num(core_hours)),
                n if n == plan.tasks.len() => {
                    "their costs unknown: no report of this level to take them from".into()
                }
                n => format!(
                    "about {} core-hours for {} of them, {n} of unknown cost",
                    fmt_num(core_hours),
                    known.len()
                ),
            };
            eprintln!(
                "galsph: wrote the plan of {} tasks ({cost}) to {}\n  \
                 on Slurm:      sbatch {}/slurm.sbatch\n  \
                 on one machine: xargs -d '\\n' -n 1 -P 2 sh -c < {}/tasks.txt\n  \
                 then:          galsph {collect} --collect {}",
                plan.tasks.len(),
                dir.display(),
                dir.display(),
                dir.display(),
                dir.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

/// The records of the plan in `dir`, or the exit status: 2 for a folder that holds no
/// readable plan of this build, 1 for a broken collection (a missing record, a record of
/// another plan).
fn collect_records(
    dir: &Path,
    allow_missing: bool,
) -> Result<(PlanFile, Vec<Option<Record>>, Collected), ExitCode> {
    if let Err(e) = PlanFile::read(dir) {
        return Err(fail(e));
    }
    batch::collect_from_disk(dir, allow_missing).map_err(|e| {
        eprintln!("galsph: error: {e}");
        ExitCode::from(1)
    })
}

/// `galsph compare`: the plan from the arguments, then its plan written (`--plan-only`), or
/// its tasks run here and collected; or a plan's records collected (`--collect`).
fn compare(
    case: Option<&str>,
    axes: &Axes,
    (resolutions, measure): (Vec<f64>, Option<String>),
    (quick, full): (bool, bool),
    (out, peers): (Option<&Path>, &Path),
    sweep: &SweepArgs,
) -> ExitCode {
    let out_root = out.unwrap_or(Path::new("reports/compare"));
    if let Some(dir) = &sweep.collect {
        return compare_collect(case, dir, sweep.allow_missing, out_root, peers);
    }
    let kind = match CaseKind::named(case.unwrap_or_default()) {
        Ok(k) => k,
        Err(e) => return fail(e),
    };
    for &c in &axes.cfls {
        if !(c.is_finite() && c > 0.0) {
            return fail(format!("--cfl: {c} is not a positive number"));
        }
        if c > 1.0 {
            return fail(format!(
                "--cfl: {c} is above 1, the Courant number's bound (eq. 37)"
            ));
        }
    }
    let level = Level::from_flags(quick, full);
    let variants = if axes.is_empty() {
        default_variants(kind, full)
    } else {
        axes.combinations(kind)
    };
    let mut plan = Plan::new(kind, level, variants);
    if !resolutions.is_empty() {
        if let Some(bad) = resolutions.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            return fail(format!("--resolutions: {bad} is not a positive number"));
        }
        plan.resolutions = resolutions;
    }
    if let Some(name) = measure {
        if let Err(e) = plan.set_measure(&name) {
            return fail(e);
        }
    }
    let peers = match load_peers(peers, &plan) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let command = command_line();
    if sweep.plan_only {
        let dir = match plan_dir(out) {
            Ok(d) => d,
            Err(e) => return fail(e),
        };
        return match batch::plan_compare(&plan, &command, true, sweep.cpus_per_task) {
            Ok(p) => write_plan(&p, dir, sweep, "compare"),
            Err(e) => fail(e),
        };
    }
    let file = match batch::plan_compare(&plan, &command, false, rayon::current_num_threads()) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let runs = file.tasks.len();
    eprintln!(
        "galsph: comparing {} variants of the {} at {} resolutions ({runs} runs at most)",
        plan.variants.len(),
        kind.name(),
        plan.resolutions.len()
    );
    let start = Instant::now();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let progress = |line: &str| {
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress_line(start, &format!("{k}/{runs} {line}"));
    };
    let records = match batch::run_in_process(&file, out_root, &progress) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let records: Vec<Option<Record>> = records.into_iter().map(Some).collect();
    let mut comparison = match comparison_from_records(&file, &records, None) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    comparison.peers = peers;
    write_compare(&out_root.join(kind.stem()), &comparison, &command)
}

/// `galsph compare --collect DIR`.
fn compare_collect(
    case: Option<&str>,
    dir: &Path,
    allow_missing: bool,
    out_root: &Path,
    peers: &Path,
) -> ExitCode {
    let (plan, records, collected) = match collect_records(dir, allow_missing) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let batch::Job::Compare { plan: cp, command } = &plan.job else {
        return fail(format!(
            "{} holds a report's plan: collect it with `galsph report --collect`",
            dir.display()
        ));
    };
    if let Some(name) = case {
        if CaseKind::named(name) != Ok(cp.case) {
            return fail(format!(
                "{} holds a plan of the {}, not of '{name}'",
                dir.display(),
                cp.case.name()
            ));
        }
    }
    let mut comparison = match comparison_from_records(&plan, &records, Some(collected)) {
        Ok(c) => c,
        Err(e) => return fail(e),
    };
    comparison.peers = match load_peers(peers, cp) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    write_compare(&out_root.join(cp.case.stem()), &comparison, command)
}

fn write_compare(
    dir: &Path,
    comparison: &galsph_verify::compare::Comparison,
    command: &str,
) -> ExitCode {
    match write_comparison(dir, comparison, command) {
        Ok(path) => {
            eprintln!("galsph: wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

/// `galsph task DIR N`.
fn task(dir: &Path, n: usize) -> ExitCode {
    let start = Instant::now();
    let progress = |line: &str| progress_line(start, &format!("task {n}: {line}"));
    match batch::run_task_on_disk(dir, n, &progress) {
        Ok(TaskDone::Skipped(r)) => {
            eprintln!(
                "galsph: task {n} ({}): its record is there, skipped",
                r.label
            );
            ExitCode::SUCCESS
        }
        Ok(TaskDone::Ran(r)) => {
            eprintln!(
                "galsph: task {n} ({}) done in {:.1} s: {}",
                r.label,
                r.wall_seconds,
                match &r.outcome {
                    TaskOutcome::Run { trial } => trial.failure.clone().unwrap_or("ok".into()),
                    TaskOutcome::Study { gates, failing, .. } =>
                        format!("{} of {gates} gates fail", failing.len()),
                }
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if n == 0 {
            return fail("--threads must be at least 1");
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            return fail(format!("cannot start {n} threads: {e}"));
        }
    }
    match cli.command {
        Command::Run {
            scene,
            out,
            csv,
            checkpoint_every,
            resume,
        } => run(scene, &out, csv, checkpoint_every, resume),
        Command::Compare {
            case,
            approx,
            weighting,
            kernel,
            mass,
            walls,
            stabiliser,
            resolutions,
            measure,
            cfl,
            quick,
            full,
            out,
            peers,
            sweep,
        } => {
            let axes = Axes {
                approximations: approx,
                weightings: weighting,
                kernels: kernel,
                masses: mass,
                walls,
                stabilisers: stabiliser,
                cfls: cfl,
            };
            let levels = (quick, full);
            let choices = (resolutions, measure);
            let paths = (out.as_deref(), peers.as_path());
            compare(case.as_deref(), &axes, choices, levels, paths, &sweep)
        }
        Command::Task { dir, n } => task(&dir, n),
        Command::List => {
            for s in STUDIES {
                println!("{:<20} {}", s.name, s.about);
            }
            ExitCode::SUCCESS
        }
        Command::Report {
            studies,
            full,
            quick,
            out,
            strict,
            sweep,
        } => report(
            &studies,
            Level::from_flags(quick, full),
            out.as_deref(),
            strict,
            &sweep,
        ),
    }
}

/// `galsph run`: a scene fresh, or a run resumed from its checkpoint.
fn run(
    scene: Option<PathBuf>,
    out: &Path,
    csv: bool,
    checkpoint_every: Option<CheckpointEvery>,
    resume: Option<PathBuf>,
) -> ExitCode {
    let options = RunOptions {
        csv,
        checkpoint_every,
    };
    let outcome = match (resume, scene) {
        (Some(dir), scene) => galsph_verify::run_scene::resume(&dir, scene.as_deref(), &options),
        (None, Some(scene)) => run_scene(&scene, out, &options),
        (None, None) => return fail("give a scene file, or --resume DIR"),
    };
    match outcome {
        Outcome::Done => ExitCode::SUCCESS,
        Outcome::BadInput(e) => fail(e),
        Outcome::Failed(e) => {
            eprintln!("galsph: error: {e}");
            ExitCode::from(1)
        }
    }
}

/// `galsph report`: the chosen studies (all when none is named) at `level`: their plan
/// written (`--plan-only`), or run here, each written to its folder under `out` as soon as it
/// is done; or a plan's records collected into `out` (`--collect`). Then the index.
fn report(
    studies: &[String],
    level: Level,
    out: Option<&Path>,
    strict: bool,
    sweep: &SweepArgs,
) -> ExitCode {
    let reports = out.unwrap_or(Path::new("reports"));
    if let Some(dir) = &sweep.collect {
        return report_collect(dir, sweep.allow_missing, reports, strict);
    }
    let mut chosen = Vec::new();
    for name in studies {
        match find(name) {
            Some(s) => chosen.push(s.name.to_string()),
            None => {
                let known: Vec<&str> = STUDIES.iter().map(|s| s.name).collect();
                return fail(format!(
                    "unknown study '{name}' (known: {})",
                    known.join(", ")
                ));
            }
        }
    }
    if chosen.is_empty() {
        chosen = STUDIES.iter().map(|s| s.name.to_string()).collect();
    }
    if sweep.plan_only {
        let dir = match plan_dir(out) {
            Ok(d) => d,
            Err(e) => return fail(e),
        };
        // the costs are the wall times of the last report in the default folder
        let previous = Path::new("reports");
        return match batch::plan_report(&chosen, level, previous, sweep.cpus_per_task) {
            Ok(p) => write_plan(&p, dir, sweep, "report"),
            Err(e) => fail(e),
        };
    }
    if let Err(e) = std::fs::create_dir_all(reports) {
        return fail(format!("cannot create {}: {e}", reports.display()));
    }
    let plan = match batch::plan_report(&chosen, level, reports, rayon::current_num_threads()) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    // The studies run side by side, their runs sharing one pool: a study's serial stretches
    // (the column's long run, a study's last and largest run) no longer leave a core idle.
    // Every run gives the same bits for any thread count, so this changes wall times only;
    // a study whose figures are wall times runs alone afterwards.
    let start = Instant::now();
    for t in &plan.tasks {
        eprintln!("galsph: running {} ({level:?})", t.label);
    }
    let progress = |line: &str| progress_line(start, line);
    let records = match batch::run_in_process(&plan, reports, &progress) {
        Ok(r) => r,
        Err(e) => return fail(e),
    };
    let wall = start.elapsed().as_secs_f64();
    eprintln!("galsph: {} studies in {:.1} min", chosen.len(), wall / 60.0);
    let whole = (chosen.len() == STUDIES.len()).then(|| {
        serde_json::json!({
            "level": level,
            "wall_seconds": wall,
            "threads": rayon::current_num_threads(),
        })
    });
    finish_report(&records, reports, whole, strict)
}

/// `galsph report --collect DIR`.
fn report_collect(dir: &Path, allow_missing: bool, reports: &Path, strict: bool) -> ExitCode {
    let (plan, records, collected) = match collect_records(dir, allow_missing) {
        Ok(r) => r,
        Err(code) => return code,
    };
    let (level, studies) = match report_job(&plan) {
        Ok(j) => j,
        Err(e) => return fail(e),
    };
    if let Err(e) = install_studies(dir, &records, reports) {
        return fail(e);
    }
    let whole = (studies.len() == STUDIES.len() && collected.missing.is_empty())
        .then(|| serde_json::json!({ "level": level, "collected": collected }));
    let records: Vec<Record> = records.into_iter().flatten().collect();
    finish_report(&records, reports, whole, strict)
}

/// The gates of every study's record on stderr, `whole` (a run of every study) into
/// `report_run.json`, and the index.
fn finish_report(
    records: &[Record],
    reports: &Path,
    whole: Option<serde_json::Value>,
    strict: bool,
) -> ExitCode {
    let mut failed_gates = 0;
    for r in records {
        if let TaskOutcome::Study {
            name,
            gates,
            failing,
        } = &r.outcome
        {
            eprintln!(
                "galsph: {name}: {} of {gates} gates pass ({:.1} min)",
                gates - failing.len(),
                r.wall_seconds / 60.0
            );
            for f in failing {
                eprintln!("  FAIL  {name}: {f}");
            }
            failed_gates += failing.len();
        }
    }
    if let Some(run) = whole {
        let path = reports.join(WHOLE_RUN);
        if let Err(e) = write_atomic(&path, run.to_string().as_bytes()) {
            return fail(format!("cannot write {}: {e}", path.display()));
        }
    }
    if let Err(e) = write_index(reports) {
        return fail(e);
    }
    eprintln!("galsph: wrote {}", reports.join("README.md").display());
    if failed_gates > 0 {
        eprintln!("galsph: {failed_gates} gate(s) failed; see the reports");
        if strict {
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}
