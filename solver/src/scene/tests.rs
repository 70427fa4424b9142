//! Scene parsing and validation, the water presets, and the Tait equation against the IAPWS-95
//! compression curve.

use super::fluid::self_intersection;
use super::material::WATER_TABLE;
use super::*;

const TANK: &str = r#"
[run]
end_time = 0.1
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

/// A gate above the tank pouring down into it.
const INLET: &str = r#"
[[inlet]]
from = [0.2, 0.6]
to = [0.4, 0.6]
velocity = [0.0, -1.0]
"#;

#[test]
fn tank_scene_builds_with_defaults() {
    let scene = Scene::from_toml(TANK).unwrap();
    let sim = scene.build().unwrap();
    assert_eq!(sim.n_fluid, 100);
    assert!(sim.n_walls() > 0);
    assert_eq!(scene.method.kernel, defaults::KERNEL);
    // hydrostatic densities (eq. 17): the deepest particle is the densest
    let deepest = (0..sim.n_fluid)
        .min_by(|&a, &b| sim.pos[a].y.total_cmp(&sim.pos[b].y))
        .unwrap();
    let top = (0..sim.n_fluid)
        .max_by(|&a, &b| sim.pos[a].y.total_cmp(&sim.pos[b].y))
        .unwrap();
    assert!(sim.rho[deepest] > sim.rho[top]);
}

/// Each initial-density key gives its profile: eq. 17, the weakly compressible equilibrium
/// (denser than eq. 17's at depth, by the weight eq. 17 leaves unbalanced), or ρ₀.
#[test]
fn initial_density_keys_give_their_profiles() {
    let with = |key: &str| {
        let text = TANK.replace(
            "max = [0.5, 0.5]",
            &format!("max = [0.5, 0.5]\ninitial_density = \"{key}\""),
        );
        Scene::from_toml(&text).unwrap().build().unwrap()
    };
    let (eq17, equilibrium, reference) =
        (with("hydrostatic"), with("equilibrium"), with("reference"));
    let m = eq17.params.material;
    let g = 9.81;
    let default = Scene::from_toml(TANK).unwrap().build().unwrap();
    assert_eq!(default.rho, eq17.rho);
    for i in 0..eq17.n_fluid {
        let depth = 0.5 - eq17.pos[i].y;
        assert_eq!(eq17.rho[i], m.hydrostatic_density(g, depth));
        assert_eq!(equilibrium.rho[i], m.equilibrium_density(g, depth));
        assert!(equilibrium.rho[i] > eq17.rho[i]);
        assert_eq!(equilibrium.mass[i], equilibrium.rho[i] * 0.05 * 0.05);
        assert_eq!(reference.rho[i], m.rho0);
    }
    assert!(error_of(&TANK.replace(
        "max = [0.5, 0.5]",
        "max = [0.5, 0.5]\ninitial_density = \"balanced\""
    ))
    .to_string()
    .contains("unknown variant `balanced`"));
}

fn error_of(text: &str) -> SceneError {
    match Scene::from_toml(text) {
        Err(e) => e,
        Ok(scene) => scene.build().err().expect("scene should be refused"),
    }
}

#[test]
fn invalid_scenes_name_the_key() {
    let cases: Vec<(String, &str)> =
        vec![
        (
            TANK.replace("dx = 0.05", "dx = 0.05\ncolour = 1"),
            "unknown field `colour`",
        ),
        (TANK.replace("dx = 0.05", "dx = \"fine\""), "invalid type"),
        (TANK.replace("dx = 0.05", "dx = -0.05"), "method.dx"),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nnegative_pressure = \"cut\""),
            "unknown variant `cut`",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nartificial_viscosity = -0.1"),
            "method.artificial_viscosity",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\ndensity_diffusion = -0.1"),
            "method.density_diffusion",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nbulk_viscosity = -0.1"),
            "method.bulk_viscosity",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\ndensity_diffusion_form = \"fourtakas\""),
            "unknown variant `fourtakas`",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nhourglass = -1.0"),
            "method.hourglass",
        ),
        (TANK.replace("dx = 0.05", "dx = 0.0"), "method.dx"),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nmass_mix = 0.5"),
            "method.mass_mix",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nmass = \"mixed\"\nmass_mix = 1.0"),
            "method.mass_mix",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nmass = \"mixed\"\nmass_mix = 0.0"),
            "strictly between 0",
        ),
        (
            TANK.replace(
                "dx = 0.05",
                "dx = 0.05\napproximation = \"symmetric_sph\"\nmass = \"row_sum\"",
            ),
            "method.mass",
        ),
        (
            TANK.replace(
                "dx = 0.05",
                "dx = 0.05\napproximation = \"symmetric_sph\"\nwalls = \"particle\"",
            ),
            "method.walls",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nh_over_dx = 0.6"),
            "method.h_over_dx",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nshifting_region = 0.5"),
            "method.shifting_region",
        ),
        (
            TANK.replace("dx = 0.05", "dx = 0.05\nwall_velocities = \"late\""),
            "unknown variant `late`",
        ),
        (
            TANK.replace("max = [0.5, 0.5]", "max = [1.5, 0.5]"),
            "overlaps wall[0]",
        ),
        (
            TANK.replace("max = [0.5, 0.5]", "max = [0.01, 0.01]"),
            "yields no particle",
        ),
        (
            TANK.replace(
                "output_interval = 0.01",
                "output_interval = 0.01\ncfl = 1.5",
            ),
            "run.cfl",
        ),
        (
            TANK.replace(
                "output_interval = 0.01",
                "output_interval = 0.01\ncfl = 0.0",
            ),
            "run.cfl",
        ),
        (
            TANK.replace("end_time = 0.1", "end_time = 0.0"),
            "run.end_time",
        ),
        (
            TANK.replace("end_time = 0.1", "end_time = -1.0"),
            "run.end_time",
        ),
        (TANK.replace("c0 = 20.0", ""), "material.c0"),
        (
            TANK.replace("rho0 = 1000.0", "preset = \"water_99c\""),
            "material.preset",
        ),
        (
            TANK.replace("fluid = \"left\"", "fluid = \"inside\""),
            "wall[0].fluid",
        ),
        ("this is not toml".to_string(), "line 1"),
        (
            TANK.replace(
                "max = [0.5, 0.5]",
                "max = [0.5, 0.5]\nvelocity = [nan, 0.0]",
            ),
            "fluid[0].velocity",
        ),
        (
            TANK.replace("[1.0, 0.0], [1.0, 1.0]]", "[1.0, 0.0], [inf, 1.0]]"),
            "wall[0]",
        ),
        // fixed-length arrays with another length are refused, naming the key's line
        (
            format!("gravity = [0.0, -9.81, 0.0]\n{TANK}"),
            "line 1 (gravity): invalid length 3, expected exactly 2 numbers",
        ),
        (
            TANK.replace("min = [0.0, 0.0]", "min = [0.0]"),
            "(min): invalid length 1",
        ),
        (
            TANK.replace(
                "max = [0.5, 0.5]",
                "max = [0.5, 0.5]\nvelocity_gradient = [[1.0, 0.0]]",
            ),
            "(velocity_gradient): invalid length 1, expected 2 rows",
        ),
        (
            TANK.replace("[1.0, 0.0], [1.0, 1.0]]", "[1.0, 0.0, 2.0], [1.0, 1.0]]"),
            "(points): invalid length 3",
        ),
        // a bow tie is not a region
        (
            TANK.replace(
                "shape = \"rectangle\"\nmin = [0.0, 0.0]\nmax = [0.5, 0.5]",
                "shape = \"polygon\"\npoints = [[0.1, 0.1], [0.5, 0.5], [0.5, 0.1], [0.1, 0.5]]",
            ),
            "fluid[0].points: the polygon intersects itself (edges 0 and 2)",
        ),
        // a domain that does not hold the fluid is refused before the run
        (
            TANK.replace(
                "output_interval = 0.01",
                "output_interval = 0.01\ndomain = { min = [0.0, 0.0], max = [0.3, 2.0] }",
            ),
            "run.domain: does not contain the fluid",
        ),
        // inlets: zero width, non-finite velocity, along the gate, behind a wall, a budget
        (
            format!("{TANK}{INLET}").replace("to = [0.4, 0.6]", "to = [0.2, 0.6]"),
            "inlet[0].to: the gate has zero width",
        ),
        (
            format!("{TANK}{INLET}").replace("to = [0.4, 0.6]", "to = [4e6, 0.6]"),
            "(coordinates in metres?)",
        ),
        (
            format!("{TANK}{INLET}").replace("velocity = [0.0, -1.0]", "velocity = [0.0, nan]"),
            "inlet[0].velocity: must be finite",
        ),
        (
            format!("{TANK}{INLET}").replace("velocity = [0.0, -1.0]", "velocity = [1.0, 0.0]"),
            "inlet[0].velocity: must cross the gate",
        ),
        (
            format!("{TANK}{INLET}")
                .replace("from = [0.2, 0.6]", "from = [0.2, -0.05]")
                .replace("to = [0.4, 0.6]", "to = [0.4, -0.05]"),
            "inlet[0]: the gate lies behind wall[0]",
        ),
        (
            format!("{TANK}{INLET}")
                .replace("end_time = 0.1", "end_time = 0.1\nenergy_budget = true"),
            "run.energy_budget: an energy budget is of a closed system",
        ),
        (
            format!("{TANK}{INLET}")
                .replace("from = [0.2, 0.6]", "from = [0.2, 0.6]\nend_time = -1.0"),
            "inlet[0].end_time: must be finite and after start_time",
        ),
    ];
    for (text, expect) in cases {
        let e = error_of(&text);
        let line = e.to_string();
        assert!(line.contains(expect), "expected '{expect}' in: {line}");
        assert!(!line.contains('\n'), "error must be one line: {line:?}");
    }
}

#[test]
fn water_presets_come_from_the_table() {
    let (rho, mu, c) = water_preset("water_20c").unwrap();
    assert_eq!((rho, mu, c), (998.20715, 1.001596e-3, 1482.3462));
    assert_eq!(water_presets().len(), 5);
    assert!(water_preset("water_21c").is_none());
}

/// The Tait equation (γ = 7, κ = ρ₀c₀²/7 from the 20 °C, 1 atm row) against the IAPWS-95
/// isothermal compression curve at 20 °C up to 10 MPa. The deviation, stated: the Tait
/// density is within 5e-5 relative of IAPWS-95 over 0.2–10 MPa (the studies reach at most
/// ~0.1 MPa above atmospheric). Tait with the *isentropic* sound speed slightly overestimates
/// the isothermal compressibility; 5e-5 is that model error, not round-off.
#[test]
fn tait_equation_matches_iapws95_over_the_study_pressure_range() {
    let (rho0, _, c0) = water_preset("water_20c").unwrap();
    let tait = Material::with_sound_speed(rho0, 0.0, c0, 7.0);
    let mut worst: f64 = 0.0;
    for line in WATER_TABLE.lines().filter(|l| l.starts_with("20,")) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let (p, rho) = (v[1], v[2]);
        let rho_tait = tait.density(p - 101_325.0).unwrap();
        worst = worst.max((rho_tait - rho).abs() / rho);
    }
    assert!(worst < 5e-5, "Tait vs IAPWS-95: {worst:e}");
    assert!(worst > 0.0);
}

#[test]
fn scene_names_are_the_serde_spellings() {
    assert_eq!(scene_name(&WallTreatment::Dummy), "dummy");
    assert_eq!(scene_name(&WeightingKind::Volume), "volume");
    assert_eq!(scene_name(&ApproxKind::MlsQuadratic), "mls_quadratic");
    // and they parse back through the scene
    let text = TANK.replace(
        "dx = 0.05",
        &format!(
            "dx = 0.05\nwalls = \"{}\"",
            scene_name(&WallTreatment::Particle)
        ),
    );
    assert_eq!(
        Scene::from_toml(&text).unwrap().method.walls,
        WallTreatment::Particle
    );
    // the wall velocities' timing: after the kick unless the key asks for the step's start
    use crate::walls::WallVelocities;
    assert_eq!(
        Scene::from_toml(TANK).unwrap().method.wall_velocities,
        WallVelocities::AfterKick
    );
    let text = TANK.replace(
        "dx = 0.05",
        &format!(
            "dx = 0.05\nwall_velocities = \"{}\"",
            scene_name(&WallVelocities::StepStart)
        ),
    );
    assert_eq!(scene_name(&WallVelocities::StepStart), "step_start");
    assert_eq!(
        Scene::from_toml(&text).unwrap().method.wall_velocities,
        WallVelocities::StepStart
    );
}

/// The typed builders give the scene a file gets when it leaves every optional key out: the
/// tank above, built in code, equals the parsed one, and survives a round trip through TOML.
#[test]
fn builders_give_the_defaults_of_the_file_format() {
    let built = Scene::new(
        RunSection::new(0.1, 0.01),
        MethodSection::new(0.05),
        MaterialSection {
            rho0: Some(1000.0),
            c0: Some(20.0),
            gamma: defaults::GAMMA,
            ..MaterialSection::default()
        },
    )
    .with_fluid(FluidRegion::rectangle([0.0, 0.0], [0.5, 0.5]))
    .with_wall(WallSpec::polyline(
        vec![[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
        Side::Left,
    ));
    assert_eq!(built, Scene::from_toml(TANK).unwrap());
    let text = toml::to_string(&built).expect("serialises");
    assert_eq!(Scene::from_toml(&text).unwrap(), built);
}

/// `[safeguards]` switches parse, default to on, and an unknown one is refused by name.
#[test]
fn safeguards_are_switched_by_their_keys() {
    let on = Scene::from_toml(TANK).unwrap();
    assert_eq!(on.safeguards, Safeguards::default());
    assert!(
        !on.safeguards.wall_clearance,
        "the clearance constraint is off by default"
    );
    let off = Scene::from_toml(&format!(
        "{TANK}\n[safeguards]\nwall_clearance = true\nwall_tension_floor = false\n"
    ))
    .unwrap();
    assert!(off.safeguards.wall_clearance && !off.safeguards.wall_tension_floor);
    assert!(off.safeguards.shepard_fallback && off.safeguards.particle_wall_correction);
    assert_eq!(off.build().unwrap().params.safeguards, off.safeguards);
    let e = error_of(&format!("{TANK}\n[safeguards]\nclearance = false\n"));
    assert!(e.reason.contains("unknown field `clearance`"), "{e}");
    // the fallback's κ limit: a number ≥ 1, inf for singular rows only
    let wide = Scene::from_toml(&format!("{TANK}\n[safeguards]\ncondition_limit = inf\n"));
    assert_eq!(wide.unwrap().safeguards.condition_limit, f64::INFINITY);
    for bad in ["0.5", "nan", "-inf"] {
        let text = format!("{TANK}\n[safeguards]\ncondition_limit = {bad}\n");
        let e = error_of(&text);
        assert_eq!(e.key, "safeguards.condition_limit", "{bad}: {e}");
    }
}

/// A simple polygon is accepted, with its vertices in either order, and a repeated point is a
/// self-intersection.
#[test]
fn polygon_regions_must_be_simple() {
    let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    assert_eq!(self_intersection(&square), None);
    let mut reversed = square;
    reversed.reverse();
    assert_eq!(self_intersection(&reversed), None);
    let l_shape = [
        [0.0, 0.0],
        [2.0, 0.0],
        [2.0, 1.0],
        [1.0, 1.0],
        [1.0, 2.0],
        [0.0, 2.0],
    ];
    assert_eq!(self_intersection(&l_shape), None);
    assert_eq!(
        self_intersection(&[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]),
        Some((0, 2))
    );
    assert!(self_intersection(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).is_some());
    // a vertex touching a non-adjacent edge
    assert!(self_intersection(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).is_some());
}

/// A scene without stabiliser keys gets the recommended scheme, `scheme = "paper"` none, and an
/// explicit key wins over either scheme; an unknown scheme is refused naming the key.
#[test]
fn the_scheme_gives_the_stabilisers_a_scene_leaves_out() {
    let params = |text: &str| Scene::from_toml(text).unwrap().build().unwrap().params;
    let p = params(TANK);
    assert_eq!(p.stabilisers, Stabilisers::recommended());
    assert_eq!(
        (
            p.stabilisers.beta(),
            p.stabilisers.shift(),
            p.stabilisers.delta()
        ),
        (
            RECOMMENDED_HOURGLASS,
            RECOMMENDED_SHIFTING,
            RECOMMENDED_DENSITY_DIFFUSION
        )
    );
    assert_eq!(p.stabilisers.artificial_viscosity, None);
    assert!(!p.safeguards.wall_clearance);
    let hydrostatic = TANK.replace(
        "dx = 0.05",
        "dx = 0.05\ndensity_diffusion_form = \"hydrostatic\"",
    );
    let form = params(&hydrostatic)
        .stabilisers
        .density_diffusion
        .map(|d| d.form);
    assert_eq!(form, Some(DensityDiffusionForm::Hydrostatic));
    let paper = TANK.replace("dx = 0.05", "dx = 0.05\nscheme = \"paper\"");
    assert_eq!(params(&paper).stabilisers, Stabilisers::paper());
    let mixed = paper.replace("scheme = \"paper\"", "scheme = \"paper\"\nhourglass = 0.3");
    let beta = params(&mixed).stabilisers.hourglass;
    assert_eq!(
        beta,
        Some(crate::method::Hourglass {
            beta: 0.3,
            form: crate::physics::HourglassForm::Pair
        })
    );
    let off = TANK.replace("dx = 0.05", "dx = 0.05\nshifting = 0.0");
    let p = params(&off).stabilisers;
    assert_eq!((p.shifting, p.beta()), (None, RECOMMENDED_HOURGLASS));
    assert_eq!(
        MethodSection::new(0.05).paper().stabilisers(),
        Stabilisers::paper(),
        "the builder's paper()"
    );
    let bad = error_of(&TANK.replace("dx = 0.05", "dx = 0.05\nscheme = \"stable\""));
    assert!(bad.to_string().contains("scheme"), "{bad}");
}

/// A set of stabilisers that differs from the defaults in every field it has.
fn unusual_stabilisers() -> Stabilisers {
    use crate::method::*;
    Stabilisers {
        artificial_viscosity: Some(ArtificialViscosity { alpha: 0.07 }),
        bulk_viscosity: None,
        hourglass: Some(Hourglass {
            beta: 0.25,
            form: crate::physics::HourglassForm::Adjoint,
        }),
        shifting: Some(Shifting {
            a: 3.0,
            region: 1.5,
        }),
        density_diffusion: Some(DensityDiffusion {
            delta: 0.05,
            form: DensityDiffusionForm::Hydrostatic,
        }),
        negative_pressure: NegativePressure::Clip,
    }
}

/// The `[method]` table round-trips through the typed stabilisers: a set written into a
/// method's keys reads back the same, through the TOML text of the scene too, and a table read
/// from a file writes keys that read back to what it had; the simulation gets that same value.
#[test]
fn the_method_table_round_trips_through_the_stabilisers() {
    let sets = [
        Stabilisers::recommended(),
        Stabilisers::paper(),
        unusual_stabilisers(),
    ];
    let base = Scene::from_toml(TANK).unwrap();
    for s in sets {
        for scheme in [Scheme::Recommended, Scheme::Paper] {
            let method = MethodSection {
                scheme,
                ..base.method.clone()
            }
            .with_stabilisers(&s);
            assert_eq!(method.stabilisers(), s, "{scheme:?}");
            let scene = Scene {
                method,
                ..base.clone()
            };
            let text = toml::to_string(&scene).unwrap();
            let read = Scene::from_toml(&text).unwrap();
            assert_eq!(
                read.method.stabilisers(),
                s,
                "through the TOML text:\n{text}"
            );
            assert_eq!(read.build().unwrap().params.stabilisers, s);
        }
    }
    let from_file = TANK.replace(
        "dx = 0.05",
        "dx = 0.05\nscheme = \"paper\"\nhourglass = 0.3\nshifting = 2.0\nshifting_region = 1.25\nnegative_pressure = \"clip\"",
    );
    let method = Scene::from_toml(&from_file).unwrap().method;
    let s = method.stabilisers();
    assert_eq!(s.shifting.map(|x| x.region), Some(1.25));
    assert_eq!(s.negative_pressure, NegativePressure::Clip);
    let written = MethodSection::new(0.05).with_stabilisers(&s);
    assert_eq!(written.stabilisers(), s);
    // and the test can fail: a set that differs reads back different
    assert_ne!(
        written
            .with_stabilisers(&Stabilisers::paper())
            .stabilisers(),
        s
    );
}

/// `jitter` moves every particle off its lattice site by at most jitter·dx per coordinate, the
/// same way for the same seed and differently for another, with the hydrostatic density taken
/// at the moved height; a jitter outside [0, 0.5) is refused naming the key.
#[test]
fn jitter_moves_particles_off_the_lattice_within_its_bound() {
    let lattice = Scene::from_toml(TANK).unwrap().build().unwrap();
    let jittered = |seed: u64| {
        let text = TANK.replace(
            "max = [0.5, 0.5]",
            &format!("max = [0.5, 0.5]\njitter = 0.3\njitter_seed = {seed}"),
        );
        Scene::from_toml(&text).unwrap().build().unwrap()
    };
    let (a, b, c) = (jittered(7), jittered(7), jittered(8));
    assert_eq!(a.n_fluid, lattice.n_fluid, "the lattice decides membership");
    let dx = 0.05;
    let bound = 0.3 * dx * (1.0 + 4.0 * f64::EPSILON);
    let mut largest = 0.0f64;
    for i in 0..a.n_fluid {
        let d = a.pos[i] - lattice.pos[i];
        assert!(
            d.x.abs() <= bound && d.y.abs() <= bound,
            "particle {i} moved by {d:?}"
        );
        largest = largest.max(d.amax());
        let depth = (0.5 - a.pos[i].y).max(0.0);
        let rho = a.params.material.hydrostatic_density(9.81, depth);
        assert!(
            (a.rho[i] - rho).abs() <= 4.0 * f64::EPSILON * rho,
            "ρ at the moved height"
        );
    }
    assert!(
        largest > 0.8 * 0.3 * dx,
        "the jitter fills its range: {largest}"
    );
    assert_eq!(a.pos, b.pos, "the same seed gives the same cloud");
    assert_ne!(a.pos, c.pos, "another seed another");
    for bad in ["-0.1", "0.5", "nan"] {
        let text = TANK.replace(
            "max = [0.5, 0.5]",
            &format!("max = [0.5, 0.5]\njitter = {bad}"),
        );
        let e = error_of(&text).to_string();
        assert!(e.contains("fluid[0].jitter"), "{bad}: {e}");
    }
}

/// `method.mass` and `method.mass_mix` name the treatment the run gets, and the command line's
/// spelling parses to the same.
#[test]
fn mass_keys_name_the_treatment() {
    let variant = |extra: &str| {
        Scene::from_toml(&TANK.replace("dx = 0.05", &format!("dx = 0.05\n{extra}")))
            .unwrap()
            .build()
            .unwrap()
            .params
            .variant
            .mass
    };
    assert_eq!(variant(""), MassTreatment::Lumped);
    assert_eq!(variant("mass = \"consistent\""), MassTreatment::Consistent);
    assert_eq!(variant("mass = \"mixed\""), MassTreatment::Mixed(0.5));
    assert_eq!(
        variant("mass = \"mixed\"\nmass_mix = 0.25"),
        MassTreatment::Mixed(0.25)
    );
    assert_eq!(
        MassTreatment::parse("mixed:0.25"),
        Ok(MassTreatment::Mixed(0.25))
    );
    assert_eq!(MassTreatment::parse("row_sum"), Ok(MassTreatment::RowSum));
    assert!(MassTreatment::parse("mixed:1").is_err());
    assert!(MassTreatment::parse("diagonal").is_err());
}
