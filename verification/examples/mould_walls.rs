//! An experiment, not a gate: the mould filling study's case at one resolution, run to the
//! study's end, printing the wall penetrations (fluid particles behind a wall, counted every
//! step before any correction) and when the first came.
//!
//! ```sh
//! cargo run --release -p galsph-verify --example mould_walls -- W_OVER_DX [C0]
//! ```
//!
//! W_OVER_DX is the gate width over dx (the study's 8, 14, 28), C0 the sound speed (m/s; the
//! study's 180 by default). `HOURGLASS`, `SHIFTING`, `DELTA`, `ALPHA` and `BULK` in the
//! environment set the stabilisers' coefficients (β, A, δ, α, b; the recommended scheme's
//! otherwise).

use galsph::scene::MethodSection;
use galsph_verify::cases::mould_filling::MouldCase;
use galsph_verify::studies::mould_filling::run::run_mould;
use galsph_verify::studies::mould_filling::END_TIME;

fn main() {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("numbers: W_OVER_DX [C0]"))
        .collect();
    let resolution = args.first().copied().unwrap_or(8.0);
    let mut case = MouldCase {
        c0: args.get(1).copied().unwrap_or(180.0),
        ..MouldCase::paper(resolution)
    };
    let knob = |name: &str| {
        std::env::var(name)
            .ok()
            .map(|v| v.parse::<f64>().expect("a number"))
    };
    // the knobs read as a scene file's keys (0 turns a stabiliser off), over the case's own
    let mut method = MethodSection::new(1.0).with_stabilisers(&case.stabilisers.stabilisers);
    if let Some(b) = knob("HOURGLASS") {
        method.hourglass = Some(b);
    }
    if let Some(a) = knob("SHIFTING") {
        method.shifting = Some(a);
    }
    if let Some(d) = knob("DELTA") {
        method.density_diffusion = Some(d);
    }
    if let Some(a) = knob("ALPHA") {
        method.artificial_viscosity = a;
    }
    if let Some(b) = knob("BULK") {
        method.bulk_viscosity = Some(b);
    }
    case.stabilisers.stabilisers = method.stabilisers();
    let r = run_mould(&case, END_TIME, false);
    let first = r
        .samples
        .iter()
        .find(|x| x.penetrations > 0)
        .map(|x| x.time);
    println!(
        "w/dx = {resolution}, c0 = {} m/s: {}, {} steps, penetrations {} (first by t = {:?} s), \
         worst asymmetry {:.3} R, fallback rows {}, {:.1} s",
        case.c0,
        r.run.status(),
        r.run.steps,
        r.run.counters.penetrations,
        first,
        r.worst_asymmetry() / case.radius,
        r.run.counters.fallback_rows,
        r.run.wall_seconds
    );
}
