//! Writing one particle frame of a 100k-particle drop: the `.vtu` bytes (arrays appended raw)
//! in memory, and the bytes written to a file as `galsph run` does (whole, then renamed).
//! The target is ≤ 0.05 s per 100k-particle frame.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use galsph::approx::ApproxKind;
use galsph_bench::rotating_drop;
use galsph_verify::output::{frame_vtu, frames_data};

fn frames(c: &mut Criterion) {
    let sim = rotating_drop(100_000, ApproxKind::MlsLinear);
    let mut g = c.benchmark_group("frame_vtu");
    g.sample_size(20);
    g.throughput(Throughput::Elements(sim.pos.len() as u64));
    g.bench_function("bytes/100000", |b| {
        b.iter(|| frame_vtu(&sim, &frames_data(&sim), sim.time).expect("frame"))
    });
    let dir = std::env::temp_dir().join(format!("galsph-bench-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let path = dir.join("frame.vtu");
    g.bench_function("file/100000", |b| {
        b.iter(|| {
            let bytes = frame_vtu(&sim, &frames_data(&sim), sim.time).expect("frame");
            galsph_verify::report::write_atomic(&path, &bytes).expect("write")
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, frames);
criterion_main!(benches);
