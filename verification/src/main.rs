//! The `galsph` command line: `galsph report [STUDY…]` regenerates the verification reports.

use clap::Parser;
use galsph_verify::cases::CaseKind;
use galsph_verify::cli::{CheckpointEvery, Cli, Command};
use galsph_verify::compare::plan::{default_variants, Axes, Plan};
use galsph_verify::compare::{load_peers, write::write_comparison};
use galsph_verify::report::{write_atomic, write_index, write_study, Level, WHOLE_RUN};
use galsph_verify::run_scene::{run_scene, Outcome, RunOptions};
use galsph_verify::studies::{find, StudyDef, STUDIES};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// A user-facing failure: one line on stderr and exit status 2.
fn fail(msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("galsph: error: {msg}");
    ExitCode::from(2)
}

/// `galsph compare`: the plan from the arguments, its runs, and its report.
fn compare(
    case: &str,
    axes: &Axes,
    (resolutions, measure): (Vec<f64>, Option<String>),
    (quick, full): (bool, bool),
    out: &Path,
    peers: &Path,
) -> ExitCode {
    let kind = match CaseKind::named(case) {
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
    let runs = plan.runs();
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
        eprintln!(
            "  [{:7.1} s] {k}/{runs} {line}",
            start.elapsed().as_secs_f64()
        );
    };
    let mut comparison = galsph_verify::compare::run(&plan, &progress);
    comparison.peers = peers;
    let command: Vec<String> = std::env::args().skip(1).collect();
    let command = format!("galsph {}", command.join(" "));
    match write_comparison(&out.join(kind.stem()), &comparison, &command) {
        Ok(path) => {
            eprintln!("galsph: wrote {}", path.display());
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
            compare(&case, &axes, choices, levels, &out, &peers)
        }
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
        } => report(&studies, Level::from_flags(quick, full), &out, strict),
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

/// `galsph report`: the chosen studies (all when none is named) at `level`, each written to
/// its folder under `out`, then the index.
fn report(studies: &[String], level: Level, out: &Path, strict: bool) -> ExitCode {
    let mut chosen = Vec::new();
    for name in studies {
        match find(name) {
            Some(s) => chosen.push(s),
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
        chosen = STUDIES.iter().collect();
    }
    if let Err(e) = std::fs::create_dir_all(out) {
        return fail(format!("cannot create {}: {e}", out.display()));
    }
    // The studies run side by side, their runs sharing one pool: a study's serial stretches
    // (the column's long run, a study's last and largest run) no longer leave a core idle.
    // Every run gives the same bits for any thread count, so this changes wall times only;
    // a study whose figures are wall times runs alone afterwards.
    let start = Instant::now();
    let (timed, shared): (Vec<&StudyDef>, Vec<&StudyDef>) =
        chosen.iter().copied().partition(|s| s.timed);
    let mut outcomes: Vec<Result<usize, String>> = std::thread::scope(|scope| {
        let handles: Vec<_> = shared
            .iter()
            .map(|study| scope.spawn(move || run_one(study, level, out, start)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err("a study panicked".into())))
            .collect()
    });
    outcomes.extend(timed.iter().map(|study| run_one(study, level, out, start)));
    let mut failed_gates = 0;
    for outcome in outcomes {
        match outcome {
            Ok(n) => failed_gates += n,
            Err(e) => return fail(e),
        }
    }
    let wall = start.elapsed().as_secs_f64();
    eprintln!("galsph: {} studies in {:.1} min", chosen.len(), wall / 60.0);
    if chosen.len() == STUDIES.len() {
        let run = serde_json::json!({
            "level": level,
            "wall_seconds": wall,
            "threads": rayon::current_num_threads(),
        });
        let path = out.join(WHOLE_RUN);
        if let Err(e) = write_atomic(&path, run.to_string().as_bytes()) {
            return fail(format!("cannot write {}: {e}", path.display()));
        }
    }
    if let Err(e) = write_index(out) {
        return fail(e);
    }
    eprintln!("galsph: wrote {}", out.join("README.md").display());
    if failed_gates > 0 {
        eprintln!("galsph: {failed_gates} gate(s) failed; see the reports");
        if strict {
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

/// Runs one study of `galsph report`, writes its folder under `out` as soon as it is done, and
/// returns how many of its gates failed.
fn run_one(study: &StudyDef, level: Level, out: &Path, start: Instant) -> Result<usize, String> {
    eprintln!("galsph: running {} ({level:?})", study.name);
    let progress = |line: &str| {
        eprintln!(
            "  [{:7.1} s] {} {line}",
            start.elapsed().as_secs_f64(),
            study.name
        )
    };
    let report = (study.run)(level, &progress);
    let dir = write_study(out, &report)?;
    let mut failed = 0;
    for g in &report.gates {
        let verdict = if g.pass { "pass" } else { "FAIL" };
        eprintln!(
            "  {verdict}  {}: {} = {:.3e} ({} {:.3e})",
            study.name, g.name, g.value, g.comparison, g.limit
        );
        failed += usize::from(!g.pass);
    }
    eprintln!(
        "galsph: wrote {} ({:.1} min)",
        dir.join("README.md").display(),
        report.wall_seconds / 60.0
    );
    Ok(failed)
}
