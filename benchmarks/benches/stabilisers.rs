//! What each stabiliser costs: one step of the dam break (a/dx = 80, 12 800 fluid particles and
//! their dummy walls, linear MLS W_V, from the initial state) on all threads, with the paper's
//! scheme, each stabiliser of the recommended scheme alone (and the bulk viscosity it no longer
//! has, at b = 0.03), the recommended scheme, and the
//! configuration the studies gated on before it (α = 0.1 with the wall clearance). Compare the
//! medians of one run with each other (the README's table), not across machines.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use galsph::method::{BulkViscosity, Stabilisers};
use galsph_bench::{dam_break, pool, CyclingRun};
use galsph_verify::cases::{Stabilisation, FORMER_BULK_VISCOSITY};

fn stabilisers(c: &mut Criterion) {
    let (paper, rec) = (Stabilisation::paper(), Stabilisation::recommended());
    let (on, off) = (rec.stabilisers, paper.stabilisers);
    let only = |keep: fn(&mut Stabilisers, &Stabilisers)| {
        let mut s = off;
        keep(&mut s, &on);
        Stabilisation {
            stabilisers: s,
            ..paper
        }
    };
    let configs = [
        ("paper", paper),
        ("hourglass", only(|s, r| s.hourglass = r.hourglass)),
        ("shifting", only(|s, r| s.shifting = r.shifting)),
        (
            "density_diffusion",
            only(|s, r| s.density_diffusion = r.density_diffusion),
        ),
        // off in the recommended scheme: at its former default
        (
            "bulk_viscosity",
            only(|s, _| {
                s.bulk_viscosity = Some(BulkViscosity {
                    b: FORMER_BULK_VISCOSITY,
                })
            }),
        ),
        ("recommended", rec),
        ("former", Stabilisation::former()),
    ];
    let p = pool(0);
    let mut g = c.benchmark_group("stabilisers/dam_break_80");
    g.sample_size(20);
    for (name, stabilisers) in configs {
        let mut run = CyclingRun::new(dam_break(80, stabilisers));
        run.step(&p);
        g.throughput(Throughput::Elements(run.sim.pos.len() as u64));
        g.bench_function(name, |b| b.iter(|| run.step(&p)));
    }
    g.finish();
}

criterion_group!(benches, stabilisers);
criterion_main!(benches);
