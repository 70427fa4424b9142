//! The performance report: `cargo run --release -p galsph-bench --example performance`
//! writes `reports/performance/README.md` and `metrics.json`.
//!
//! On the machine it runs on, it measures
//! - the memory bandwidth (a STREAM-style triad over 3 × 128 MiB) and the arithmetic peak (packed
//!   multiply-adds in eight independent chains, as this build compiles them), one thread and
//!   all threads;
//! - the whole step of the `step` bench's rotating drop (the paper's scheme) for classic SPH in
//!   both forms, linear and quadratic MLS, at 10k, 100k and 1M particles, one thread and all
//!   threads: the median of three windows, its spread, each pass's share, the arrays' bytes per
//!   node and per pair;
//! - the recommended scheme's passes on the dam break (a/dx = 80), what each stabiliser costs;
//! - a roofline-style line: the bytes a step must move at the least and the floating-point
//!   operations of its pair loops (models, stated in the report) against the measured bandwidth
//!   and peak.
//!
//! Options: `--quick` (10k and 100k only, fewer steps), `--out DIR` (default reports/performance).

use galsph::approx::{ApproxKind, WeightingKind};
use galsph::simulation::memory::Memory;
use galsph::simulation::pass_times::PassTimes;
use galsph::simulation::Simulation;
use galsph::walls::WallTreatment;
use galsph_bench::{peak_rss_kib, pool, rotating_drop, thread_counts, time_steps};
use galsph_verify::cases::dam_break::DamBreakCase;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;

const VARIANTS: [ApproxKind; 4] = [
    ApproxKind::ClassicSph,
    ApproxKind::SymmetricSph,
    ApproxKind::MlsLinear,
    ApproxKind::MlsQuadratic,
];

/// One measured configuration of the step.
#[derive(serde::Serialize)]
struct StepRow {
    approximation: &'static str,
    particles: usize,
    threads: usize,
    steps_per_window: u64,
    /// median, min and max over the windows (s per step)
    seconds_per_step: [f64; 3],
    particle_steps_per_second: f64,
    memory: Memory,
    /// seconds per step in each pass, in step order
    passes: Vec<(&'static str, f64)>,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let out = args
        .iter()
        .position(|a| a == "--out")
        .and_then(|k| args.get(k + 1))
        .map_or("reports/performance".into(), std::path::PathBuf::from);
    let sizes: &[usize] = if quick {
        &[10_000, 100_000]
    } else {
        &[10_000, 100_000, 1_000_000]
    };
    let threads = thread_counts();
    eprintln!("performance: machine");
    let machine = Machine::measure(&threads);
    let mut rows = Vec::new();
    for approx in VARIANTS {
        for &n in sizes {
            let mut sim = rotating_drop(n, approx);
            for &t in &threads {
                eprintln!("performance: step {} {n} {t}t", approx.name());
                rows.push(measure(&mut sim, approx, n, t, quick));
            }
        }
    }
    eprintln!("performance: recommended scheme, dam break a/dx = 80");
    let dam = dam_break_passes(*threads.last().unwrap(), if quick { 20 } else { 100 });
    let text = report(&machine, &rows, &dam, sizes);
    std::fs::create_dir_all(&out).expect("create the report folder");
    std::fs::write(out.join("README.md"), text).expect("write README.md");
    let metrics = serde_json::json!({
        "machine": machine,
        "steps": rows,
        "dam_break_recommended": dam,
        "peak_rss_mib": peak_rss_kib() as f64 / 1024.0,
    });
    std::fs::write(
        out.join("metrics.json"),
        serde_json::to_string_pretty(&metrics).unwrap(),
    )
    .expect("write metrics.json");
    eprintln!("performance: wrote {}", out.display());
}

#[derive(serde::Serialize)]
struct Machine {
    cpu: String,
    logical_cores: usize,
    /// (threads, GB/s) of the triad, best of five
    triad_gb_per_s: Vec<(usize, f64)>,
    /// (threads, GFLOP/s) of the multiply-add chains, best of five
    peak_gflop_per_s: Vec<(usize, f64)>,
}

impl Machine {
    fn measure(threads: &[usize]) -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|m| m.trim().to_string())
            })
            .unwrap_or_else(|| "unknown".into());
        Machine {
            cpu,
            logical_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            triad_gb_per_s: threads.iter().map(|&t| (t, triad(t))).collect(),
            peak_gflop_per_s: threads.iter().map(|&t| (t, peak(t))).collect(),
        }
    }
}

/// a = b + s c over 2²⁴ doubles each, 24 bytes per element counted (STREAM's convention), in
/// GB/s: the best of five.
fn triad(threads: usize) -> f64 {
    let n = 1 << 24;
    let p = pool(threads);
    let (b, c) = (vec![1.0f64; n], vec![2.0f64; n]);
    let mut a = vec![0.0f64; n];
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        p.install(|| {
            a.par_chunks_mut(1 << 16)
                .zip(b.par_chunks(1 << 16))
                .zip(c.par_chunks(1 << 16))
                .for_each(|((a, b), c)| {
                    for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                        *a = b + 3.0 * c;
                    }
                })
        });
        best = best.min(start.elapsed().as_secs_f64());
    }
    std::hint::black_box(&a);
    24.0 * n as f64 / best / 1e9
}

/// Multiply-adds (a multiply and an add, 2 flops a lane) of packed f64x4 in eight independent
/// chains per thread, as this build compiles them (no target-cpu flag), in GFLOP/s: the best of
/// five.
fn peak(threads: usize) -> f64 {
    use wide::f64x4;
    let p = pool(threads);
    let iters = 20_000_000u64;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        let total: f64 = p.install(|| {
            (0..threads)
                .into_par_iter()
                .map(|t| {
                    let m = f64x4::splat(0.999_999_9);
                    let d = f64x4::splat(1e-9 * (t + 1) as f64);
                    let mut acc = [f64x4::splat(1.0); 8];
                    for _ in 0..iters / 8 {
                        for a in acc.iter_mut() {
                            *a = *a * m + d;
                        }
                    }
                    acc.iter().map(|a| a.reduce_add()).sum::<f64>()
                })
                .sum()
        });
        std::hint::black_box(total);
        best = best.min(start.elapsed().as_secs_f64());
    }
    let flops = threads as f64 * (iters / 8 * 8) as f64 * 4.0 * 2.0;
    flops / best / 1e9
}

/// Steps per timing window: 40 at 10k, 20 at 100k, 3 at 1M (enough at the smaller sizes for a
/// window to include the neighbour rebuilds in their usual proportion).
fn window(n: usize, quick: bool) -> u64 {
    let steps = (2e6 / n as f64).ceil() as u64;
    if quick {
        steps.clamp(1, 10)
    } else {
        steps.clamp(3, 40)
    }
}

fn measure(
    sim: &mut Simulation,
    approx: ApproxKind,
    n: usize,
    threads: usize,
    quick: bool,
) -> StepRow {
    let p = pool(threads);
    time_steps(sim, &p, 1, "warm-up step");
    let steps = window(n, quick);
    let mut windows: Vec<(f64, PassTimes, PassTimes)> = (0..3)
        .map(|_| {
            let before = sim.pass_times().clone();
            let wall = time_steps(sim, &p, steps, "bench step") / steps as f64;
            (wall, before, sim.pass_times().clone())
        })
        .collect();
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let spread = [windows[1].0, windows[0].0, windows[2].0];
    let (_, before, after) = windows.swap_remove(1);
    StepRow {
        approximation: approx.name(),
        particles: sim.pos.len(),
        threads,
        steps_per_window: steps,
        seconds_per_step: spread,
        particle_steps_per_second: sim.pos.len() as f64 / spread[0],
        memory: sim.memory(),
        passes: after
            .since(&before)
            .iter()
            .map(|(name, s)| (name, s / steps as f64))
            .collect(),
    }
}

/// The recommended scheme's seconds per step by pass on the dam break at a/dx = 80 (linear MLS
/// W_V, dummy walls), over `steps` steps from the start.
fn dam_break_passes(threads: usize, steps: u64) -> serde_json::Value {
    let case = DamBreakCase::standard(
        80,
        ApproxKind::MlsLinear,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    );
    let p = pool(threads);
    let mut sim = case.build();
    time_steps(&mut sim, &p, 1, "warm-up step");
    let before = sim.pass_times().clone();
    let wall = time_steps(&mut sim, &p, steps, "dam break step") / steps as f64;
    let passes: Vec<(&str, f64)> = sim
        .pass_times()
        .since(&before)
        .iter()
        .map(|(name, s)| (name, s / steps as f64))
        .collect();
    serde_json::json!({
        "particles": sim.pos.len(),
        "threads": threads,
        "steps": steps,
        "seconds_per_step": wall,
        "passes": passes,
    })
}

/// The least bytes a step must move per pair, by what the variant stores: the passes that
/// stream the per-pair arrays each read (or write) them once. Stored shape functions (MLS):
/// the shape pass reads the row (4 B) and writes N and ∇N (24 B); the force gather reads the
/// transposed slot (4 B) and ∇N (16 B); the continuity and v̂ pass reads the row, N and ∇N
/// (28 B): 76 B. Kernel values (classic SPH, both forms): the kernel pass reads the row and
/// writes W and the radial factor (4 + 16 B), the force and continuity passes read the row and
/// both (20 B each): 60 B. Per-node arrays are left out (a few hundred bytes per node against
/// about 20 pairs a node), so this is a lower bound.
fn pair_bytes_model(approx: &str) -> f64 {
    match approx {
        "mls_linear" | "mls_quadratic" => 76.0,
        _ => 60.0,
    }
}

/// Floating-point operations per pair of the bench's step (the paper's scheme, inviscid, no
/// gravity, no walls), by a hand count of its pair loops: each add, subtract, multiply, divide
/// and square root is one operation (comparisons, max and negation none); per-node work (the
/// moment solve, the equation of state, kick and drift, ≈ 100–200 a node against 20–37 pairs)
/// is left out, so, like the bytes, a lower bound.
///
/// - The kernel of a pair from its separation (cubic spline, [`galsph::kernel`]): r 2, r² 3, √
///   1, q 1, the profile's two B-spline terms and their derivatives 13, W 1, s = W′/|r| 3: 24.
/// - Linear MLS, the 2D row ([`galsph::approx`]'s `mls_linear_2d`): the kernel 24, w, ∇w and
///   the centroid sums 9, the six moments of M, ∂ₓM and ∂ᵧM 43 (18 multiply-adds and the
///   basis), N and ∇N from γ, γₓ, γᵧ 23: 99. The force gather (eq. 32, ∇N p V summed) 6 and the
///   continuity and v̂ pass (eq. 29, 36) 10: **115**.
/// - Quadratic MLS, the generic row: the kernel and the centroid sums 36, the 21 entries of
///   M, ∂ₓM, ∂ᵧM (7 each) and the basis 156, N and ∇N 49: 241; forces 6, continuity 10:
///   **257**.
/// - Classic SPH in the Galerkin forms (kernel values per pair): the kernel 24; the force pass
///   forms ∇N = V r s again (r 2, 4) and sums ∇N p V (6): 12; continuity and v̂ 17: **53**.
/// - Symmetric SPH: the kernel 24; the force's ∇W (6) and (p_i/ρ_i² + p_j/ρ_j²) ρ_j ∇W (8): 14;
///   the continuity's (v_i − v_j)·∇W ρ_j with its ∇W: 13: **51**.
fn pair_flops_model(approx: &str) -> f64 {
    match approx {
        "mls_linear" => 115.0,
        "mls_quadratic" => 257.0,
        "classic_sph" => 53.0,
        _ => 51.0,
    }
}

fn report(machine: &Machine, rows: &[StepRow], dam: &serde_json::Value, sizes: &[usize]) -> String {
    let mut s = String::new();
    machine_section(&mut s, machine);
    step_section(&mut s, machine, rows);
    pass_section(&mut s, machine, rows, sizes);
    dam_break_section(&mut s, dam);
    roofline_section(&mut s, machine, rows);
    s
}

/// Threads of the widest run, the triad's bandwidth (GB/s) and the peak (GFLOP/s) on them.
fn widest(machine: &Machine) -> (usize, f64, f64) {
    let all = *machine.triad_gb_per_s.last().map(|(t, _)| t).unwrap_or(&1);
    let bw = machine.triad_gb_per_s.last().map_or(1.0, |x| x.1);
    let peak = machine.peak_gflop_per_s.last().map_or(1.0, |x| x.1);
    (all, bw, peak)
}

/// The title, how the report was made, and the machine.
fn machine_section(s: &mut String, machine: &Machine) {
    let _ = writeln!(*s, "# Performance\n");
    let _ = writeln!(
        *s,
        "Generated by `cargo run --release -p galsph-bench --example performance` (about \
         five minutes; `--quick` for 10k and 100k only). Every figure is of one run on the \
         machine below; the machine is shared, so compare figures of one run with each other, \
         and see the spread columns. The criterion benches (`cargo bench -p galsph-bench`) \
         measure the same steps with more samples.\n"
    );
    let _ = writeln!(*s, "## Machine\n");
    let _ = writeln!(
        *s,
        "- CPU: {} ({} logical cores)",
        machine.cpu, machine.logical_cores
    );
    for ((t, b), (_, f)) in machine.triad_gb_per_s.iter().zip(&machine.peak_gflop_per_s) {
        let _ = writeln!(
            *s,
            "- {t} thread(s): triad {b:.1} GB/s, packed multiply-add peak {f:.1} GFLOP/s (as \
             compiled: no target-cpu flag)"
        );
    }
}

/// Throughput, scaling and memory of the step, by variant, size and threads.
fn step_section(s: &mut String, machine: &Machine, rows: &[StepRow]) {
    let (all, _, _) = widest(machine);
    let _ = writeln!(
        *s,
        "\n## The step: throughput, scaling, two threads\n\nThe `step` bench's rotating drop \
         (the paper's scheme, no stabilisers; cubic spline, h = 1.3 dx, 1.6 dx for quadratic \
         MLS), the median of three windows of whole steps (neighbour rebuilds included as they \
         come), with the fastest and slowest window. *vs 10k*: time per particle-step over that \
         at 10k, same variant and threads (the target is within 25 %). *speedup*: one thread's \
         time over {all} threads' (the target is ≥ 1.8× at 100k).\n"
    );
    let _ = writeln!(
        *s,
        "| variant | particles | threads | M particle-steps/s | ms/step (min–max) | vs 10k | speedup | B/node | B/pair | MiB |"
    );
    let _ = writeln!(*s, "|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let base = rows
            .iter()
            .find(|b| {
                b.approximation == r.approximation && b.threads == r.threads && b.particles < 20_000
            })
            .map(|b| b.seconds_per_step[0] / b.particles as f64);
        let one = rows
            .iter()
            .find(|b| {
                b.approximation == r.approximation && b.particles == r.particles && b.threads == 1
            })
            .map(|b| b.seconds_per_step[0]);
        let per = r.seconds_per_step[0] / r.particles as f64;
        let _ = writeln!(
            *s,
            "| {} | {} | {} | {:.2} | {:.2} ({:.2}–{:.2}) | {} | {} | {:.0} | {:.1} | {:.0} |",
            r.approximation,
            r.particles,
            r.threads,
            r.particle_steps_per_second / 1e6,
            1e3 * r.seconds_per_step[0],
            1e3 * r.seconds_per_step[1],
            1e3 * r.seconds_per_step[2],
            base.map_or("–".into(), |b| format!("{:.2}", per / b)),
            match one {
                Some(o) if r.threads > 1 => format!("{:.2}×", o / r.seconds_per_step[0]),
                _ => "–".into(),
            },
            r.memory.bytes_per_node(),
            r.memory.bytes_per_pair(),
            r.memory.total() as f64 / (1 << 20) as f64,
        );
    }
    let _ = writeln!(
        *s,
        "\nPeak resident memory of the whole run (every configuration, one at a time): {:.0} MiB.",
        peak_rss_kib() as f64 / 1024.0
    );
}

/// Seconds per step by pass, the paper's scheme at the second size.
fn pass_section(s: &mut String, machine: &Machine, rows: &[StepRow], sizes: &[usize]) {
    let (all, _, _) = widest(machine);
    let _ = writeln!(
        *s,
        "\n## Where a step's time goes\n\nSeconds per step by pass ({all} threads), the paper's \
         scheme at {} particles:\n",
        sizes[sizes.len().min(2) - 1]
    );
    let at = sizes[sizes.len().min(2) - 1];
    let picked: Vec<&StepRow> = rows
        .iter()
        .filter(|r| r.threads == all && r.particles.abs_diff(at) < at / 50)
        .collect();
    let _ = write!(*s, "| pass |");
    for r in &picked {
        let _ = write!(*s, " {} |", r.approximation);
    }
    let _ = write!(*s, "\n|---|");
    for _ in &picked {
        let _ = write!(*s, "---|");
    }
    let _ = writeln!(*s);
    if let Some(first) = picked.first() {
        for (k, (name, _)) in first.passes.iter().enumerate() {
            if picked
                .iter()
                .all(|r| r.passes[k].1 < 1e-3 * r.seconds_per_step[0])
            {
                continue;
            }
            let _ = write!(*s, "| {name} |");
            for r in &picked {
                let _ = write!(
                    *s,
                    " {:.2} ms ({:.0} %) |",
                    1e3 * r.passes[k].1,
                    100.0 * r.passes[k].1 / r.seconds_per_step[0]
                );
            }
            let _ = writeln!(*s);
        }
    }
}

/// The recommended scheme's passes on the dam break.
fn dam_break_section(s: &mut String, dam: &serde_json::Value) {
    let _ = writeln!(
        *s,
        "\nThe recommended scheme (hourglass control, δ-SPH, shifting) on the dam \
         break, a/dx = 80 ({} particles, {} threads), {:.2} ms a step over its first {} steps:\n",
        dam["particles"],
        dam["threads"],
        1e3 * dam["seconds_per_step"].as_f64().unwrap_or(0.0),
        dam["steps"]
    );
    let _ = writeln!(*s, "| pass | ms/step | share |\n|---|---|---|");
    let total = dam["seconds_per_step"].as_f64().unwrap_or(1.0);
    if let Some(passes) = dam["passes"].as_array() {
        for p in passes {
            let (name, sec) = (p[0].as_str().unwrap_or(""), p[1].as_f64().unwrap_or(0.0));
            if sec > 1e-3 * total {
                let _ = writeln!(
                    *s,
                    "| {name} | {:.2} | {:.0} % |",
                    1e3 * sec,
                    100.0 * sec / total
                );
            }
        }
    }
}

/// The bytes and operations a step must move and do, by a model, against the machine's.
fn roofline_section(s: &mut String, machine: &Machine, rows: &[StepRow]) {
    let (all, bw, peak) = widest(machine);
    let _ = writeln!(
        *s,
        "\n## Roofline-style line\n\nThe least bytes a step must move, by a model (per-pair \
         arrays streamed once by each pass that reads or writes them: 76 B a pair with stored \
         MLS shape functions, 60 B with classic SPH's kernel values; per-node arrays left out, \
         so a lower bound), against the triad's {bw:.1} GB/s on {all} threads. *bound*: the time \
         that traffic would take at that bandwidth; *of step*: that over the measured step. A \
         step far above its bound is limited by arithmetic or latency, not by bandwidth. \
         The arithmetic side, with no hardware counters on this machine, is a hand count of \
         the pair loops (`pair_flops_model` in the example: 115 operations a pair for linear \
         MLS, 257 for quadratic MLS, 53 for classic SPH in the Galerkin forms, 51 for \
         symmetric SPH; per-node work left out, so again a lower bound), against the packed \
         multiply-add peak of {peak:.1} GFLOP/s on {all} threads. *GFLOP/s*: the model's \
         operations over the measured step; *of peak*: that over the peak. The peak is packed \
         arithmetic as this build compiles it (no target-cpu flag: two-lane SSE2, a multiply \
         and an add, no fused multiply-add), and much of the pair arithmetic is scalar, whose \
         ceiling is half of it; the peak itself moves between runs on this shared machine \
         (20–37 GFLOP/s on two threads in the last runs), and so does this column.\n"
    );
    let _ = writeln!(
        *s,
        "| variant | particles | pairs/node | model GB/step | bound (ms) | step (ms) | of step | model GFLOP/step | GFLOP/s | of peak |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in rows.iter().filter(|r| r.threads == all) {
        let gb = pair_bytes_model(r.approximation) * r.memory.pairs as f64 / 1e9;
        let bound = gb / bw;
        let gflop = pair_flops_model(r.approximation) * r.memory.pairs as f64 / 1e9;
        let rate = gflop / r.seconds_per_step[0];
        let _ = writeln!(
            *s,
            "| {} | {} | {:.1} | {:.3} | {:.2} | {:.2} | {:.0} % | {:.3} | {:.2} | {:.0} % |",
            r.approximation,
            r.particles,
            r.memory.pairs as f64 / r.memory.nodes as f64,
            gb,
            1e3 * bound,
            1e3 * r.seconds_per_step[0],
            100.0 * bound / r.seconds_per_step[0],
            gflop,
            rate,
            100.0 * rate / peak
        );
    }
}
