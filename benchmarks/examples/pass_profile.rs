//! Wall time per pass of the rotating-drop step (the `step` bench's scene):
//! `cargo run --release -p galsph-bench --example pass_profile -- PARTICLES APPROX STEPS [THREADS]`,
//! e.g. `-- 100000 mls_linear 50 2`; or of the dam break with linear MLS W_V and dummy walls,
//! `-- dam_break A_OVER_DX STEPS [THREADS] [recommended|paper]`, e.g. `-- dam_break 80 100 2`
//! (the recommended scheme by default). Prints each pass's share, the throughput, the arrays'
//! bytes per node and per pair, and the peak resident memory.

use galsph::approx::ApproxKind;
use galsph_bench::{dam_break, peak_rss_kib, pool, rotating_drop, time_steps};
use galsph_verify::cases::Stabilisation;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, default: &str| args.get(k).cloned().unwrap_or_else(|| default.into());
    let on_dam_break = arg(0, "") == "dam_break";
    let steps: u64 = arg(2, "50").parse().expect("STEPS: a count");
    let threads: usize = arg(3, "0").parse().expect("THREADS: a count (0 = all)");
    let p = pool(threads);
    let (mut sim, approx) = if on_dam_break {
        let resolution: usize = arg(1, "80").parse().expect("A_OVER_DX: a count");
        let stabilisers = match arg(4, "recommended").as_str() {
            "recommended" => Stabilisation::recommended(),
            "paper" => Stabilisation::paper(),
            other => panic!("scheme {other}: recommended or paper"),
        };
        (
            p.install(|| dam_break(resolution, stabilisers)),
            ApproxKind::MlsLinear,
        )
    } else {
        let n: usize = arg(0, "100000").parse().expect("PARTICLES: a count");
        let approx: ApproxKind = serde_json::from_value(serde_json::json!(arg(1, "mls_linear")))
            .expect("APPROX: an approximation name (classic_sph, mls_linear, ...)");
        (p.install(|| rotating_drop(n, approx)), approx)
    };
    time_steps(&mut sim, &p, 1, "step");
    let before = sim.pass_times().clone();
    let wall = time_steps(&mut sim, &p, steps, "step");
    let total: f64 = sim.pass_times().total() - before.total();
    println!(
        "{} particles, {}, {} threads: {:.3e} particle-steps/s ({:.2} ms a step)",
        sim.pos.len(),
        approx.name(),
        p.current_num_threads(),
        sim.pos.len() as f64 * steps as f64 / wall,
        1e3 * wall / steps as f64
    );
    let m = sim.memory();
    println!(
        "  memory: {:.0} B/node, {:.1} B/pair ({} pairs), {:.1} MiB of arrays; peak RSS {:.1} MiB",
        m.bytes_per_node(),
        m.bytes_per_pair(),
        m.pairs,
        m.total() as f64 / (1 << 20) as f64,
        peak_rss_kib() as f64 / 1024.0
    );
    for (name, d) in sim.pass_times().since(&before).iter() {
        if d > 0.001 * total {
            println!(
                "  {name:22} {:7.3} ms  {:5.1} %",
                1e3 * d / steps as f64,
                100.0 * d / total
            );
        }
    }
}
