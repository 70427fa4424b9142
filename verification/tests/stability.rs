//! The stability map at its quick level (symmetric SPH and linear MLS W_V, cubic spline, both
//! wall treatments, on the three cases): every gate is evaluated and passes, the rows the scene
//! refuses are shown as refused and run nothing, and the judge of a trial can say "did not
//! complete" (the CFL search meets a failing Courant number, and the particle-wall rows stop on
//! a penetration counted before any correction), so the map is not all green by construction.
//! The completion pattern is pinned.

use galsph_verify::cases::CaseKind;
use galsph_verify::report::{failing_gates, verdicts, Level};
use galsph_verify::runner::CollapseJudge;
use galsph_verify::studies::stability::{gates, run_all, uncovered, Config, Stability};
use galsph_verify::studies::Study;
use galsph_verify::trial::{run_trial, scene, Knobs};
use std::collections::BTreeMap;

#[test]
fn stability_map_gates_pass_and_its_trials_can_fail() {
    let cfg = Config::for_level(Level::Quick);
    let runs = run_all(&cfg, &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = Stability::body(&cfg, &runs);
    assert!(body.contains("## Setup"), "{body}");
    // every (case, approximation) pair has a row the scene runs
    assert_eq!(uncovered(&cfg, &runs), Vec::<String>::new());
    let g = gates(&runs);
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    let failing = failing_gates(&g);
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    // 2 approximations on the drop; 2 × 2 wall treatments on the column and the dam break
    let per_case = |c: CaseKind| runs.rows.iter().filter(|r| r.case == c).count();
    assert_eq!(
        [
            per_case(CaseKind::EllipticalDrop),
            per_case(CaseKind::HydrostaticColumn),
            per_case(CaseKind::DamBreak)
        ],
        [2, 4, 4]
    );
    let mut pattern = BTreeMap::new();
    for r in &runs.rows {
        let key = format!("{:?}: {}", r.case, r.label);
        if r.baseline.refused() {
            assert!(r.cfl.trials.is_empty() && r.h_over_dx.is_empty(), "{key}");
            pattern.insert(key, "refused".to_string());
            continue;
        }
        for (knob, t) in r.trials() {
            assert_eq!(t.completed(), t.error.is_finite(), "{key} {knob}");
        }
        let done: Vec<String> = r
            .trials()
            .iter()
            .map(|(knob, t)| format!("{knob}: {}", if t.completed() { "ok" } else { "×" }))
            .chain(
                r.cfl
                    .trials
                    .iter()
                    .map(|(c, ok)| format!("CFL {c}: {}", if *ok { "ok" } else { "×" })),
            )
            .collect();
        pattern.insert(key, done.join(", "));
    }
    let cfl_failures = runs
        .rows
        .iter()
        .flat_map(|r| &r.cfl.trials)
        .filter(|t| !t.1)
        .count();
    assert!(
        cfl_failures > 0,
        "no Courant number failed: the search bracketed nothing"
    );
    insta::assert_json_snapshot!("stability_quick_verdicts", (verdicts(&g), pattern));
}

/// The energy criterion stops a run: the elliptical drop at the Courant number 1, past what
/// its stretching allows, blows up, and the trial says why and where (the dam break at CFL 1
/// does too without the bulk viscosity, which the recommended scheme had at b = 0.03 until the
/// tuning study chose b = 0, as the map's snapshot says; the column did while the wall nodes'
/// velocities lagged the fluid's by a step).
#[test]
fn a_trial_that_blows_up_does_not_complete_and_says_why() {
    let cfg = Config::for_level(Level::Quick);
    let setting = cfg.settings[0];
    assert_eq!(setting.case, CaseKind::EllipticalDrop);
    let variant = cfg.variants(setting.case)[1];
    assert_eq!(variant.label(setting.case), "MLS W_V · cubic spline");
    let t = run_trial(
        &setting,
        &variant,
        &Knobs {
            cfl: Some(1.0),
            ..Knobs::default()
        },
    );
    assert!(!t.completed(), "{t:?}");
    assert!(t.error.is_nan());
    assert!(t.steps > 0 && t.end_time < setting.end_time, "{t:?}");
    let failure = t.failure.as_deref().unwrap();
    assert!(
        !failure.is_empty() && !failure.starts_with("refused"),
        "{failure}"
    );
}

/// The Δt-collapse judge: a step far shorter than the first is a collapse, unless the run loop
/// cut it short to land on an output time or the end (the map once flagged a column at its end
/// time for that last step).
#[test]
fn a_step_cut_short_to_land_on_an_output_is_not_a_collapse() {
    let cfg = Config::for_level(Level::Quick);
    let setting = cfg.settings[0];
    let variant = cfg.variants(setting.case)[1];
    let mut sim = scene(&setting, &variant, &Knobs::default())
        .build()
        .unwrap();
    let mut judge = CollapseJudge::default();
    sim.dt_cap_time = f64::INFINITY;
    sim.step().unwrap();
    let first = sim.dt_prev;
    assert!(judge.judge(&sim).is_ok(), "the first step sets the scale");
    // a step cut to a ten-thousandth of the first, to land on a time
    sim.dt_cap_time = sim.time + 1e-4 * first;
    sim.step().unwrap();
    assert!(
        sim.dt_prev < 1e-3 * first,
        "the step was cut: {}",
        sim.dt_prev
    );
    assert!(judge.judge(&sim).is_ok(), "a cut step is not a collapse");
    // the same step, had the time step itself given it, is one
    let mut uncut = judge;
    sim.dt_cap_time = f64::INFINITY;
    let e = uncut.judge(&sim).unwrap_err();
    assert!(e.starts_with("Δt collapse"), "{e}");
}
