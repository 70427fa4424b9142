//! Sweeps as job lists, run on this machine the way Slurm would run them: a plan's tasks as
//! separate processes, in a shuffled order, two at a time, one of them killed mid-run and run
//! again; then collected, and the collection's metrics.json held against the in-process
//! command's. A broken collection (a missing record, a record of another plan) fails, and the
//! generated `slurm.sbatch` is linted.

use galsph_verify::batch::sbatch::{array_range, directives};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};

fn galsph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_galsph"))
}

/// Runs galsph with `args`: (exit status, stderr).
fn run(args: &[&str]) -> (i32, String) {
    let o = galsph().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("galsph-batch-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// `value` without what depends on when, where and how fast the runs ran: wall times and
/// what is taken from them (the Pareto front and the cheapest runs, by wall time), thread
/// counts, the command line and the collection's provenance.
fn without_run_environment(mut value: serde_json::Value) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(map) => {
                for key in [
                    "wall_seconds",
                    "threads",
                    "command",
                    "collected",
                    "front",
                    "cheapest",
                ] {
                    map.remove(key);
                }
                map.values_mut().for_each(strip);
            }
            serde_json::Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut value);
    value
}

fn spawn_task(plan: &Path, n: usize) -> Child {
    galsph()
        .args([
            "--threads",
            "1",
            "task",
            plan.to_str().unwrap(),
            &n.to_string(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait_ok(child: Child, n: usize) -> String {
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "task {n}: {err}");
    err
}

/// The consistent mass blows up in the drop, so its c₀ multiples depend on a failed run: the
/// plan has them as tasks, and the collection counts them as not run, as the in-process
/// command does, in whatever order the tasks ran.
const COMPARE: [&str; 6] = [
    "compare",
    "elliptical_drop",
    "--mass",
    "lumped,consistent",
    "--resolutions",
    "0.2,0.1",
];

#[test]
fn a_plan_run_as_separate_processes_collects_into_the_in_process_report() {
    let root = temp("compare");
    let (inproc, plan, collected) = (root.join("in"), root.join("plan"), root.join("out"));
    let with = |extra: &[&str]| -> Vec<String> {
        COMPARE.iter().chain(extra).map(|s| s.to_string()).collect()
    };

    let in_args = with(&["--out", inproc.to_str().unwrap()]);
    let mut a = vec!["--threads", "2"];
    a.extend(args(&in_args));
    let (code, err) = run(&a);
    assert_eq!(code, 0, "{err}");

    let plan_args = with(&[
        "--plan-only",
        "--out",
        plan.to_str().unwrap(),
        "--max-parallel",
        "2",
    ]);
    let (code, err) = run(&args(&plan_args));
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("sbatch "), "it says how to submit: {err}");

    // the plan: every run with its scene, variant, measures and cost
    let p = json(&plan.join("plan.json"));
    let tasks = p["tasks"].as_array().unwrap();
    // 2 variants × 2 resolutions, each with c₀ × 2 and × 4 at the finest
    assert_eq!(tasks.len(), 8);
    for t in tasks {
        assert!(t["work"]["scene"]["method"].is_object(), "{t}");
        assert_eq!(t["work"]["measures"][0], "b_moments");
        let cost = &t["cost"];
        assert!(cost["particles"].as_f64().unwrap() > 10.0, "{t}");
        assert!(cost["particle_steps"].as_f64().unwrap() > cost["particles"].as_f64().unwrap());
    }
    let lines = std::fs::read_to_string(plan.join("tasks.txt")).unwrap();
    // every task once, the costliest first
    let prefix = format!(" task '{}' ", plan.canonicalize().unwrap().display());
    let listed: Vec<usize> = lines
        .lines()
        .map(|line| {
            let (_, n) = line
                .rsplit_once(&prefix)
                .unwrap_or_else(|| panic!("{line}"));
            n.parse().unwrap()
        })
        .collect();
    let mut sorted = listed.clone();
    sorted.sort();
    assert_eq!(sorted, (0..8).collect::<Vec<_>>());
    let cost = |n: usize| tasks[n]["cost"]["core_seconds"].as_f64().unwrap();
    assert!(
        listed.windows(2).all(|w| cost(w[0]) >= cost(w[1])),
        "{listed:?}"
    );

    // the Slurm script: its #SBATCH lines parse, and the array is the plan's
    let script = std::fs::read_to_string(plan.join("slurm.sbatch")).unwrap();
    let d = directives(&script).unwrap();
    let get = |k: &str| d.iter().find(|(key, _)| key == k).map(|(_, v)| v.as_str());
    assert_eq!(array_range(get("array").unwrap()).unwrap(), (0, 7, Some(2)));
    assert_eq!(get("cpus-per-task"), Some("1"));
    let time = get("time").unwrap();
    assert!(time.len() == 8 && time.split(':').count() == 3, "{time}");
    assert!(get("output").unwrap().contains("/logs/%A_%a"));
    assert!(script.contains("task ") && script.contains("\"$SLURM_ARRAY_TASK_ID\""));

    // what a task killed between writing and renaming its record leaves: ignored, replaced
    let records = plan.join("records");
    std::fs::write(records.join("5.tmp-write"), "{ half a rec").unwrap();

    // one task killed mid-run leaves no record, or a whole one
    let killed = 3;
    let mut child = spawn_task(&plan, killed);
    std::thread::sleep(std::time::Duration::from_millis(150));
    let _ = child.kill();
    let _ = child.wait();
    let record = records.join(format!("{killed}.json"));
    if record.exists() {
        assert_eq!(json(&record)["task"], killed, "a whole record");
    }

    // the rest in a shuffled order, two at a time
    let mut order: Vec<usize> = (0..8).filter(|&n| n != killed).collect();
    order.shuffle(&mut rand_pcg::Pcg64::seed_from_u64(45));
    for pair in order.chunks(2) {
        let children: Vec<(usize, Child)> =
            pair.iter().map(|&n| (n, spawn_task(&plan, n))).collect();
        for (n, c) in children {
            wait_ok(c, n);
        }
    }
    let out = collected.to_str().unwrap();
    if !record.exists() {
        // collecting before the killed task is run again names it, and fails
        let (code, err) = run(&["compare", "--collect", plan.to_str().unwrap(), "--out", out]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(&format!("have no record: {killed} ")), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // the whole plan again, as a resubmitted array: what is done is skipped
    for n in 0..8 {
        let err = wait_ok(spawn_task(&plan, n), n);
        if n != killed {
            assert!(err.contains("skipped"), "task {n}: {err}");
        }
    }
    let (code, err) = run(&["compare", "--collect", plan.to_str().unwrap(), "--out", out]);
    assert_eq!(code, 0, "{err}");

    let a = json(&inproc.join("elliptical_drop/metrics.json"));
    let b = json(&collected.join("elliptical_drop/metrics.json"));
    assert!(b["comparison"]["collected"]["tasks"] == 8);
    let (a, b) = (without_run_environment(a), without_run_environment(b));
    // the same bytes, not only equal values
    let (text_a, text_b) = (a.to_string(), b.to_string());
    assert!(
        text_a == text_b,
        "the collected metrics differ from the in-process ones:\n{a:#}\n{b:#}"
    );
    let readme = std::fs::read_to_string(collected.join("elliptical_drop/README.md")).unwrap();
    assert!(
        readme.contains("Collected from the records of 8 tasks"),
        "{readme}"
    );

    // a broken collection fails, naming what is wrong: a missing record ...
    std::fs::remove_file(records.join("6.json")).unwrap();
    let (code, err) = run(&["compare", "--collect", plan.to_str().unwrap(), "--out", out]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("1 of 8 tasks have no record: 6 "), "{err}");
    // ... which --allow-missing leaves out, saying so
    let (code, err) = run(&[
        "compare",
        "--collect",
        plan.to_str().unwrap(),
        "--allow-missing",
        "--out",
        out,
    ]);
    assert_eq!(code, 0, "{err}");
    let readme = std::fs::read_to_string(collected.join("elliptical_drop/README.md")).unwrap();
    assert!(readme.contains("**Partial collection**"), "{readme}");
    assert!(readme.contains("tasks 6 have no record"), "{readme}");

    // ... and a record of another plan (other resolutions), which no flag lets through
    let other = root.join("other");
    let mut other_args = COMPARE.to_vec();
    other_args[5] = "0.2,0.15";
    other_args.extend(["--plan-only", "--out", other.to_str().unwrap()]);
    let (code, err) = run(&other_args);
    assert_eq!(code, 0, "{err}");
    wait_ok(spawn_task(&other, 6), 6);
    std::fs::copy(other.join("records/6.json"), records.join("6.json")).unwrap();
    for extra in [&[][..], &["--allow-missing"][..]] {
        let mut a = vec!["compare", "--collect", plan.to_str().unwrap(), "--out", out];
        a.extend(extra);
        let (code, err) = run(&a);
        assert_eq!(code, 1, "{err}");
        assert!(
            err.contains("records/6.json is a record of another plan"),
            "{err}"
        );
    }
    // and its task will not run over it
    let (code, err) = run(&["task", plan.to_str().unwrap(), "6"]);
    assert_eq!(code, 2, "{err}");
    // writing another plan into a folder with records is refused
    let mut again = other_args.clone();
    again[5] = "0.2,0.12";
    let n = again.len();
    again[n - 1] = plan.to_str().unwrap();
    let (code, err) = run(&again);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("holds the records of another plan"), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}

/// A report's plan has one task per study; collected, its folder is the in-process one's.
#[test]
fn a_report_plan_collects_into_the_in_process_study_folder() {
    let root = temp("report");
    let (inproc, plan, out) = (root.join("in"), root.join("plan"), root.join("out"));
    let study = "mls_consistency";
    let (code, err) = run(&[
        "report",
        study,
        "--quick",
        "--out",
        inproc.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run(&[
        "report",
        study,
        "--quick",
        "--plan-only",
        "--out",
        plan.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        json(&plan.join("plan.json"))["tasks"]
            .as_array()
            .unwrap()
            .len(),
        1
    );
    let (code, err) = run(&[
        "report",
        "--collect",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "nothing has run yet: {err}");
    wait_ok(spawn_task(&plan, 0), 0);
    let (code, err) = run(&[
        "report",
        "--collect",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let a = without_run_environment(json(&inproc.join(study).join("metrics.json")));
    let b = without_run_environment(json(&out.join(study).join("metrics.json")));
    let (text_a, text_b) = (a.to_string(), b.to_string());
    assert!(text_a == text_b, "{a:#}\n{b:#}");
    for f in std::fs::read_dir(inproc.join(study)).unwrap().flatten() {
        assert!(
            out.join(study).join(f.file_name()).is_file(),
            "{:?}",
            f.file_name()
        );
    }
    assert!(out.join("README.md").is_file(), "the index");
    // the plan belongs to a report: collecting it as a comparison is refused
    let (code, err) = run(&["compare", "--collect", plan.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("report's plan"), "{err}");
    // bad input: --plan-only without --out, a task out of range, a folder without a plan
    let (code, err) = run(&["report", study, "--plan-only"]);
    assert_eq!(
        (code, err.contains("--plan-only needs --out")),
        (2, true),
        "{err}"
    );
    let (code, err) = run(&["task", plan.to_str().unwrap(), "9"]);
    assert_eq!(
        (code, err.contains("task 9 is not in the plan")),
        (2, true),
        "{err}"
    );
    let (code, err) = run(&["task", root.to_str().unwrap(), "0"]);
    assert_eq!((code, err.contains("plan.json")), (2, true), "{err}");
    let _ = std::fs::remove_dir_all(&root);
}
