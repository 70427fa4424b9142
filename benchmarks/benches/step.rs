//! One full step (neighbours with skin reuse, shape functions, stress, forces, update) of a
//! rotating 2D drop at 10k, 100k and 1M particles: classic SPH in the Galerkin form and in the
//! symmetric form, the paper's linear MLS and quadratic MLS (W_V, cubic spline, the studies'
//! h/dx), one thread and all threads. Throughput is particle-steps per second. Before each
//! variant's 1M-particle benches it prints the arrays' bytes per node and per pair
//! ([`galsph::simulation::memory`]).
//!
//! `GALSPH_BENCH_SIZES=10000,100000` limits the sizes (the 1M benches take a few minutes).
//!
//! The `step/mass` group times the mass matrices (eq. 30–31: lumped, row-sum, mixed α = 0.5 by
//! CG, consistent by sparse Cholesky) on the same drop with linear MLS and Wendland C2 (with
//! which the consistent mass is stable, `reports/mass_matrix/`), at the smallest size only:
//! the consistent factorisation grows as about N^1.5.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use galsph::approx::ApproxKind;
use galsph_bench::{
    bench_sizes, pool, rotating_drop, rotating_drop_mass, thread_counts, CyclingRun,
};

fn step(c: &mut Criterion) {
    for approx in [
        ApproxKind::ClassicSph,
        ApproxKind::SymmetricSph,
        ApproxKind::MlsLinear,
        ApproxKind::MlsQuadratic,
    ] {
        let mut g = c.benchmark_group(format!("step/{}", approx.name()));
        g.sample_size(10);
        for n in bench_sizes() {
            // Galerkin classic SPH is not stable for long (see the solver notes)
            let mut run = CyclingRun::new(rotating_drop(n, approx));
            for &t in &thread_counts() {
                let p = pool(t);
                // warm the neighbour lists and buffers outside the timed loop
                run.step(&p);
                if t == 1 {
                    let m = run.sim.memory();
                    eprintln!(
                        "step/{}/{n}: {} nodes, {} pairs; {:.0} B/node, {:.1} B/pair, {:.1} MiB in all",
                        approx.name(),
                        m.nodes,
                        m.pairs,
                        m.bytes_per_node(),
                        m.bytes_per_pair(),
                        m.total() as f64 / (1 << 20) as f64
                    );
                }
                g.throughput(Throughput::Elements(run.sim.pos.len() as u64));
                g.bench_with_input(BenchmarkId::new(format!("{t}t"), n), &n, |b, _| {
                    b.iter(|| run.step(&p))
                });
            }
        }
        g.finish();
    }
}

fn mass(c: &mut Criterion) {
    use galsph::kernel::KernelKind;
    use galsph::mass::MassTreatment;
    let n = bench_sizes()[0];
    let mut g = c.benchmark_group("step/mass");
    g.sample_size(10);
    for mass in [
        MassTreatment::Lumped,
        MassTreatment::RowSum,
        MassTreatment::Mixed(0.5),
        MassTreatment::Consistent,
    ] {
        let mut run = CyclingRun::new(rotating_drop_mass(n, KernelKind::WendlandC2, mass));
        let p = pool(0);
        run.step(&p);
        g.throughput(Throughput::Elements(run.sim.pos.len() as u64));
        g.bench_with_input(BenchmarkId::new(mass.key(), n), &n, |b, _| {
            b.iter(|| run.step(&p))
        });
    }
    g.finish();
}

criterion_group!(benches, step, mass);
criterion_main!(benches);
