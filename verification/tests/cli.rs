//! The `galsph` command line as a user meets it: every class of invalid input is refused with
//! one line naming the key and exit status 2 (no panic, no backtrace); a valid run writes its
//! frames, the ParaView index, diagnostics and summary; every example scene runs a few steps.

use galsph::walls::WallTreatment;
use std::path::{Path, PathBuf};
use std::process::Command;

fn galsph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_galsph"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("galsph-cli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

const TANK: &str = r#"
[run]
end_time = 0.02
output_interval = 0.01
[method]
dx = 0.05
[material]
rho0 = 1000.0
c0 = 20.0
[[fluid]]
shape = "rectangle"
min = [0.0, 0.0]
max = [0.5, 0.5]
[[wall]]
shape = "polyline"
points = [[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
fluid = "left"
"#;

/// Runs `galsph run` on `text` and returns (status, stderr).
fn run_text(text: &str, tag: &str) -> (i32, String) {
    let dir = temp_dir(tag);
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    run_path(&scene, &dir.join("out"))
}

fn run_path(scene: &Path, out: &Path) -> (i32, String) {
    let o = galsph()
        .arg("run")
        .arg(scene)
        .arg("--out")
        .arg(out)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn invalid_input_is_one_line_and_exit_status_2() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown-key",
            TANK.replace("dx = 0.05", "dx = 0.05\nspacing = 1"),
            "unknown field `spacing`",
        ),
        (
            "wrong-type",
            TANK.replace("dx = 0.05", "dx = [1]"),
            "invalid type",
        ),
        (
            "negative-dx",
            TANK.replace("dx = 0.05", "dx = -0.05"),
            "method.dx",
        ),
        (
            "zero-dx",
            TANK.replace("dx = 0.05", "dx = 0.0"),
            "method.dx",
        ),
        (
            "small-h",
            TANK.replace("dx = 0.05", "dx = 0.05\nh_over_dx = 0.5"),
            "method.h_over_dx",
        ),
        (
            "overlap",
            TANK.replace("max = [0.5, 0.5]", "max = [1.2, 0.5]"),
            "overlaps wall[0]",
        ),
        (
            "no-particle",
            TANK.replace("max = [0.5, 0.5]", "max = [0.02, 0.02]"),
            "yields no particle",
        ),
        (
            "cfl-high",
            TANK.replace(
                "output_interval = 0.01",
                "output_interval = 0.01\ncfl = 2.0",
            ),
            "run.cfl",
        ),
        (
            "cfl-zero",
            TANK.replace(
                "output_interval = 0.01",
                "output_interval = 0.01\ncfl = 0.0",
            ),
            "run.cfl",
        ),
        (
            "end-time",
            TANK.replace("end_time = 0.02", "end_time = 0.0"),
            "run.end_time",
        ),
        ("not-toml", "[run\nend_time = ".to_string(), "line"),
    ];
    for (tag, text, expect) in cases {
        let (code, err) = run_text(&text, tag);
        assert_eq!(code, 2, "{tag}: exit status {code}, stderr: {err}");
        assert!(err.contains(expect), "{tag}: '{expect}' not in: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{tag}: not one line: {err}"
        );
        assert!(
            !err.contains("panicked") && !err.contains("backtrace"),
            "{tag}: {err}"
        );
    }
    let (code, err) = run_path(Path::new("/nonexistent/scene.toml"), &temp_dir("missing"));
    assert_eq!(code, 2);
    assert!(
        err.contains("cannot read scene") && err.trim_end().lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_run_writes_frames_pvd_diagnostics_and_summary() {
    let dir = temp_dir("outputs");
    let scene = dir.join("tank.toml");
    std::fs::write(&scene, TANK).unwrap();
    let out = dir.join("out");
    let o = galsph()
        .args([
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--csv",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(
        pvd.matches("<DataSet").count(),
        3,
        "frames at t = 0, 0.01, 0.02: {pvd}"
    );
    // the frame's arrays are appended raw (the file is not text): read back by offset
    let vtu = std::fs::read(out.join("frame_00002.vtu")).unwrap();
    let arrays = appended_arrays(&vtu);
    let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "Points",
            "connectivity",
            "offsets",
            "types",
            "id",
            "kind",
            "velocity",
            "rho",
            "p",
            "mass"
        ]
    );
    let n = arrays[0].1.len() / 24;
    assert!(n > 0);
    for (name, bytes) in &arrays {
        let per_point = match name.as_str() {
            "Points" | "velocity" => 24,
            "kind" => 4,
            "types" => 1,
            _ => 8,
        };
        assert_eq!(bytes.len(), n * per_point, "{name}");
    }
    let rho: Vec<f64> = arrays[7]
        .1
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    assert!(rho.iter().all(|r| (900.0..1100.0).contains(r)), "{rho:?}");
    let diag = std::fs::read_to_string(out.join("diagnostics.csv")).unwrap();
    assert_eq!(diag.lines().count(), 4);
    let csv = std::fs::read_to_string(out.join("frame_00001.csv")).unwrap();
    assert!(csv.starts_with("id,x_m,y_m,vx_m_s,vy_m_s,rho_kg_m3,p_Pa,mass_kg"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "completed");
    assert_eq!(summary["fluid_particles"], 100);
    assert!(summary["particle_steps_per_second"].as_f64().unwrap() > 0.0);
    // every safeguard switched on (all but the wall clearance) is listed, and what each did
    // is counted, with what the particle shift did
    assert_eq!(summary["safeguards"].as_array().unwrap().len(), 5);
    assert_eq!(summary["stabilisers"]["scheme"], "recommended");
    for key in [
        "penetrations",
        "wall_corrections",
        "fallback_rows",
        "empty_wall_nodes",
        "wall_tension_clamps",
        "weightless_dummies",
        "reference_pressure_clamps",
        "shift_surface",
        "shift_isolated",
        "shift_capped",
        "splash_releases",
    ] {
        assert!(summary["counts"][key].is_u64(), "counts.{key} in {summary}");
    }
    // the tank's dummies above the water have no fluid in their support, and carry no weight
    assert!(summary["counts"]["empty_wall_nodes"].as_u64().unwrap() > 0);
    assert!(summary["counts"]["weightless_dummies"].as_u64().unwrap() > 0);
    // writing frames is part of the wall time, and kept out of the throughput
    let (wall, output) = (
        summary["wall_time_s"].as_f64().unwrap(),
        summary["output_time_s"].as_f64().unwrap(),
    );
    assert!(output > 0.0 && output <= wall);
    // the stepping's time is charged to its passes: every pass is listed, the forces and shape
    // functions cost something, and the passes together fit in the stepping's wall time
    let passes = summary["pass_seconds"].as_object().unwrap();
    assert_eq!(
        passes.len(),
        galsph::simulation::pass_times::Pass::ALL.len()
    );
    let total: f64 = passes.values().map(|s| s.as_f64().unwrap()).sum();
    assert!(passes["forces"].as_f64().unwrap() > 0.0);
    assert!(passes["shape_functions"].as_f64().unwrap() > 0.0);
    assert!(total <= wall - output, "{total} s in passes, {wall} s wall");
    // no temporary files are left behind
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains("tmp-write"), "{name}");
    }
}

#[test]
fn a_failing_run_says_where_keeps_the_last_good_frame_and_exits_nonzero() {
    // a time-step floor above the CFL step fails on the first step
    let text = TANK.replace(
        "output_interval = 0.01",
        "output_interval = 0.01\ndt_floor = 1.0",
    );
    let dir = temp_dir("failing");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, text).unwrap();
    let (code, err) = run_path(&scene, &dir.join("out"));
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("step 0") && err.contains("run.dt_floor") && err.contains("particle"),
        "{err}"
    );
    assert!(dir.join("out/last_good.vtu").exists());
    let summary = std::fs::read_to_string(dir.join("out/summary.json")).unwrap();
    assert!(summary.contains("\"failed\""));
}

#[test]
fn every_example_scene_runs_a_few_steps() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut count = 0;
    for entry in std::fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let scene = galsph::scene::Scene::from_toml(&text)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut sim = scene
            .build()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut schedule = scene.schedule();
        schedule.max_steps = Some(5);
        galsph::run::run(&mut sim, &schedule, false, |_| Ok::<(), ()>(()), |_| {})
            .unwrap_or_else(|_| panic!("{} failed in its first steps", path.display()));
        assert_eq!(sim.steps, 5, "{}", path.display());
        count += 1;
    }
    assert!(count >= 4, "only {count} scenes found");
}

/// The wall-crossing test: the wall_impact scene throws a block at 2 m/s against a no-slip
/// wall, of dummy particles (the scene's) and of the paper's particle walls; no fluid particle
/// may end up behind the wall at any output time.
#[test]
fn no_particle_crosses_a_wall_on_impact() {
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        impact_against(walls);
    }
}

fn impact_against(walls: WallTreatment) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/wall_impact.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let mut scene = galsph::scene::Scene::from_toml(&text).unwrap();
    scene.method.walls = walls;
    let mut sim = scene.build().unwrap();
    let mut crossings = 0usize;
    let mut closest = f64::INFINITY;
    galsph::run::run(
        &mut sim,
        &scene.schedule(),
        false,
        |s| {
            for x in &s.pos[..s.n_fluid] {
                crossings += usize::from(x.x < 0.0);
                closest = closest.min(x.x);
            }
            Ok::<(), ()>(())
        },
        |_| {},
    )
    .unwrap_or_else(|e| panic!("impact run against {walls:?} walls failed: {e:?}"));
    assert!((sim.time - 0.12).abs() < 1e-12);
    assert_eq!(
        crossings, 0,
        "{walls:?} walls: closest approach x = {closest} m"
    );
    // the outputs come after the clearance constraint: the count that can fail is the one made
    // every step before it acts
    assert_eq!(
        sim.counters().penetrations,
        0,
        "{walls:?} walls: particles behind the wall before the clearance constraint"
    );
    // the block did reach the wall (within a particle spacing)
    assert!(
        closest < 0.01,
        "{walls:?} walls: closest approach x = {closest} m"
    );
}

/// (name, bytes) of every DataArray of a `.vtu` whose arrays are appended raw with UInt64
/// headers, in header order, found by their offsets from the `_` that starts the block.
fn appended_arrays(vtu: &[u8]) -> Vec<(String, Vec<u8>)> {
    let find = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).position(|w| w == needle);
    let block = find(vtu, b"<AppendedData encoding=\"raw\">").expect("an appended block");
    let start = block + find(&vtu[block..], b"_").unwrap() + 1;
    let header = std::str::from_utf8(&vtu[..block]).expect("the header is text");
    assert!(header.contains("header_type=\"UInt64\"") && header.contains("LittleEndian"));
    let attr = |tag: &str, key: &str| -> String {
        let at = tag.find(&format!(" {key}=\"")).unwrap() + key.len() + 3;
        tag[at..].split('"').next().unwrap().to_string()
    };
    header
        .split("<DataArray")
        .skip(1)
        .map(|tag| {
            let offset: usize = attr(tag, "offset").parse().unwrap();
            assert_eq!(attr(tag, "format"), "appended");
            let at = start + offset;
            let len = u64::from_le_bytes(vtu[at..at + 8].try_into().unwrap()) as usize;
            (attr(tag, "Name"), vtu[at + 8..at + 8 + len].to_vec())
        })
        .collect()
}
