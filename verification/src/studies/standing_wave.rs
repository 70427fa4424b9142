//! `galsph report standing_wave`: a standing gravity wave in a closed tank over 20 periods
//! (50 with `--full`)
//! ([`crate::cases::standing_wave`]), a long run with an answer: linear theory's frequency
//! ω² = gk tanh kh and viscous theory's damping γ = 2νk². The recommended scheme at three
//! resolutions, then at the middle one without the fluid's viscosity (the scheme's own
//! damping), with the paper's scheme, and with each stabiliser switched off in turn. Every run
//! keeps the energy budget, so that what drains the wave (the viscosity, each stabiliser, the
//! walls) is measured. The wave tuned no default: every gate is held out.

use crate::cases::standing_wave::{
    crossings_and_peaks, exact_first_peak, fit, measures, offset, omega, period, Fit, StandingWave,
    AMPLITUDE, DEPTH, G, LENGTH, NOISE_FLOOR, NU, OUTPUTS_PER_PERIOD, RHO0,
};
use crate::cases::{Case, Discretisation, Stabilisation};
use crate::report::{fmt_num, least, worst, Curve, Gate, Level, Plot, Table, XyPlot};
use crate::runner::{run_case, schedule, CollapseJudge, Hooks, RunRecord};
use crate::studies::{Progress, Study};
use galsph::physics::DensityDiffusionForm;
use rayon::prelude::*;
use serde::Serialize;

/// |ω_h/ω − 1| at the middle resolution (issue #47's gate).
pub const FREQUENCY_LIMIT: f64 = 0.01;
/// γ_h/γ within [1/2, 2] of viscous theory.
pub const DAMPING_FACTOR: f64 = 2.0;

#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// h/dx of the recommended scheme's runs, coarse to fine.
    pub resolutions: Vec<f64>,
    /// h/dx of the variants.
    pub variant_resolution: f64,
    pub periods: f64,
}

/// A variant of the recommended scheme at the variant resolution.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Variant {
    pub label: &'static str,
    pub stabilisers: Stabilisation,
    /// ν (m²/s).
    pub nu: f64,
    /// a (m).
    pub amplitude: f64,
}

/// The variant with the hydrostatic form of the density diffusion.
const HYDROSTATIC_DIFFUSION: &str = "hydrostatic δ-SPH form";

/// The recommended scheme (ν = [`NU`]), the same inviscid, the same on still water (a = 0: the
/// column's own motion and energy flows, which the wave's are read beside), with the density
/// diffusion's hydrostatic form on the wave and on still water, the paper's scheme, and the
/// recommended one with each stabiliser off.
pub fn variants() -> Vec<Variant> {
    let [paper, _, _, no_hourglass, no_shifting, no_diffusion, _] = Stabilisation::comparisons();
    // the density diffusion in Fourtakas et al.'s form, which leaves the hydrostatic density
    // alone (`method.density_diffusion_form = "hydrostatic"`)
    let hydrostatic = Stabilisation::recommended().with(|s| {
        if let Some(d) = s.density_diffusion.as_mut() {
            d.form = DensityDiffusionForm::Hydrostatic;
        }
    });
    let v = |label, stabilisers| Variant {
        label,
        stabilisers,
        nu: NU,
        amplitude: AMPLITUDE,
    };
    vec![
        v("recommended", Stabilisation::recommended()),
        Variant {
            nu: 0.0,
            ..v("recommended, inviscid", Stabilisation::recommended())
        },
        Variant {
            amplitude: 0.0,
            ..v("recommended, still water", Stabilisation::recommended())
        },
        v(HYDROSTATIC_DIFFUSION, hydrostatic),
        v(
            "adjoint hourglass form",
            Stabilisation::recommended().adjoint_hourglass(),
        ),
        Variant {
            amplitude: 0.0,
            ..v("hydrostatic δ-SPH form, still water", hydrostatic)
        },
        v("paper's scheme", paper),
        v("no hourglass control", no_hourglass),
        v("no shifting", no_shifting),
        v("no density diffusion", no_diffusion),
    ]
}

/// Where the wave's energy went (J/m, over the wave's energy ρga²L/4 in the tables).
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Budget {
    /// ΔK + ΔP + ΔE (kinetic, gravitational, elastic).
    pub energy_change: f64,
    /// The work the walls did on the fluid.
    pub wall_work: f64,
    /// The body force's work beyond that of M g, whose potential ΔP holds (its nodal
    /// quadrature, eq. 32, and eq. 36's motion with v̂).
    pub body_force_work: f64,
    /// Energy each term took out (negative: put in).
    pub viscous: f64,
    pub hourglass: f64,
    pub shifting: f64,
    pub density_diffusion: f64,
    /// What is left, the time integration's: ΔE − the walls' and body force's work + the
    /// terms.
    pub time_integration: f64,
}

/// One run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct WaveRun {
    pub case: StandingWave,
    pub variant: &'static str,
    pub run: RunRecord,
    /// The fit of the record up to where the run stopped (the tables show a stopped run's;
    /// the gates take none: see [`WaveRun::judged`]).
    pub fit: Fit,
    /// |ω_h/ω − 1|, γ_h/γ (γ of ν = [`NU`] for every variant), |A_h/A − 1|.
    pub frequency_error: f64,
    pub damping_ratio: f64,
    pub first_peak_error: f64,
    /// The largest |x̄ − L/2| over the run's last fifth (m): what is left of the wave, or of
    /// still water's own sloshing.
    pub late_offset: f64,
    pub budget: Budget,
    /// (t, x̄ − L/2) at every output (not in metrics.json: the plots have it).
    #[serde(skip)]
    pub samples: Vec<(f64, f64)>,
}

/// The wave's mechanical energy ρga²L/4 per unit width (J/m).
pub fn wave_energy() -> f64 {
    0.25 * RHO0 * G * AMPLITUDE * AMPLITUDE * LENGTH
}

/// Runs `case` with variant label `variant` for `periods` periods.
pub fn run(case: StandingWave, variant: &'static str, periods: f64) -> WaveRun {
    let end = periods * period();
    let outputs = (periods * OUTPUTS_PER_PERIOD as f64).round() as usize;
    let scene = case.scene_with_outputs(end, end / outputs as f64);
    let mut samples = Vec::new();
    let mut collapse = CollapseJudge::default();
    let mut observer = Hooks {
        output: |s: &galsph::simulation::Simulation| {
            samples.push((s.time, offset(s)));
            Ok(())
        },
        step: |s: &galsph::simulation::Simulation, _| {
            if s.counts.penetrations > 0 {
                return Err(format!(
                    "a fluid particle behind a wall at step {} (t = {:.4e} s)",
                    s.steps, s.time
                ));
            }
            collapse.judge(s)
        },
    };
    let mut start = f64::NAN;
    let (record, sim) = run_case(
        || {
            let mut sim = scene.build().expect("the standing wave's scene is valid");
            case.initial_state(&mut sim)
                .expect("the potential flow is set");
            let d = sim.diagnostics();
            start = d.kinetic + d.potential + d.elastic;
            sim
        },
        &schedule(end, outputs, None),
        &mut observer,
    );
    let d = sim.diagnostics();
    let dissipation = d.dissipation.unwrap_or_default();
    let energy_change = d.kinetic + d.potential + d.elastic - start;
    let wall_work = d.wall_work.unwrap_or(0.0);
    let body_force_work = d.body_force_work.unwrap_or(0.0);
    let budget = Budget {
        energy_change,
        wall_work,
        body_force_work,
        viscous: dissipation.viscous,
        hourglass: dissipation.hourglass,
        shifting: dissipation.shifting,
        density_diffusion: dissipation.density_diffusion,
        time_integration: energy_change - wall_work - body_force_work + dissipation.total(),
    };
    let f = fit(&samples);
    let late_offset = samples
        .iter()
        .filter(|s| s.0 >= 0.8 * end)
        .fold(f64::NAN, |m, s| m.max(s.1.abs()));
    // the damping against the fluid's viscous theory, for the inviscid run too: its ratio is
    // the scheme's own damping in units of the fluid's
    let reference = StandingWave { nu: NU, ..case };
    let [frequency_error, _, first_peak_error] = measures(&reference, &f);
    WaveRun {
        case,
        variant,
        frequency_error,
        damping_ratio: f.decay_rate / reference.decay_rate(),
        first_peak_error,
        late_offset,
        fit: f,
        budget,
        run: record,
        samples,
    }
}

impl WaveRun {
    /// `x` if the run completed, NaN (which fails every gate) if it stopped.
    pub fn judged(&self, x: f64) -> f64 {
        if self.run.completed() {
            x
        } else {
            f64::NAN
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<WaveRun>,
}

impl Runs {
    /// The recommended scheme's runs, coarse to fine.
    pub fn refinement(&self, cfg: &Config) -> Vec<&WaveRun> {
        cfg.resolutions
            .iter()
            .filter_map(|&n| {
                self.runs
                    .iter()
                    .find(|r| r.case.n == n && r.variant == "recommended")
            })
            .collect()
    }

    /// Every variant's run at the variant resolution.
    pub fn variants(&self, cfg: &Config) -> Vec<&WaveRun> {
        variants()
            .iter()
            .filter_map(|v| {
                self.runs
                    .iter()
                    .find(|r| r.case.n == cfg.variant_resolution && r.variant == v.label)
            })
            .collect()
    }
}

pub struct StandingWaveStudy;

impl Study for StandingWaveStudy {
    const NAME: &'static str = "standing_wave";
    const ABOUT: &'static str =
        "a standing gravity wave in a closed tank over 20 periods (50 with --full): frequency against linear theory, damping against viscous theory, what drains it";
    const TITLE: &'static str = "A standing gravity wave over many periods";
    const SUMMARY: &'static str = "The first sloshing mode of water 0.5 m deep in a 1 m tank \
        between free-slip walls (kh = π/2), amplitude a = 1 cm, viscous (ν = 1e-3 m²/s), \
        started flat with the potential flow's velocity. Linear theory gives its frequency \
        exactly, ω² = gk tanh kh, and viscous theory its damping, e^{−2νk²t}: a long run with \
        an answer. The horizontal centre of mass, which linear theory puts at \
        −2a sin(ωt) e^{−γt} / (k²Lh) from the middle, gives the frequency (its zero crossings) \
        and the damping (its peaks). The recommended scheme at three resolutions, then at the \
        middle one inviscid (the scheme's own damping), on still water (the column's own \
        motion), with the density diffusion's hydrostatic form, with the hourglass control's \
        adjoint form, the paper's scheme, and each stabiliser off in turn, each with its \
        energy budget. The wave tuned no default: every gate is \
        held out.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        let (resolutions, variant_resolution, periods) = match level {
            Level::Quick => (vec![6.0, 8.0, 10.0], 8.0, 5.0),
            // 20 periods by default (the report's time; the recommended scheme's wave is
            // gone within ten), issue #47's 50 with --full
            Level::Default => (vec![8.0, 12.0, 16.0], 12.0, 20.0),
            Level::Full => (vec![8.0, 12.0, 16.0], 12.0, 50.0),
        };
        Config {
            resolutions,
            variant_resolution,
            periods,
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let d = Discretisation::scene_defaults();
        let with = |n, v: &Variant| StandingWave {
            stabilisers: v.stabilisers,
            nu: v.nu,
            amplitude: v.amplitude,
            energy_budget: true,
            ..StandingWave::study(n, &d)
        };
        let all = variants();
        let mut jobs: Vec<(StandingWave, &'static str)> = cfg
            .resolutions
            .iter()
            .map(|&n| (with(n, &all[0]), all[0].label))
            .collect();
        // the recommended scheme's run at the variant resolution is one of the refinement's
        for v in &all[1..] {
            jobs.push((with(cfg.variant_resolution, v), v.label));
        }
        let runs = jobs
            .into_par_iter()
            .map(|(case, label)| {
                let r = run(case, label, cfg.periods);
                progress(&format!("{label}, h/dx = {}: {}", case.n, r.run.summary()));
                r
            })
            .collect();
        Runs { runs }
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let rs = runs.refinement(cfg);
        let complete = rs.len() == cfg.resolutions.len() && rs.iter().all(|r| r.run.completed());
        let middle = rs
            .get(rs.len() / 2)
            .map_or(f64::NAN, |r| r.judged(r.frequency_error));
        let errors: Vec<f64> = rs.iter().map(|r| r.judged(r.frequency_error)).collect();
        // converging: each refinement lowers the error (NaN, a failed run, fails)
        let converging =
            errors.len() == cfg.resolutions.len() && errors.windows(2).all(|w| w[1] < w[0]);
        let ratios: Vec<f64> = rs.iter().map(|r| r.judged(r.damping_ratio)).collect();
        // the damping's worst factor from viscous theory, above or below (a wave that grows
        // has a negative ratio: infinitely far)
        let factor = worst(ratios.iter().map(|&q| {
            if q > 0.0 {
                q.max(1.0 / q)
            } else if q.is_nan() {
                f64::NAN
            } else {
                f64::INFINITY
            }
        }));
        vec![
            Gate::at_least(
                format!(
                    "{} periods complete at every resolution (1 = yes)",
                    cfg.periods
                ),
                f64::from(u8::from(complete)),
                1.0,
            ),
            Gate::at_least(
                format!(
                    "the wave lives the whole run: the periods measured (peaks above \
                     {NOISE_FLOOR} of the first) over the run's, every resolution"
                ),
                least(
                    rs.iter()
                        .map(|r| r.judged(r.fit.measured_until / (cfg.periods * period()))),
                ),
                1.0 - 1.0 / cfg.periods,
            ),
            Gate::at_most(
                format!(
                    "|ω_h/ω − 1| at the middle resolution, h/dx = {}",
                    cfg.resolutions[cfg.resolutions.len() / 2]
                ),
                middle,
                FREQUENCY_LIMIT,
            ),
            Gate::at_least(
                "the frequency error falls at each refinement (1 = yes)",
                f64::from(u8::from(converging)),
                1.0,
            ),
            Gate::at_most(
                "the damping's factor from viscous theory, max(γ_h/γ, γ/γ_h), every resolution",
                factor,
                DAMPING_FACTOR,
            ),
            Gate::at_most(
                "never growing: the last fifth's mean peak over the first fifth's, every resolution",
                worst(rs.iter().map(|r| r.judged(r.fit.late_over_early))),
                1.0,
            ),
        ]
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        let reference = StandingWave::study(cfg.resolutions[0], &Discretisation::scene_defaults());
        let mut b = format!(
            "## Setup\n\nL = {LENGTH} m, h = {DEPTH} m, a = {AMPLITUDE} m, g = {G} m/s², \
             ρ₀ = {RHO0} kg/m³, ν = {NU} m²/s, c₀ = 10√(gh) = {} m/s; ω = {} rad/s (T = {} s), \
             γ = 2νk² = {} 1/s (viscous theory's amplitude after {} periods: {}); linear MLS \
             W_V, cubic spline, h = 1.3 dx, dummy free-slip walls, lumped mass, CFL 0.2, \
             {OUTPUTS_PER_PERIOD} outputs a period. The fluid starts on the square lattice, \
             flat, in the weakly compressible fluid's own hydrostatic equilibrium (dp/dz = −ρg with eq. 16's \
             ρ(p)), with u = ∇φ of linear theory at the phase of zero \
             elevation. ω_h is π times the half periods between the first and last zero \
             crossing of x̄ − L/2 over their time; γ_h the slope of a least-squares line through \
             ln |peak|; a record is read up to its first peak below {NOISE_FLOOR} of the first \
             (past it the wave is gone and the crossings are the particles' noise), and the \
             table says until when. γ_h/γ is against the fluid's ν for every run, the inviscid \
             one included. The budget's terms are over the wave's energy ρga²L/4 = {} J/m: \
             each term's share of the energy it took out, the walls' work, and what is left, \
             the time integration's. A run that stopped is read to where it stopped (its status \
             says when); the gates take only the runs that completed.\n\n",
            fmt_num(crate::cases::standing_wave::c0()),
            fmt_num(omega()),
            fmt_num(period()),
            fmt_num(reference.decay_rate()),
            cfg.periods,
            fmt_num((-reference.decay_rate() * cfg.periods * period()).exp()),
            fmt_num(wave_energy()),
        );
        b += "## The recommended scheme under refinement\n\n";
        b += &table(&runs.refinement(cfg));
        b += &format!(
            "\n## The scheme's parts at h/dx = {}\n\n",
            cfg.variant_resolution
        );
        b += &table(&runs.variants(cfg));
        b += &format!(
            "\nLinear theory's first peak of |x̄ − L/2| is {} m.\n",
            fmt_num(exact_first_peak(&reference))
        );
        b
    }

    fn plots(cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let t = period();
        let offsets = |rs: &[&WaveRun]| -> Vec<Curve> {
            rs.iter()
                .map(|r| Curve {
                    label: format!("{}, h/dx = {}", r.variant, r.case.n),
                    points: r.samples.iter().map(|&(s, y)| (s / t, y)).collect(),
                    dots: false,
                })
                .collect()
        };
        let envelope = |rs: &[&WaveRun]| -> Vec<Curve> {
            // still water's peaks start at round-off: its table row says what it reaches
            let mut curves: Vec<Curve> = rs
                .iter()
                .filter(|r| r.case.amplitude > 0.0)
                .map(|r| Curve {
                    label: format!("{}, h/dx = {}", r.variant, r.case.n),
                    points: crossings_and_peaks(&r.samples)
                        .1
                        .iter()
                        .map(|&(s, p)| (s / t, p))
                        .collect(),
                    dots: true,
                })
                .collect();
            let exact = StandingWave::study(cfg.resolutions[0], &Discretisation::scene_defaults());
            let a0 = exact_first_peak(&exact);
            curves.push(Curve {
                label: format!("viscous theory, ν = {NU} m²/s"),
                points: (0..=(cfg.periods as usize))
                    .map(|j| {
                        let s = j as f64 * t;
                        (j as f64, a0 * (-exact.decay_rate() * s).exp())
                    })
                    .collect(),
                dots: false,
            });
            curves
        };
        let xy = |stem: &str, title: &str, y_label: &str, curves, log_y| {
            Plot::Xy(XyPlot {
                stem: stem.into(),
                title: title.into(),
                x_label: "periods".into(),
                y_label: y_label.into(),
                curves,
                log_y,
                equal_aspect: false,
            })
        };
        let (refinement, variants) = (runs.refinement(cfg), runs.variants(cfg));
        vec![
            xy(
                "envelope_refinement",
                "the recommended scheme: |x̄ − L/2| at each peak",
                "peak |x - L/2| (m)",
                envelope(&refinement),
                true,
            ),
            xy(
                "envelope_variants",
                &format!(
                    "each part of the scheme, h/dx = {}: |x̄ − L/2| at each peak",
                    cfg.variant_resolution
                ),
                "peak |x - L/2| (m)",
                envelope(&variants),
                true,
            ),
            xy(
                "offset_refinement",
                "the recommended scheme: x̄ − L/2",
                "x - L/2 (m)",
                offsets(&refinement),
                false,
            ),
        ]
    }
}

/// The table of `rs`: status, the fit, the measures, the budget over the wave's energy, each
/// to where the run stopped.
fn table(rs: &[&WaveRun]) -> String {
    let mut t = Table::new([
        "variant",
        "h/dx",
        "particles",
        "steps",
        "status",
        "periods measured",
        "ω_h/ω − 1",
        "γ_h/γ",
        "|A₁/A − 1|",
        "late / early",
        "max |x̄ − L/2|, last fifth (m)",
        "ΔE",
        "walls' work",
        "body force's",
        "viscous",
        "hourglass",
        "shift",
        "δ-SPH",
        "time integration",
    ]);
    let e = wave_energy();
    for r in rs {
        // a run that stopped has its budget to that step (its status says where), unless
        // its state is no longer finite
        let b = &r.budget;
        let readable = [b.energy_change, b.wall_work, b.time_integration]
            .iter()
            .all(|x| x.is_finite());
        let share = |x: f64| {
            if readable {
                fmt_num(x / e)
            } else {
                "—".into()
            }
        };
        let signed = r.fit.omega / omega() - 1.0;
        t.row([
            r.variant.to_string(),
            fmt_num(r.case.n),
            r.run.particles.to_string(),
            r.run.steps.to_string(),
            r.run.status(),
            fmt_num(r.fit.measured_until / period()),
            fmt_num(signed),
            fmt_num(r.damping_ratio),
            fmt_num(r.first_peak_error),
            fmt_num(r.fit.late_over_early),
            fmt_num(r.late_offset),
            share(r.budget.energy_change),
            share(r.budget.wall_work),
            share(r.budget.body_force_work),
            share(r.budget.viscous),
            share(r.budget.hourglass),
            share(r.budget.shifting),
            share(r.budget.density_diffusion),
            share(r.budget.time_integration),
        ]);
    }
    t.to_markdown()
}
