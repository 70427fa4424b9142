//! Only the work the scene needs: one step of the dam break (a/dx = 80, 12 800 fluid particles
//! and their walls, linear MLS W_V, from the initial state) on all threads, the paper's scheme
//! (inviscid, dummy walls, no stabiliser, no budget) against the same with one optional part
//! switched on: viscosity, the paper's particle walls instead of dummies, each stabiliser, the
//! wall clearance, the energy budget; and the diagnostics one output takes (the sums of
//! `diagnostics.csv`). Frame output has its own bench (`frames`).
//!
//! Before the timings it prints, for the paper's scheme, the wall time per step of every pass
//! that is off there (from the step's own pass clock over 100 steps): what an optional pass
//! costs when it is off. Compare the medians of one run with each other, not across machines.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::scene::Scene;
use galsph::simulation::pass_times::Pass;
use galsph::walls::WallTreatment;
use galsph_bench::{pool, time_steps, CyclingRun};
use galsph_verify::cases::dam_break::DamBreakCase;
use galsph_verify::cases::{Stabilisation, STABILISER_ALPHA};

/// The paper's scheme's scene, with `walls`.
fn base(walls: WallTreatment) -> Scene {
    DamBreakCase {
        stabilisers: Stabilisation::paper(),
        ..DamBreakCase::standard(80, ApproxKind::MlsLinear, WeightingKind::Volume, walls)
    }
    .scene()
}

/// The configurations: a name and the scene.
fn configs() -> Vec<(&'static str, Scene)> {
    let rec = Stabilisation::recommended();
    let with = |f: &dyn Fn(&mut Scene)| {
        let mut s = base(WallTreatment::Dummy);
        f(&mut s);
        s
    };
    vec![
        ("paper", base(WallTreatment::Dummy)),
        ("viscosity", with(&|s| s.material.mu = Some(1e-3))),
        ("particle_walls", base(WallTreatment::Particle)),
        (
            "hourglass",
            with(&|s| s.method.hourglass = Some(rec.stabilisers.beta())),
        ),
        (
            "shifting",
            with(&|s| s.method.shifting = Some(rec.stabilisers.shift())),
        ),
        (
            "density_diffusion",
            with(&|s| s.method.density_diffusion = Some(rec.stabilisers.delta())),
        ),
        (
            "artificial_viscosity",
            with(&|s| s.method.artificial_viscosity = STABILISER_ALPHA),
        ),
        (
            "wall_clearance",
            with(&|s| s.safeguards.wall_clearance = true),
        ),
        ("energy_budget", with(&|s| s.run.energy_budget = true)),
    ]
}

/// The passes the paper's scheme does not run, and their time per step (µs) over 100 steps,
/// against the whole step.
fn off_passes(p: &rayon::ThreadPool) {
    let mut sim = base(WallTreatment::Dummy).build().expect("scene");
    time_steps(&mut sim, p, 1, "step");
    let before = sim.pass_times().clone();
    let steps = 100;
    time_steps(&mut sim, p, steps, "step");
    let t = sim.pass_times().since(&before);
    let per_step = |s: f64| 1e6 * s / steps as f64;
    let off = [
        Pass::ArtificialViscosity,
        Pass::Hourglass,
        Pass::DensityDiffusion,
        Pass::ShiftGradients,
        Pass::Shift,
        Pass::Inlets,
        Pass::MassTreatment,
    ];
    let sum: f64 = off.iter().map(|&q| t.get(q)).sum();
    eprintln!(
        "optional passes off in the paper's scheme, dam break a/dx = 80, {} threads: \
         step {:.1} µs; off passes together {:.3} µs ({:.4} %)",
        p.current_num_threads(),
        per_step(t.total()),
        per_step(sum),
        100.0 * sum / t.total()
    );
    for q in off {
        eprintln!("  {:22} {:.3} µs", q.name(), per_step(t.get(q)));
    }
}

fn optional_passes(c: &mut Criterion) {
    let p = pool(0);
    off_passes(&p);
    let mut g = c.benchmark_group("optional_passes/dam_break_80");
    g.sample_size(20);
    for (name, scene) in configs() {
        let mut run = CyclingRun::new(scene.build().expect("scene"));
        run.step(&p);
        g.throughput(Throughput::Elements(run.sim.pos.len() as u64));
        g.bench_function(name, |b| b.iter(|| run.step(&p)));
    }
    let sim = base(WallTreatment::Dummy).build().expect("scene");
    g.bench_function("diagnostics", |b| {
        b.iter(|| p.install(|| sim.diagnostics()))
    });
    g.finish();
}

criterion_group!(benches, optional_passes);
criterion_main!(benches);
