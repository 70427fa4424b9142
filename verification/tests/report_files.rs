//! The report writer: a study folder with README.md, metrics.json (gates beside parameters) and
//! PNG + SVG line plots, PNG particle pictures, and the index over all studies.

use galsph_verify::report::{
    write_index, write_study, Gate, Level, LogLogPlot, ParticlePlot, Plot, Series, StudyReport,
};

#[test]
fn study_folder_and_index_are_written() {
    let root = std::env::temp_dir().join(format!("galsph-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let report = StudyReport {
        name: "demo",
        title: "Demo study",
        summary: "A study made up for the test.".into(),
        level: Level::Quick,
        parameters: serde_json::json!({"n": [1, 2]}),
        gates: vec![
            Gate::at_most("error", 0.5, 1.0),
            Gate::at_least("order", 0.5, 1.0),
        ],
        body: "## Body\n".into(),
        plots: vec![
            Plot::LogLog(LogLogPlot {
                stem: "conv".into(),
                title: "convergence".into(),
                x_label: "dx".into(),
                y_label: "error".into(),
                series: vec![Series {
                    label: "a".into(),
                    points: vec![(0.1, 0.01), (0.05, 0.0025)],
                    fit: Some((2.0, (1.0f64).ln())),
                }],
            }),
            Plot::Particles(ParticlePlot {
                stem: "cloud".into(),
                title: "particles".into(),
                value_label: "p (Pa)".into(),
                particles: (0..2500)
                    .map(|i| {
                        let (x, y) = (f64::from(i % 50) * 0.02, f64::from(i / 50) * 0.02);
                        (x, y, 1e4 * (1.0 - y))
                    })
                    .collect(),
                overlays: vec![("outline".into(), vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])],
                range: Some((0.0, 1e4)),
            }),
        ],
        results: serde_json::json!({}),
        wall_seconds: 0.0,
    };
    // an earlier run's pictures: a stem this run does not draw, and the SVG of a stem that is
    // a PNG-only particle picture now (both removed), and a file that is not a picture (kept)
    let earlier = root.join("demo");
    std::fs::create_dir_all(&earlier).unwrap();
    for stale in ["old.png", "old.svg", "cloud.svg", "notes.txt"] {
        std::fs::write(earlier.join(stale), "earlier").unwrap();
    }
    let dir = write_study(&root, &report).unwrap();
    write_index(&root).unwrap();
    assert!(!dir.join("old.png").exists() && !dir.join("old.svg").exists());
    assert!(dir.join("notes.txt").exists());
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(metrics["gates"][0]["pass"], true);
    assert_eq!(metrics["gates"][1]["pass"], false);
    assert_eq!(metrics["parameters"]["n"][1], 2);
    let png = std::fs::read(dir.join("conv.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(dir.join("conv.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("convergence"));
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(readme.contains("**FAIL**") && readme.contains("conv.png"));
    // a particle picture is a PNG (a few tens of kB), with no SVG beside it or linked
    let cloud = std::fs::read(dir.join("cloud.png")).unwrap();
    assert_eq!(&cloud[1..4], b"PNG");
    assert!(cloud.len() < 500_000, "{} bytes", cloud.len());
    assert!(!dir.join("cloud.svg").exists());
    assert!(readme.contains("cloud.png") && !readme.contains("cloud.svg"));
    let index = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(index.contains("[demo](demo/README.md)") && index.contains("1/2"));
    assert!(!index.contains("The last run of every study"), "{index}");
    // the whole report's wall time, when `galsph report` recorded one, is quoted; a broken
    // record is an error, not a silent omission
    let record = root.join(galsph_verify::report::WHOLE_RUN);
    std::fs::write(
        &record,
        r#"{"level": "default", "wall_seconds": 900.0, "threads": 2}"#,
    )
    .unwrap();
    write_index(&root).unwrap();
    let index = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert!(
        index.contains("(`galsph report`, level `default`) took 15.0 min on 2 threads"),
        "{index}"
    );
    std::fs::write(&record, "{").unwrap();
    assert!(write_index(&root).unwrap_err().contains("not valid JSON"));
    std::fs::remove_dir_all(&root).unwrap();
}

/// A study with no gates judged nothing: it does not pass, and the index says so; a folder of
/// measurements without a gate list (the performance report) is shown as such, not as a pass.
#[test]
fn a_study_without_gates_does_not_pass() {
    let root = std::env::temp_dir().join(format!("galsph-nogates-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let report = StudyReport {
        name: "empty",
        title: "A study without gates",
        summary: "Made up for the test.".into(),
        level: Level::Quick,
        parameters: serde_json::json!({}),
        gates: Vec::new(),
        body: String::new(),
        plots: Vec::new(),
        results: serde_json::json!({}),
        wall_seconds: 0.0,
    };
    assert!(!report.passed());
    write_study(&root, &report).unwrap();
    let measurements = root.join("timings");
    std::fs::create_dir_all(&measurements).unwrap();
    std::fs::write(measurements.join("metrics.json"), r#"{"steps": 3}"#).unwrap();
    write_index(&root).unwrap();
    let index = std::fs::read_to_string(root.join("README.md")).unwrap();
    let row = |name: &str| {
        index
            .lines()
            .find(|l| l.contains(&format!("[{name}]")))
            .unwrap_or_else(|| panic!("no row for {name}:\n{index}"))
            .to_string()
    };
    assert!(row("empty").contains("**FAIL**") && row("empty").contains("no gates"));
    assert!(row("timings").contains("measurements only") && !row("timings").contains("pass"));
    std::fs::remove_dir_all(&root).unwrap();
}
