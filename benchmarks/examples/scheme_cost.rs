//! What the recommended scheme's stabilisers cost against the paper's scheme, per step, in one
//! run on one machine: `cargo run --release -p galsph-bench --example scheme_cost [-- --out DIR]`
//! writes `DIR/scheme_cost.md` and `DIR/scheme_cost.json` (default `reports/performance`).
//!
//! Scenes, all with linear MLS W_V and the cubic spline, on all threads:
//! - the `step` bench's rotating drop (no walls, no gravity) at 10k and 100k particles;
//! - the dam break at a/dx = 80 (dummy walls, gravity), from its initial state.
//!
//! For each scene the two schemes are built side by side and timed in alternated windows (five
//! of each, after a warm-up step), so that the machine's drift between windows falls on both
//! alike; the medians are compared. The state is not reset between windows: over the windows'
//! few hundred steps neither scene changes much (the dam break's column has barely started to
//! fall).

use galsph::approx::ApproxKind;
use galsph::method::Scheme;
use galsph::simulation::pass_times::PassTimes;
use galsph::simulation::Simulation;
use galsph_bench::{dam_break, pool, rotating_drop_with, time_steps};
use galsph_verify::cases::Stabilisation;
use std::fmt::Write as _;

/// Timing windows per scheme.
const WINDOWS: usize = 5;

/// One scene's measurement.
#[derive(serde::Serialize)]
struct Row {
    scene: String,
    particles: usize,
    threads: usize,
    steps_per_window: u64,
    /// the windows' seconds per step, in the order they ran
    paper_windows: Vec<f64>,
    recommended_windows: Vec<f64>,
    paper_median: f64,
    recommended_median: f64,
    /// recommended over paper
    ratio: f64,
    /// the recommended scheme's seconds per step by pass, over its windows
    recommended_passes: Vec<(&'static str, f64)>,
}

fn median(xs: &[f64]) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn measure(scene: &str, mut paper: Simulation, mut rec: Simulation, steps: u64) -> Row {
    let p = pool(0);
    eprintln!("scheme_cost: {scene}");
    time_steps(&mut paper, &p, 1, "warm-up step, paper's scheme");
    time_steps(&mut rec, &p, 1, "warm-up step, recommended scheme");
    let before: PassTimes = rec.pass_times().clone();
    let (mut pw, mut rw) = (Vec::new(), Vec::new());
    for _ in 0..WINDOWS {
        pw.push(time_steps(&mut paper, &p, steps, "paper's scheme") / steps as f64);
        rw.push(time_steps(&mut rec, &p, steps, "recommended scheme") / steps as f64);
    }
    let total_steps = (WINDOWS as u64 * steps) as f64;
    let (pm, rm) = (median(&pw), median(&rw));
    Row {
        scene: scene.into(),
        particles: rec.pos.len(),
        threads: p.current_num_threads(),
        steps_per_window: steps,
        paper_windows: pw,
        recommended_windows: rw,
        paper_median: pm,
        recommended_median: rm,
        ratio: rm / pm,
        recommended_passes: rec
            .pass_times()
            .since(&before)
            .iter()
            .map(|(name, s)| (name, s / total_steps))
            .collect(),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|k| args.get(k + 1))
        .map_or("reports/performance".into(), std::path::PathBuf::from);
    let mut rows = Vec::new();
    for (n, steps) in [(10_000, 40), (100_000, 10)] {
        let drop = |scheme| rotating_drop_with(n, ApproxKind::MlsLinear, scheme);
        rows.push(measure(
            &format!("rotating drop, {n} particles"),
            drop(Scheme::Paper),
            drop(Scheme::Recommended),
            steps,
        ));
    }
    rows.push(measure(
        "dam break, a/dx = 80",
        dam_break(80, Stabilisation::paper()),
        dam_break(80, Stabilisation::recommended()),
        40,
    ));
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map_or("unknown".into(), |s| s.trim().to_string());
    let mut s = String::new();
    s += "# The recommended scheme's step against the paper's\n\n";
    let _ = writeln!(
        s,
        "Regenerate with `cargo run --release -p galsph-bench --example scheme_cost` (commit \
         `{commit}`). Linear MLS W_V, cubic spline, all threads; the two schemes built side by \
         side and timed in {WINDOWS} alternated windows each, medians. The recommended scheme \
         adds the hourglass control (β = 0.5), particle shifting (A = 4) and δ-SPH density \
         diffusion (δ = 0.1); #43's target is a ratio of at most 1.5 at 100k particles and on \
         the dam break.\n"
    );
    s += "| scene | particles | threads | steps a window | paper (ms/step) | recommended (ms/step) | ratio |\n|---|---|---|---|---|---|---|\n";
    for r in &rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.2} | {:.2} | {:.2} |",
            r.scene,
            r.particles,
            r.threads,
            r.steps_per_window,
            1e3 * r.paper_median,
            1e3 * r.recommended_median,
            r.ratio
        );
    }
    s += "\nThe recommended scheme's passes (ms a step, over its windows):\n\n| pass |";
    for r in &rows {
        let _ = write!(s, " {} |", r.scene);
    }
    s += "\n|---|";
    s += &"---|".repeat(rows.len());
    s += "\n";
    for (k, (name, _)) in rows[0].recommended_passes.iter().enumerate() {
        let _ = write!(s, "| {name} |");
        for r in &rows {
            let _ = write!(s, " {:.3} |", 1e3 * r.recommended_passes[k].1);
        }
        s += "\n";
    }
    s += "\nWith both the hourglass control and the density diffusion on, the diffusion's pair \
          sums are taken in the hourglass control's pair loop: its time is in the `hourglass` \
          row.\n";
    std::fs::create_dir_all(&out).expect("create the report folder");
    std::fs::write(out.join("scheme_cost.md"), s).expect("write scheme_cost.md");
    std::fs::write(
        out.join("scheme_cost.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "commit": commit, "rows": rows }))
            .unwrap(),
    )
    .expect("write scheme_cost.json");
    eprintln!(
        "scheme_cost: wrote {}",
        out.join("scheme_cost.md").display()
    );
}
