//! One full step (neighbours with skin reuse, shape functions, stress, forces, update) of a
//! rotating 2D drop at 10k and 100k particles, classic SPH and the paper's linear MLS, one
//! thread and all threads. Throughput is particle-steps per second.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use galsph::approx::ApproxKind;
use galsph_bench::{pool, rotating_drop};

fn step(c: &mut Criterion) {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads: Vec<usize> = if all > 1 { vec![1, all] } else { vec![1] };
    for approx in [ApproxKind::ClassicSph, ApproxKind::MlsLinear] {
        let mut g = c.benchmark_group(format!("step/{}", approx.name()));
        g.sample_size(10);
        for n in [10_000, 100_000] {
            for &t in &threads {
                let p = pool(t);
                let mut sim = p.install(|| rotating_drop(n, approx));
                // warm the neighbour lists and buffers outside the timed loop
                p.install(|| sim.step().expect("bench step"));
                g.throughput(Throughput::Elements(sim.pos.len() as u64));
                // Galerkin classic SPH is not stable for long (see the solver notes): restart
                // from the initial state every 200 steps (a copy, negligible against a step)
                let start = galsph::run::Snapshot::take(&sim);
                g.bench_with_input(BenchmarkId::new(format!("{t}t"), n), &n, |b, _| {
                    b.iter(|| {
                        if sim.steps >= start.step + 200 {
                            start.restore(&mut sim);
                        }
                        p.install(|| sim.step().expect("bench step"))
                    })
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, step);
criterion_main!(benches);
