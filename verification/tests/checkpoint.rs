//! Runs that survive a kill: `galsph run --checkpoint-every N` is killed with a signal in the
//! middle of its run, `galsph run --resume DIR` continues it, and the folder ends bitwise as an
//! uninterrupted run leaves it (diagnostics.csv, the ParaView index, the last frame), for one
//! and two threads. A checkpoint of another scene or another version is refused with one line.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn galsph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_galsph"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("galsph-ckpt-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A viscous column sloshing against a wall with every stabiliser on: a few thousand steps of
/// a run that uses every kind of state a checkpoint must carry. At this coarse spacing
/// (10 × 15 particles) the scene needs the wall clearance constraint to run through (without it
/// the run blows up when the surge hits the far wall, at t ≈ 0.6 s; with particle walls a
/// splash leaves the domain at t ≈ 0.38 s), so it switches it on: the test is of the
/// checkpoint, not of the walls.
const SCENE: &str = r#"
gravity = [0.0, -9.81]
[run]
end_time = 3.0
output_interval = 0.05
[method]
dx = 0.04
walls = "dummy"
artificial_viscosity = 0.1
density_diffusion = 0.1
[material]
rho0 = 1000.0
c0 = 15.0
mu = 1.0e-3
[[fluid]]
shape = "rectangle"
min = [0.0, 0.0]
max = [0.4, 0.6]
[[wall]]
shape = "polyline"
points = [[0.0, 1.5], [0.0, 0.0], [1.2, 0.0], [1.2, 1.5]]
fluid = "left"
[safeguards]
wall_clearance = true
"#;

fn files(dir: &Path) -> (String, String, Vec<u8>) {
    let csv = std::fs::read_to_string(dir.join("diagnostics.csv")).unwrap();
    let pvd = std::fs::read_to_string(dir.join("particles.pvd")).unwrap();
    let last = pvd
        .lines()
        .filter_map(|l| l.split("file=\"").nth(1))
        .filter_map(|l| l.split('"').next())
        .next_back()
        .expect("frames in the index")
        .to_string();
    (csv, pvd, std::fs::read(dir.join(last)).unwrap())
}

fn run_killed_and_resumed(threads: usize) {
    let dir = temp_dir(&format!("t{threads}"));
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let t = threads.to_string();
    // the uninterrupted reference
    let reference = dir.join("reference");
    let status = galsph()
        .args(["--threads", &t, "run"])
        .arg(&scene)
        .arg("--out")
        .arg(&reference)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // the same run, killed once its second checkpoint is on disk
    let out = dir.join("killed");
    let mut child = galsph()
        .args(["--threads", &t, "run"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .args(["--checkpoint-every", "300"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = out.join("checkpoint.json");
    let start = Instant::now();
    let steps_in = |path: &Path| -> u64 {
        std::fs::read_to_string(path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["state"]["steps"].as_u64())
            .unwrap_or(0)
    };
    let rows_in_checkpoint = |path: &Path| -> u64 {
        std::fs::read_to_string(path)
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["diagnostics_rows"].as_u64())
            .unwrap_or(0)
    };
    let rows_in_csv = || -> u64 {
        std::fs::read_to_string(out.join("diagnostics.csv"))
            .map_or(0, |t| t.lines().count() as u64 - 1)
    };
    // past the second checkpoint, and with rows written after it, which the resume must drop
    while steps_in(&checkpoint) < 600 || rows_in_csv() <= rows_in_checkpoint(&checkpoint) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it could be killed"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint written"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL: no chance to tidy up
    child.wait().unwrap();
    let killed_at = steps_in(&checkpoint);
    let (rows, kept) = (rows_in_csv(), rows_in_checkpoint(&checkpoint));
    assert!(
        rows >= kept,
        "{rows} rows on disk, {kept} in the checkpoint"
    );
    let resumed = galsph()
        .args(["--threads", &t, "run", "--resume"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{stderr}");
    assert!(stderr.contains("resuming"), "{stderr}");
    let (a, b) = (files(&reference), files(&out));
    assert_eq!(
        a.0, b.0,
        "diagnostics.csv differs after a resume from step {killed_at}"
    );
    assert_eq!(a.1, b.1, "particles.pvd differs");
    assert!(a.2 == b.2, "the last frame differs");
    // a scene that is not the checkpoint's is refused, in one line, with exit status 2
    let other = dir.join("other.toml");
    std::fs::write(&other, SCENE.replace("mu = 1.0e-3", "mu = 2.0e-3")).unwrap();
    let refused = galsph()
        .args(["run", "--resume"])
        .arg(&out)
        .arg(&other)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    assert!(
        e.contains("another scene") && e.trim().lines().count() == 1,
        "{e}"
    );
    // and so is another version's checkpoint
    let text = std::fs::read_to_string(&checkpoint).unwrap();
    let version = format!("\"galsph_version\":\"{}\"", env!("CARGO_PKG_VERSION"));
    assert!(text.contains(&version));
    std::fs::write(
        &checkpoint,
        text.replace(&version, "\"galsph_version\":\"0.0.0\""),
    )
    .unwrap();
    let refused = galsph()
        .args(["run", "--resume"])
        .arg(&out)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{e}");
    assert!(
        e.contains("galsph 0.0.0") && e.trim().lines().count() == 1,
        "{e}"
    );
}

#[test]
fn a_killed_run_resumes_bitwise_on_one_thread() {
    run_killed_and_resumed(1);
}

#[test]
fn a_killed_run_resumes_bitwise_on_two_threads() {
    run_killed_and_resumed(2);
}
