//! Run time against error: `galsph compare` as a user meets it (a refused combination is a row
//! that says why, bad input is one line and exit status 2, the report folder holds its tables,
//! plots and metrics), the viscous cases converge on their exact solutions, and the `variants`
//! study at its quick level (its gates are evaluated and pass, the runs' errors converge on the
//! drop, the Pareto front is a front).

use galsph_verify::report::{failing_gates, verdicts, Level};
use galsph_verify::studies::variants::{Config, Variants};
use galsph_verify::studies::Study;
use std::process::Command;

fn galsph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_galsph"))
}

fn stderr_and_code(args: &[&str]) -> (i32, String) {
    let o = galsph().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn bad_compare_input_is_one_line_and_exit_status_2() {
    for (args, says) in [
        (&["compare", "nope"][..], "unknown case 'nope'"),
        (
            &["compare", "mould_filling", "--measure", "nope"][..],
            "(known: front_right, front_left, jet_front)",
        ),
        (
            &["compare", "elliptical_drop", "--approx", "sph"][..],
            "unknown variant",
        ),
        (
            &["compare", "dam_break", "--resolutions", "0,10"][..],
            "not a positive number",
        ),
        (
            &["compare", "dam_break", "--measure", "nope"][..],
            "has no measure 'nope' (known: front, front_shifted, height)",
        ),
        (
            &["compare", "hydrostatic", "--cfl", "0"][..],
            "--cfl: 0 is not a positive number",
        ),
        (
            &["compare", "hydrostatic", "--cfl", "0.2,1.5"][..],
            "--cfl: 1.5 is above 1",
        ),
    ] {
        let (code, err) = stderr_and_code(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn a_comparison_writes_its_table_plots_and_metrics_with_refusals_as_rows() {
    let out = std::env::temp_dir().join(format!("galsph-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, err) = stderr_and_code(&[
        "--threads",
        "1",
        "compare",
        "elliptical_drop",
        "--mass",
        "lumped,consistent",
        "--resolutions",
        "0.2,0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let dir = out.join("elliptical_drop");
    for f in [
        "README.md",
        "metrics.json",
        "work_precision.png",
        "work_precision.svg",
        "convergence.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing: {err}");
    }
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    // the consistent mass (factorised) blows up in the drop within its first steps, at every
    // resolution (reports/mass_matrix/ shows why), and the table says how
    let failed = readme
        .lines()
        .filter(|l| l.contains("consistent mass") && l.contains("exceeds twice the initial"))
        .count();
    assert_eq!(failed, 2, "{readme}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    let points = m["comparison"]["points"].as_array().unwrap();
    // 2 variants × 2 resolutions, the lumped one also at 2 and 4 c₀ on the finest; the
    // failed one's multiples are not run, and say so
    assert_eq!(points.len(), 8);
    let not_run = points
        .iter()
        .filter(|p| {
            p["trial"]["failure"]
                .as_str()
                .is_some_and(|f| f.starts_with("not run: "))
        })
        .count();
    assert_eq!(not_run, 2);
    for p in points.iter().filter(|p| p["trial"]["failure"].is_null()) {
        assert!(p["trial"]["error"].as_f64().unwrap() > 0.0);
        assert!(p["trial"]["wall_seconds"].as_f64().unwrap() > 0.0);
        assert!(p["trial"]["particles"].as_u64().unwrap() > 0);
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The drop impact has no reference: each run's error is its RMS difference, output by output,
/// to the same variant's finest run, which is the reference and has none. Recomputed here from
/// the runs' recorded series.
#[test]
fn a_self_converging_case_is_measured_against_its_finest_run() {
    let out = std::env::temp_dir().join(format!("galsph-compare-sc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, err) = stderr_and_code(&[
        "--threads",
        "1",
        "compare",
        "drop_impact",
        "--approx",
        "mls_linear",
        "--quick",
        "--resolutions",
        "6,8,10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let dir = out.join("drop_impact");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(readme.contains("| ok (the reference) |"), "{readme}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    let points = m["comparison"]["points"].as_array().unwrap();
    // one variant (the default), three resolutions, no c₀ multiples
    assert_eq!(points.len(), 3);
    let series = |p: &serde_json::Value, name: &str| -> Vec<f64> {
        let s = p["trial"]["series"].as_array().unwrap();
        let (_, v) = s
            .iter()
            .map(|e| (e[0].as_str().unwrap(), &e[1]))
            .find(|e| e.0 == name)
            .unwrap();
        v.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap_or(f64::NAN))
            .collect()
    };
    let finest = &points[2];
    assert!(finest["trial"]["failure"].is_null(), "{err}");
    assert!(
        finest["trial"]["error"].is_null(),
        "the reference has no error"
    );
    for p in &points[..2] {
        assert!(p["trial"]["failure"].is_null(), "{err}");
        for name in ["drop_penetration", "crater_depth", "crown_height"] {
            let (a, r) = (series(p, name), series(finest, name));
            assert_eq!(a.len(), r.len(), "the same outputs");
            let d: Vec<f64> = a
                .iter()
                .zip(&r)
                .map(|(x, y)| x - y)
                .filter(|d| d.is_finite())
                .collect();
            let rms = (d.iter().map(|d| d * d).sum::<f64>() / d.len() as f64).sqrt();
            let measured = p["trial"]["measures"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m[0] == name)
                .unwrap()[1]
                .as_f64()
                .unwrap();
            assert!(
                (measured - rms).abs() <= 8.0 * f64::EPSILON * rms,
                "{name}: {measured} against {rms}"
            );
        }
        // the default measure is the drop's penetration, which differs between resolutions
        let e = p["trial"]["error"].as_f64().unwrap();
        assert!(e > 0.0 && e == p["trial"]["measures"][0][1].as_f64().unwrap());
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The mould filling compares by self-convergence too, and starts empty: its runs are not
/// judged by the runaway-energy bound of a case whose energy is there at t = 0.
#[test]
fn the_mould_compares_against_its_finest_run() {
    let out = std::env::temp_dir().join(format!("galsph-compare-mf-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (code, err) = stderr_and_code(&[
        "compare",
        "mould_filling",
        "--approx",
        "mls_linear",
        "--quick",
        "--resolutions",
        "8,9",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("mould_filling").join("metrics.json")).unwrap(),
    )
    .unwrap();
    let points = m["comparison"]["points"].as_array().unwrap();
    assert_eq!(points.len(), 2);
    for p in points {
        assert!(p["trial"]["failure"].is_null(), "{err}");
    }
    let e = points[0]["trial"]["error"].as_f64().unwrap();
    assert!(e.is_finite() && e > 0.0, "{e}");
    let _ = std::fs::remove_dir_all(&out);
}

/// The viscous cases against their exact solutions: the Taylor–Green vortex's decay rate and
/// the Poiseuille channel's steady profile (driven from rest by a body force along its periodic
/// axis, so not judged by the runaway-energy bound), each run completing and its error falling
/// with every refinement at the case's c₀.
#[test]
fn the_viscous_cases_converge_on_their_exact_solutions() {
    for case in ["taylor_green", "channel"] {
        let out =
            std::env::temp_dir().join(format!("galsph-compare-{case}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let (code, err) = stderr_and_code(&[
            "compare",
            case,
            "--approx",
            "mls_linear",
            "--quick",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{case}: {err}");
        let m: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(case).join("metrics.json")).unwrap(),
        )
        .unwrap();
        let errors: Vec<f64> = m["comparison"]["points"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|p| p["c0_multiple"].as_f64() == Some(1.0))
            .map(|p| {
                assert!(p["trial"]["failure"].is_null(), "{case}: {p}");
                p["trial"]["error"].as_f64().unwrap()
            })
            .collect();
        assert_eq!(errors.len(), 3, "{case}");
        assert!(
            errors.windows(2).all(|e| e[1] < e[0]),
            "{case}: errors {errors:?} do not fall with refinement"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn the_variants_study_runs_every_case_and_its_front_is_a_front() {
    let cfg = Config::for_level(Level::Quick);
    let runs = Variants::run_all(&cfg, &|_| {});
    let g = Variants::gates(&cfg, &runs);
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    let failing = failing_gates(&g);
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    for c in &runs.comparisons {
        let front = c.front();
        assert!(!front.is_empty(), "{:?}", c.plan.case);
        // along the front, wall time rises and error falls, and no completed run beats a
        // point of it in both
        for w in front.windows(2) {
            let (a, b) = (&c.points[w[0]], &c.points[w[1]]);
            assert!(a.wall_seconds() <= b.wall_seconds());
            assert!(a.trial.error > b.trial.error);
        }
        for &f in &front {
            let (fw, fe) = c.points[f].cost_and_error().unwrap();
            assert!(!c.points.iter().filter(|p| p.c0_multiple == 1.0).any(|p| {
                p.cost_and_error()
                    .is_some_and(|(w, e)| w <= fw && e <= fe && (w < fw || e < fe))
            }));
        }
    }
    // the drop converges for both variants (orders measured 1.9 and 2.3 at this level)
    let drop = &runs.comparisons[0];
    for v in 0..drop.labels.len() {
        let o = drop.order(v);
        assert_eq!(o.used, 3, "{}", drop.labels[v]);
        assert!(o.order > 1.0, "{}: order {}", drop.labels[v], o.order);
    }
    insta::assert_json_snapshot!("variants_quick_verdicts", verdicts(&g));
}
