//! Does memory locality decay as particles mix? The dam break (Martin & Moyce, linear MLS W_V,
//! dummy walls, recommended scheme) is run to τ = t √(2g/a) = 0, 0.8, 1.6 and 2.4, and at each
//! the wall time of the next `STEPS` steps is measured (the median of five tries from the same
//! state), per pair, without the neighbour pass (the
//! rebuilds grow more frequent as the flow speeds up), together with how far apart in memory
//! neighbours lie: the median over the fluid pairs of |i − j|. At τ = 0 the same state with its
//! fluid particles in a random order is measured too: the most a decay of locality could cost,
//! and so what a periodic re-sort by cell could win at most. At every τ the same state with its
//! fluid particles sorted by cell (row-major cells of 2h, the old order kept within a cell) is
//! measured beside it: what a re-sort would win there.
//!
//! `cargo run --release -p galsph-bench --example locality -- [A_OVER_DX] [STEPS] [THREADS]
//! [LAST_TAU]` (defaults 80, 100, all threads, 2.4; LAST_TAU = 0 measures the start only, with
//! its shuffled copy, which is what a large resolution can afford).

use galsph::approx::{ApproxKind, WeightingKind};
use galsph::simulation::pass_times::Pass;
use galsph::simulation::{FluidInit, Simulation};
use galsph::walls::WallTreatment;
use galsph_bench::{pool, time_steps};
use galsph_verify::cases::dam_break::DamBreakCase;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |k: usize, default: &str| args.get(k).cloned().unwrap_or_else(|| default.into());
    let resolution: usize = arg(0, "80").parse().expect("A_OVER_DX: a count");
    let steps: u64 = arg(1, "100").parse().expect("STEPS: a count");
    let threads: usize = arg(2, "0").parse().expect("THREADS: a count (0 = all)");
    let last: f64 = arg(3, "2.4").parse().expect("LAST_TAU: a number");
    let case = DamBreakCase::standard(
        resolution,
        ApproxKind::MlsLinear,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    );
    let p = pool(threads);
    let mut sim = case.build();
    let tau = |t: f64| case.front_time(t);
    println!(
        "dam break a/dx = {resolution}: {} particles, {} threads",
        sim.pos.len(),
        p.current_num_threads()
    );
    println!("         τ    ms/step  ns/pair (no neighbours)  median |i − j|  pairs/node");
    for target in [0.0, 0.8, 1.6, 2.4].into_iter().filter(|&t| t <= last) {
        while tau(sim.time) < target {
            time_steps(&mut sim, &p, 1, "dam break step");
        }
        if target == 0.0 {
            let mut shuffled = shuffled(&sim);
            measure(&mut shuffled, steps, &p, "0 shuffled");
        }
        let label = format!("{:5.2}", tau(sim.time));
        measure(&mut sim, steps, &p, &label);
        {
            let mut sorted = by_cell(&sim);
            measure(&mut sorted, steps, &p, &format!("{label} sorted"));
        }
    }
}

/// The same simulation with its fluid particles in a pseudo-random order (Fisher–Yates with a
/// fixed splitmix64 stream), built anew from their state; walls and parameters as they are.
fn shuffled(sim: &Simulation) -> Simulation {
    let nf = sim.n_fluid;
    let mut order: Vec<usize> = (0..nf).collect();
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    for i in (1..nf).rev() {
        order.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    reordered(sim, &order)
}

/// The same simulation with its fluid particles sorted by the row-major cell of 2h they lie in
/// (stable, so the old order stays within a cell), built anew from their state.
fn by_cell(sim: &Simulation) -> Simulation {
    let cell = 2.0 * sim.params.h;
    let key = |i: usize| {
        let x = sim.pos[i];
        ((x.y / cell).floor() as i64, (x.x / cell).floor() as i64)
    };
    let mut order: Vec<usize> = (0..sim.n_fluid).collect();
    order.sort_by_key(|&i| key(i));
    reordered(sim, &order)
}

/// A simulation built anew from `sim`'s fluid particles in the order `order`, at `sim`'s time,
/// with their last accelerations; walls and parameters as they are.
fn reordered(sim: &Simulation, order: &[usize]) -> Simulation {
    let init = FluidInit {
        positions: order.iter().map(|&i| sim.pos[i]).collect(),
        velocities: order.iter().map(|&i| sim.vel[i]).collect(),
        densities: order.iter().map(|&i| sim.rho[i]).collect(),
        masses: order.iter().map(|&i| sim.mass[i]).collect(),
    };
    let mut copy = Simulation::new(sim.params.clone(), init, sim.walls().clone());
    copy.time = sim.time;
    copy.acc = order.iter().map(|&i| sim.acc[i]).collect();
    copy
}

/// Wall time of the next `steps` steps (the median of five windows from the same state; the
/// machine is shared and noisy), per step and per pair without the neighbour pass, and how far
/// apart in memory neighbours lie.
fn measure(sim: &mut Simulation, steps: u64, p: &rayon::ThreadPool, label: &str) {
    // the median of five windows from the same state (the machine is shared and noisy)
    let snapshot = galsph::run::Snapshot::take(sim);
    let mut windows = Vec::new();
    for _ in 0..5 {
        snapshot.restore(sim);
        let before = sim.pass_times().clone();
        let wall = time_steps(sim, p, steps, "dam break step");
        windows.push((wall, before, sim.pass_times().clone()));
    }
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (wall, before, after) = windows.swap_remove(2);
    let after = &after;
    let search = after.get(Pass::Neighbours) - before.get(Pass::Neighbours);
    let pairs = sim.memory().pairs as f64;
    let nbrs = sim.neighbours();
    let mut gaps: Vec<usize> = (0..sim.n_fluid)
        .flat_map(|i| {
            nbrs.row(i)
                .iter()
                .filter(|&&j| (j as usize) < sim.n_fluid)
                .map(move |&j| i.abs_diff(j as usize))
        })
        .collect();
    gaps.sort_unstable();
    println!(
        "{label:>10} {:9.3} {:12.2} {:>24} {:11.1}",
        1e3 * wall / steps as f64,
        1e9 * (wall - search) / (steps as f64 * pairs),
        gaps.get(gaps.len() / 2).copied().unwrap_or(0),
        pairs / sim.pos.len() as f64
    );
    let passes: Vec<String> = after
        .since(&before)
        .iter()
        .map(|(name, s)| (name, 1e3 * s / steps as f64))
        .filter(|(_, ms)| *ms > 0.5)
        .map(|(name, ms)| format!("{name} {ms:.1}"))
        .collect();
    println!("        ms/step by pass: {}", passes.join(", "));
}
