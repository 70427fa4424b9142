//! Neighbour search and the shape-function pass, 2D jittered clouds of 10k, 100k and 1M particles
//! (or `GALSPH_BENCH_SIZES`),
//! linear and quadratic MLS (cubic spline, W_V), one thread and all threads. Throughput is
//! reported in particles per second. Brute-force neighbour search at 10k is the baseline. The
//! neighbour search is a rebuild as a run does it: a fresh grid and the list's rows in place.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use galsph::approx::{Linear, Mls, Quadratic, VolumeWeight};
use galsph::kernel::CubicSpline;
use galsph::{Approximation, CellGrid, Cloud, Kernel, NeighbourList, ShapeFunctions};
use galsph_bench::{bench_sizes, jittered_cloud, pool, thread_counts};
use std::hint::black_box;

fn neighbours(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbours");
    g.sample_size(10);
    let sizes = bench_sizes();
    for &n in &sizes {
        let (pts, _, dx) = jittered_cloud(n);
        let radius = 3.0 * dx;
        g.throughput(Throughput::Elements(pts.len() as u64));
        for threads in thread_counts() {
            let p = pool(threads);
            // as a run rebuilds its rows: a fresh grid, the list's buffers reused (a fresh
            // list would add the first touch of its buffers, which a run pays once)
            let mut list = NeighbourList::of_particles(&pts, radius);
            g.bench_with_input(
                BenchmarkId::new(format!("cell_list/{threads}t"), n),
                &n,
                |b, _| {
                    b.iter(|| {
                        p.install(|| {
                            let grid = CellGrid::new(&pts, radius);
                            list.rebuild(&grid, &pts, radius);
                        });
                        black_box(&list);
                    })
                },
            );
        }
        if n == sizes[0] && n <= 10_000 {
            g.bench_with_input(BenchmarkId::new("brute_force/1t", n), &n, |b, _| {
                b.iter(|| {
                    let mut pairs = 0usize;
                    for x in &pts {
                        pairs += pts
                            .iter()
                            .filter(|y| (x - *y).norm_squared() < radius * radius)
                            .count();
                    }
                    black_box(pairs)
                })
            });
        }
    }
    g.finish();
}

fn shape_pass<A: Approximation<2>>(c: &mut Criterion, name: &str, support_dx: f64) {
    let mut g = c.benchmark_group(format!("shape_functions/{name}"));
    g.sample_size(10);
    for n in bench_sizes() {
        let (pts, vols, dx) = jittered_cloud(n);
        let radius = support_dx * dx;
        let h = radius / CubicSpline::SUPPORT;
        let nbrs = NeighbourList::of_particles(&pts, radius);
        let cloud = Cloud {
            positions: &pts,
            volumes: &vols,
            periodic: Default::default(),
        };
        let mut sf = ShapeFunctions::<2>::default();
        g.throughput(Throughput::Elements(pts.len() as u64));
        for threads in thread_counts() {
            let p = pool(threads);
            g.bench_with_input(BenchmarkId::new(format!("{threads}t"), n), &n, |b, _| {
                b.iter(|| {
                    p.install(|| {
                        sf.recompute::<CubicSpline, A>(h, &pts, &cloud, &nbrs)
                            .unwrap()
                    });
                    black_box(&sf);
                })
            });
        }
    }
    g.finish();
}

fn shape_functions(c: &mut Criterion) {
    shape_pass::<Mls<Linear, VolumeWeight>>(c, "mls_linear", 3.0);
    shape_pass::<Mls<Quadratic, VolumeWeight>>(c, "mls_quadratic", 4.0);
}

criterion_group!(benches, neighbours, shape_functions);
criterion_main!(benches);
