//! The mass-matrix study: standing acoustic waves in a box ([`AcousticBox`]) with each mass
//! treatment (lumped, row-sum, consistent, mixed at several α) for linear MLS, and symmetric
//! SPH beside it, with the cubic spline and Wendland C2. It measures each mode's phase error
//! ω/(c₀k) − 1 and damping against k·dx, compares the phase error with the lattice analysis of
//! the case module, fits its order under refinement at a fixed mode, and shows the spectrum of
//! the consistent matrix on the coarsest box.

use crate::cases::acoustic_box::{AcousticBox, Oscillation, Probe};
use crate::cases::Stabilisation;
use crate::report::{fit_order, fmt_num, Curve, Gate, Level, LogLogPlot, Plot, Series, XyPlot};
use crate::runner::{run_case, schedule, Hooks, RunRecord};
use crate::studies::{Progress, Study};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use rayon::prelude::*;
use serde::Serialize;

/// One discretisation of the study.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Variant {
    pub approximation: ApproxKind,
    pub kernel: KernelKind,
    pub mass: MassTreatment,
    /// The paper's scheme (inviscid, no stabiliser) or the recommended one.
    pub recommended: bool,
    /// The walled box, or the periodic one ([`AcousticBox::walls`]).
    pub walls: bool,
}

impl Variant {
    fn label(&self) -> String {
        let approx = match self.approximation {
            ApproxKind::SymmetricSph => "symmetric SPH",
            _ => "MLS W_V",
        };
        format!(
            "{approx} · {} · {}{}{}",
            self.kernel.name(),
            self.mass.name(),
            if self.recommended {
                " · recommended scheme"
            } else {
                ""
            },
            if self.walls { " · walled box" } else { "" }
        )
    }

    fn case(&self, cells: usize, mode: usize) -> AcousticBox {
        AcousticBox {
            kernel: self.kernel,
            approximation: self.approximation,
            weighting: WeightingKind::Volume,
            mass: self.mass,
            stabilisers: if self.recommended {
                Stabilisation::recommended()
            } else {
                Stabilisation::paper()
            },
            walls: self.walls,
            ..AcousticBox::new(cells, mode)
        }
    }

    /// The reference discretisation of the gates: MLS W_V, cubic spline, lumped, paper's scheme.
    fn is_reference(&self) -> bool {
        *self == reference()
    }
}

fn reference() -> Variant {
    Variant {
        approximation: ApproxKind::MlsLinear,
        kernel: KernelKind::CubicSpline,
        mass: MassTreatment::Lumped,
        recommended: false,
        walls: false,
    }
}

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// L/dx of the refinement at mode `refinement_mode`, coarsest first.
    pub cells: Vec<usize>,
    pub refinement_mode: usize,
    /// The modes run at the middle resolution.
    pub modes: Vec<usize>,
    pub periods: f64,
    pub variants: Vec<Variant>,
    /// L/dx of the box whose consistent matrix's spectrum is shown.
    pub spectrum_cells: usize,
}

impl Config {
    fn middle(&self) -> usize {
        self.cells[self.cells.len() / 2]
    }
}

/// One run.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    pub variant: Variant,
    pub cells: usize,
    pub mode: usize,
    pub kdx: f64,
    pub run: RunRecord,
    pub oscillation: Option<Oscillation>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<Run>,
    /// Per kernel, the generalised eigenvalues λ of m v = λ M v (consistent against lumped) on
    /// the periodic box, ascending.
    pub spectra: Vec<Spectrum>,
}

/// The consistent matrix's spectrum with one kernel.
#[derive(Clone, Debug, Serialize)]
pub struct Spectrum {
    pub kernel: KernelKind,
    pub eigenvalues: Vec<f64>,
    /// N̂² at the lattice's checkerboard k·dx = (π, π) (linear MLS): the symbol of m over M
    /// that the lattice analysis gives its particle-scale mode.
    pub checkerboard_symbol: f64,
}

pub struct MassMatrix;

fn masses(full_set: bool) -> Vec<MassTreatment> {
    if full_set {
        vec![
            MassTreatment::Lumped,
            MassTreatment::RowSum,
            MassTreatment::Consistent,
            MassTreatment::Mixed(0.25),
            MassTreatment::Mixed(0.5),
            MassTreatment::Mixed(0.75),
        ]
    } else {
        vec![
            MassTreatment::Lumped,
            MassTreatment::Consistent,
            MassTreatment::Mixed(0.5),
        ]
    }
}

/// The runs of variant `v` at the refinement mode, coarsest first.
fn refinement<'a>(cfg: &Config, runs: &'a Runs, v: &Variant) -> Vec<&'a Run> {
    cfg.cells
        .iter()
        .filter_map(|&c| {
            runs.runs
                .iter()
                .find(|r| r.variant == *v && r.cells == c && r.mode == cfg.refinement_mode)
        })
        .collect()
}

fn run_one(variant: Variant, cells: usize, mode: usize, periods: f64) -> Run {
    let case = AcousticBox {
        periods,
        ..variant.case(cells, mode)
    };
    let mut probe = Probe {
        case: &case,
        samples: Vec::new(),
    };
    let (run, sim) = run_case(
        || {
            case.scene()
                .build()
                .expect("the acoustic box is a valid scene")
        },
        &schedule(case.end_time(), 1, None),
        &mut Hooks {
            output: |_: &galsph::simulation::Simulation| Ok(()),
            step: |s: &galsph::simulation::Simulation, _| probe.record(s),
        },
    );
    let oscillation = if run.completed() {
        probe.finish(&sim)
    } else {
        None
    };
    Run {
        variant,
        cells,
        mode,
        kdx: case.kdx(),
        run,
        oscillation,
    }
}

/// The generalised eigenvalues of (m, M) on the box at `cells`, after one step of the
/// consistent treatment (which forms its shape functions).
fn spectrum(cells: usize, kernel: KernelKind) -> Vec<f64> {
    let case = AcousticBox {
        mass: MassTreatment::Consistent,
        kernel,
        walls: false,
        ..AcousticBox::new(cells, 1)
    };
    let mut sim = case.scene().build().expect("a valid scene");
    if sim.step().is_err() {
        return Vec::new();
    }
    let m = sim.consistent_mass_matrix();
    let n = m.nrows();
    let scale: Vec<f64> = (0..n).map(|i| sim.mass[i].sqrt().recip()).collect();
    let scaled = nalgebra::DMatrix::from_fn(n, n, |i, j| m[(i, j)] * scale[i] * scale[j]);
    let mut eig: Vec<f64> = nalgebra::SymmetricEigen::new(scaled)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    eig.sort_by(f64::total_cmp);
    eig
}

impl Study for MassMatrix {
    const NAME: &'static str = "mass_matrix";
    const ABOUT: &'static str =
        "standing acoustic waves: phase error and damping of each mass matrix against k·dx";
    const TITLE: &'static str = "Mass matrices: the phase speed of standing acoustic waves";
    const SUMMARY: &'static str = "Small standing acoustic waves in a box (periodic, or \
        closed by free-slip walls at x = 0 and L; no gravity, inviscid) oscillate at ω = c₀k in \
        linear theory. Each mass treatment of eq. 30–31 (lumped, row-sum, consistent, and the \
        mixed (1 − α) lumped + α consistent) runs them with linear MLS, beside symmetric SPH, \
        with the cubic spline and Wendland C2. The mode's frequency and damping are fitted to \
        the pressure's projection on cos kx after every step, and the phase error ω/(c₀k) − 1 \
        is held against the lattice analysis of the Galerkin operators (the case module \
        `cases/acoustic_box.rs`), which predicts it from the shape functions' symbols and the \
        leap-frog's own dispersion.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        let quick = level == Level::Quick;
        let (cells, modes) = if quick {
            (vec![16, 32, 64, 128], vec![1, 2, 4])
        } else {
            (vec![32, 64, 128, 256], vec![1, 2, 4, 8])
        };
        let kernels = if quick {
            vec![KernelKind::CubicSpline]
        } else {
            vec![KernelKind::CubicSpline, KernelKind::WendlandC2]
        };
        let mut variants = Vec::new();
        for &kernel in &kernels {
            for mass in masses(!quick) {
                variants.push(Variant {
                    kernel,
                    mass,
                    ..reference()
                });
            }
            variants.push(Variant {
                approximation: ApproxKind::SymmetricSph,
                kernel,
                ..reference()
            });
        }
        for mass in [
            MassTreatment::Lumped,
            MassTreatment::Consistent,
            MassTreatment::Mixed(0.5),
        ] {
            variants.push(Variant {
                recommended: true,
                mass,
                ..reference()
            });
        }
        // the walled box: the same discretisation between free-slip dummy walls
        for recommended in [false, true] {
            variants.push(Variant {
                recommended,
                walls: true,
                ..reference()
            });
        }
        Config {
            cells,
            refinement_mode: 2,
            modes,
            periods: 4.0,
            variants,
            spectrum_cells: 16,
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let middle = cfg.middle();
        let mut jobs = Vec::new();
        for &v in &cfg.variants {
            for &c in &cfg.cells {
                jobs.push((v, c, cfg.refinement_mode));
            }
            for &n in cfg.modes.iter().filter(|&&n| n != cfg.refinement_mode) {
                jobs.push((v, middle, n));
            }
        }
        let runs: Vec<Run> = jobs
            .par_iter()
            .map(|&(v, c, n)| {
                let r = run_one(v, c, n, cfg.periods);
                progress(&format!(
                    "{}, L/dx = {c}, n = {n}: {}",
                    v.label(),
                    match (&r.oscillation, &r.run.failure) {
                        (Some(o), _) => format!(
                            "phase error {:.3e} (predicted {:.3e})",
                            o.phase_error, o.predicted_phase_error
                        ),
                        (None, Some(f)) => format!("failed: {f}"),
                        (None, None) => "no oscillation to fit".into(),
                    }
                ));
                r
            })
            .collect();
        let mut kernels: Vec<KernelKind> = Vec::new();
        for v in &cfg.variants {
            if !kernels.contains(&v.kernel) {
                kernels.push(v.kernel);
            }
        }
        let spectra = kernels
            .into_iter()
            .map(|kernel| {
                let h = crate::cases::h_over_dx(kernel, ApproxKind::MlsLinear);
                let (_, n) = crate::cases::acoustic_box::lattice_symbols_2d(
                    kernel,
                    ApproxKind::MlsLinear,
                    WeightingKind::Volume,
                    h,
                    [std::f64::consts::PI; 2],
                );
                Spectrum {
                    kernel,
                    eigenvalues: spectrum(cfg.spectrum_cells, kernel),
                    checkerboard_symbol: n * n,
                }
            })
            .collect();
        Runs { runs, spectra }
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let mut gates = Vec::new();
        let refinement = |v: &Variant| refinement(cfg, runs, v);
        let phase = |r: &Run| r.oscillation.map_or(f64::NAN, |o| o.phase_error);
        let predicted = |r: &Run| r.oscillation.map_or(f64::NAN, |o| o.predicted_phase_error);
        // the lumped phase error: sign and order as the analysis predicts
        let rows = refinement(&reference());
        let wrong_sign = rows
            .iter()
            .filter(|r| !(phase(r).signum() == predicted(r).signum() && phase(r).is_finite()))
            .count();
        gates.push(Gate::at_most(
            format!(
                "lumped (MLS W_V, cubic spline, paper's scheme): resolutions of the n = {} \
                 refinement whose phase error has another sign than the analysis's",
                cfg.refinement_mode
            ),
            wrong_sign as f64,
            0.0,
        ));
        let kdx: Vec<f64> = rows.iter().map(|r| r.kdx).collect();
        let abs =
            |f: &dyn Fn(&Run) -> f64| -> Vec<f64> { rows.iter().map(|r| f(r).abs()).collect() };
        let (measured_order, _, _) = fit_order(&kdx, &abs(&phase));
        let (predicted_order, _, _) = fit_order(&kdx, &abs(&predicted));
        gates.push(Gate::at_most(
            "lumped: |observed − predicted order| of the phase error in k·dx",
            (measured_order - predicted_order).abs(),
            0.5,
        ));
        let finest = rows.last();
        gates.push(Gate::at_most(
            "lumped: |measured − predicted| / |predicted| phase error at the finest resolution",
            finest.map_or(f64::NAN, |r| {
                ((phase(r) - predicted(r)) / predicted(r)).abs()
            }),
            0.25,
        ));
        // the consistent solve: every step it ran reached its tolerance
        let consistent: Vec<&Run> = runs
            .runs
            .iter()
            .filter(|r| r.variant.mass == MassTreatment::Consistent)
            .collect();
        let solve_failures = consistent
            .iter()
            .filter(|r| {
                r.run.failure.as_deref().is_some_and(|f| {
                    f.contains("consistent mass solve") || f.contains("not positive definite")
                })
            })
            .count();
        gates.push(Gate::at_most(
            format!(
                "consistent runs ({}) stopped by a solve that missed its tolerance ({:.0e}) or \
                 a matrix not positive definite",
                consistent.len(),
                galsph::mass::CONSISTENT_TOLERANCE
            ),
            if consistent.is_empty() {
                f64::NAN
            } else {
                solve_failures as f64
            },
            0.0,
        ));
        // every variant converges
        for v in &cfg.variants {
            let rows = refinement(v);
            let e: Vec<f64> = rows.iter().map(|r| phase(r).abs()).collect();
            let k: Vec<f64> = rows.iter().map(|r| r.kdx).collect();
            let falls = e.len() == cfg.cells.len()
                && e.iter().all(|x| x.is_finite())
                && e.windows(2).all(|w| w[1] < w[0]);
            let (order, _, _) = fit_order(&k, &e);
            gates.push(Gate::at_least(
                format!(
                    "{}: observed order of the phase error under refinement at n = {} (its \
                     error falling at every refinement{})",
                    v.label(),
                    cfg.refinement_mode,
                    if falls { "" } else { ": it does not" }
                ),
                if falls { order } else { f64::NAN },
                1.0,
            ));
        }
        gates
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        let mut s = String::new();
        s += &format!(
            "## Setup\n\nA box of length L = {} m, periodic in x (k = 2nπ/L) or, in the rows \
             marked *walled box*, between free-slip dummy walls at x = 0 and L (k = nπ/L), {} \
             spacings across with periodic y, ρ₀ = {} kg/m³, c₀ = {} m/s, inviscid, no gravity; the \
             initial pressure ε ρ₀ c₀² cos(nπx/L) with ε = {:e}, at rest. Each run lasts {} \
             periods of its mode at the default Courant number. The refinement runs mode n = \
             {} at L/dx = {:?}; the modes {:?} run at L/dx = {}. The predicted error is the \
             lattice analysis at the run's mean Δt (the leap-frog's asin included).\n\n",
            crate::cases::acoustic_box::LENGTH,
            crate::cases::acoustic_box::WIDTH_CELLS,
            crate::cases::acoustic_box::RHO0,
            crate::cases::acoustic_box::C0,
            crate::cases::acoustic_box::EPSILON,
            cfg.periods,
            cfg.refinement_mode,
            cfg.cells,
            cfg.modes,
            cfg.middle()
        );
        s += &format!(
            "## Observed orders\n\nThe phase error's order in k·dx under refinement at n = {} \
             (least squares over the resolutions), measured and as the lattice analysis \
             predicts it:\n\n| variant | observed | predicted |\n|---|---|---|\n",
            cfg.refinement_mode
        );
        for v in &cfg.variants {
            let rows = refinement(cfg, runs, v);
            let k: Vec<f64> = rows.iter().map(|r| r.kdx).collect();
            let of = |f: fn(&Oscillation) -> f64| -> String {
                let e: Vec<f64> = rows
                    .iter()
                    .map(|r| r.oscillation.map_or(f64::NAN, |o| f(&o).abs()))
                    .collect();
                if e.iter().all(|x| x.is_finite()) && !e.is_empty() {
                    format!("{:.2}", fit_order(&k, &e).0)
                } else {
                    "—".into()
                }
            };
            s += &format!(
                "| {} | {} | {} |\n",
                v.label(),
                of(|o| o.phase_error),
                of(|o| o.predicted_phase_error)
            );
        }
        s += "\n## Runs\n\n| variant | L/dx | n | k·dx | phase error | predicted | damping γ/ω | \
              steps | wall (s) | status |\n|---|---|---|---|---|---|---|---|---|---|\n";
        for r in &runs.runs {
            let (pe, pp, d) =
                r.oscillation
                    .map_or(("—".into(), "—".into(), "—".into()), |o| {
                        (
                            fmt_num(o.phase_error),
                            fmt_num(o.predicted_phase_error),
                            fmt_num(o.damping),
                        )
                    });
            s += &format!(
                "| {} | {} | {} | {:.3} | {pe} | {pp} | {d} | {} | {:.1} | {} |\n",
                r.variant.label(),
                r.cells,
                r.mode,
                r.kdx,
                r.run.steps,
                r.run.wall_seconds,
                r.run.status()
            );
        }
        if !runs.spectra.is_empty() {
            s += &format!(
                "\n## The consistent matrix's spectrum\n\nThe generalised eigenvalues of m v = \
                 λ M v on the periodic box at L/dx = {} after one step (linear MLS W_V, its \
                 {} fluid particles), and the lattice analysis's N̂² at the checkerboard k·dx = \
                 (π, π): m = Nᵀ Q N, so λ are the squared singular values of N weighted by the \
                 quadrature, and under the consistent mass a mode of eigenvalue λ is \
                 accelerated 1/λ times harder than under the lumped one. The mixed mass bounds λ \
                 below by 1 − α.\n\n| kernel | smallest λ | largest λ | λ below 1e-2 | N̂²(π, \
                 π) |\n|---|---|---|---|---|\n",
                cfg.spectrum_cells,
                runs.spectra[0].eigenvalues.len()
            );
            for sp in &runs.spectra {
                let e = &sp.eigenvalues;
                s += &format!(
                    "| {} | {} | {} | {} | {} |\n",
                    sp.kernel.name(),
                    e.first().map_or("—".into(), |&x| fmt_num(x)),
                    e.last().map_or("—".into(), |&x| fmt_num(x)),
                    e.iter().filter(|&&l| l < 1e-2).count(),
                    fmt_num(sp.checkerboard_symbol)
                );
            }
        }
        s
    }

    fn plots(cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let middle = cfg.middle();
        let mut series = Vec::new();
        for v in &cfg.variants {
            let points: Vec<(f64, f64)> = runs
                .runs
                .iter()
                .filter(|r| r.variant == *v && r.cells == middle)
                .filter_map(|r| r.oscillation.map(|o| (r.kdx, o.phase_error.abs())))
                .collect();
            if !points.is_empty() {
                series.push(Series {
                    label: v.label(),
                    points,
                    fit: None,
                });
            }
        }
        let predicted: Vec<(f64, f64)> = runs
            .runs
            .iter()
            .filter(|r| r.variant.is_reference() && r.cells == middle)
            .filter_map(|r| {
                r.oscillation
                    .map(|o| (r.kdx, o.predicted_phase_error.abs()))
            })
            .collect();
        series.push(Series {
            label: "lumped MLS, lattice analysis".into(),
            points: predicted,
            fit: None,
        });
        let mut plots = vec![Plot::LogLog(LogLogPlot {
            stem: "phase_error".into(),
            title: format!("Phase error against k·dx (modes at L/dx = {middle})"),
            x_label: "k·dx".into(),
            y_label: "|ω/(c₀k) − 1|".into(),
            series,
        })];
        if runs.spectra.iter().any(|sp| !sp.eigenvalues.is_empty()) {
            plots.push(Plot::Xy(XyPlot {
                stem: "spectrum".into(),
                title: format!(
                    "Consistent mass: eigenvalues of m v = λ M v (periodic box, L/dx = {})",
                    cfg.spectrum_cells
                ),
                x_label: "eigenvalue index".into(),
                y_label: "λ".into(),
                curves: runs
                    .spectra
                    .iter()
                    .map(|sp| Curve {
                        label: sp.kernel.name().into(),
                        points: sp
                            .eigenvalues
                            .iter()
                            .enumerate()
                            .map(|(i, &l)| (i as f64, l.max(1e-16)))
                            .collect(),
                        dots: true,
                    })
                    .collect(),
                log_y: true,
                equal_aspect: false,
            }));
        }
        plots
    }
}
