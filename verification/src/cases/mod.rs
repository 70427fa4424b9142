//! Verification cases: scene builders with their metrics and exact solutions. The same case
//! serves `cargo test` gates, the convergence studies, the report and the benchmarks.
//!
//! A case ([`Case`]) builds its scene at a resolution, names its reference ([`Reference`]) and
//! measures its quantities at each output ([`Measurer`]); [`catalogue`] lists the cases that
//! the stability map and `galsph compare` run by name. Studies, `compare`, the map and the
//! tests import cases, never the reverse.

pub mod acoustic_box;
pub mod catalogue;
pub mod channel;
pub mod cloud;
pub mod dam_break;
pub mod drop_impact;
pub mod elliptical_drop;
pub mod hydrostatic;
pub mod inclined_tank;
pub mod indicator;
pub mod mould_filling;
pub mod rotation;
pub mod standing_wave;
pub mod surface_quadrature;
pub mod taylor_green;
pub mod uniform_pressure;

pub use catalogue::{CaseKind, Discretisation, Setting};

use galsph::approx::ApproxKind;
use galsph::method::{ArtificialViscosity, BulkViscosity, Stabilisers};
use galsph::physics::NegativePressure;
use galsph::scene::{MethodSection, Scene};
use galsph::simulation::{Safeguards, Simulation};

/// What a case's error is measured against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// An exact solution of the equations the scheme discretises.
    Exact,
    /// A laboratory experiment (data under `references/`).
    Experiment,
    /// None: each run is held against the same variant's finest run.
    SelfConvergence,
}

/// A verification case at one resolution: its scene, the flow speed its sound speed is set
/// against, and what it measures.
pub trait Case {
    /// The case's scene, run to `end_time` (s) where the scene depends on it.
    fn scene(&self, end_time: f64) -> Scene;
    /// The case's flow speed U (m/s): the stability map's sound-speed knob is c₀ / U.
    fn flow_speed(&self) -> f64;
    /// A measurer for a run that starts from `start` (the built simulation at t = 0).
    fn measurer(&self, start: &Simulation) -> Box<dyn Measurer + '_>;
    /// Sets what the scene cannot say of the state at t = 0 on the built simulation (the
    /// rotating flows' exact pressure); nothing by default.
    fn initial_state(&self, _sim: &mut Simulation) -> Result<(), String> {
        Ok(())
    }
}

/// What a case records of a run: [`Measurer::output`] at t = 0, every output time and the end,
/// then [`Measurer::finish`] with the final state.
pub trait Measurer {
    fn output(&mut self, sim: &Simulation);
    /// The error measures at the end, in the order of [`CaseKind::measures`] (only when the run
    /// `completed`), and, for a self-converging case, each measure's quantity at every output.
    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured;
}

/// The measurer of a self-converging case: `quantities` of the state at every output, one
/// series per measure, and no end measures (the error is taken against the finest run).
pub struct Series<F> {
    quantities: F,
    series: [Vec<f64>; 3],
}

impl<F: Fn(&Simulation) -> [f64; 3]> Series<F> {
    pub fn new(quantities: F) -> Self {
        Self {
            quantities,
            series: Default::default(),
        }
    }
}

impl<F: Fn(&Simulation) -> [f64; 3]> Measurer for Series<F> {
    fn output(&mut self, sim: &Simulation) {
        for (v, x) in self.series.iter_mut().zip((self.quantities)(sim)) {
            v.push(x);
        }
    }

    fn finish(self: Box<Self>, _sim: &Simulation, _completed: bool) -> Measured {
        Measured {
            measures: Vec::new(),
            series: self.series.into(),
        }
    }
}

/// A case's measures of one run.
#[derive(Clone, Debug, Default)]
pub struct Measured {
    pub measures: Vec<(&'static str, f64)>,
    /// The self-converging cases' quantities at every output, by measure (empty otherwise).
    pub series: Vec<Vec<f64>>,
}

/// Monaghan's artificial viscosity α of the configuration the studies gated on before the
/// recommended scheme (the paper's scheme plus α, with the wall clearance constraint), shown in
/// their variant rows.
pub const STABILISER_ALPHA: f64 = 0.1;

/// b of the linear bulk viscosity when the recommended scheme had it (until the tuning study
/// chose b = 0, `reports/tuning/`): a variant of the studies and of `galsph compare`.
pub const FORMER_BULK_VISCOSITY: f64 = 0.03;

/// The stabilisation of a study run: its stabilisers (the solver's one typed set,
/// [`galsph::method::Stabilisers`]) and the wall-clearance safeguard
/// (`safeguards.wall_clearance`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stabilisation {
    pub stabilisers: Stabilisers,
    pub clearance: bool,
}

impl Stabilisation {
    /// What a scene gets when it names no stabiliser: the recommended scheme, clearance off.
    pub fn recommended() -> Self {
        Self {
            stabilisers: Stabilisers::recommended(),
            clearance: Safeguards::default().wall_clearance,
        }
    }

    /// The paper's scheme: no stabiliser, tension kept, clearance off.
    pub fn paper() -> Self {
        Self {
            stabilisers: Stabilisers::paper(),
            ..Self::recommended()
        }
    }

    /// The same, with `change` made to the stabilisers.
    pub fn with(mut self, change: impl FnOnce(&mut Stabilisers)) -> Self {
        change(&mut self.stabilisers);
        self
    }

    /// The same, with the hourglass control (if on) in its adjoint form
    /// (`method.hourglass_form = "adjoint"`), whose work is never positive.
    pub fn adjoint_hourglass(self) -> Self {
        self.with(|s| {
            if let Some(h) = s.hourglass.as_mut() {
                h.form = galsph::physics::HourglassForm::Adjoint;
            }
        })
    }

    /// The paper's scheme with Monaghan's α = [`STABILISER_ALPHA`].
    pub fn paper_alpha() -> Self {
        Self::paper().with(|s| {
            s.artificial_viscosity = Some(ArtificialViscosity {
                alpha: STABILISER_ALPHA,
            })
        })
    }

    /// The configuration the studies were gated on before the recommended scheme: the paper's
    /// scheme with Monaghan's α = [`STABILISER_ALPHA`] and the wall clearance constraint.
    pub fn former() -> Self {
        Self {
            clearance: true,
            ..Self::paper_alpha()
        }
    }

    /// The configurations the studies compare with the recommended one: the paper's scheme,
    /// alone and with the former configuration's α (without and with the clearance
    /// constraint), the recommended scheme less each of its stabilisers, and with the linear
    /// bulk viscosity at its former default [`FORMER_BULK_VISCOSITY`].
    pub fn comparisons() -> [Self; 7] {
        let rec = Self::recommended();
        [
            Self::paper(),
            Self::paper_alpha(),
            Self::former(),
            rec.with(|s| s.hourglass = None),
            rec.with(|s| s.shifting = None),
            rec.with(|s| s.density_diffusion = None),
            rec.with(|s| {
                s.bulk_viscosity = Some(BulkViscosity {
                    b: FORMER_BULK_VISCOSITY,
                })
            }),
        ]
    }

    /// `method` with every stabiliser key set from these stabilisers.
    pub fn apply(&self, method: MethodSection) -> MethodSection {
        method.with_stabilisers(&self.stabilisers)
    }

    /// The scene's safeguards: the defaults, with the wall clearance as given.
    pub fn safeguards(&self) -> Safeguards {
        Safeguards {
            wall_clearance: self.clearance,
            ..Safeguards::default()
        }
    }

    /// A short name: "recommended", "paper", or the stabilisers that are on.
    pub fn label(&self) -> String {
        if *self == Self::recommended() {
            return "recommended".into();
        }
        if *self == Self::paper() {
            return "paper".into();
        }
        let s = &self.stabilisers;
        let mut parts = Vec::new();
        for (name, value) in [
            ("α", s.alpha()),
            ("β", s.beta()),
            ("A", s.shift()),
            ("δ", s.delta()),
            ("b", s.bulk()),
        ] {
            if value > 0.0 {
                parts.push(format!("{name} = {value}"));
            }
        }
        if let Some(x) = s
            .shifting
            .filter(|x| x.region != galsph::method::DEFAULT_SHIFTING_REGION)
        {
            parts.push(format!("surface region {} dx", x.region));
        }
        if s.hourglass
            .is_some_and(|h| h.form == galsph::physics::HourglassForm::Adjoint)
        {
            parts.push("adjoint hourglass form".into());
        }
        if s.negative_pressure == NegativePressure::Clip {
            parts.push("tension clipped".into());
        }
        if self.clearance {
            parts.push("clearance".into());
        }
        if parts.is_empty() {
            "none".into()
        } else {
            parts.join(", ")
        }
    }
}

/// Written as each coefficient's scene value (0 when off), as the studies' `metrics.json` has it.
impl serde::Serialize for Stabilisation {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        #[derive(serde::Serialize)]
        struct Keys {
            alpha: f64,
            hourglass: f64,
            shifting: f64,
            delta: f64,
            bulk: f64,
            negative_pressure: NegativePressure,
            clearance: bool,
            /// The shift's surface region (lattice spacings) where it is not the default.
            #[serde(skip_serializing_if = "Option::is_none")]
            shifting_region: Option<f64>,
            /// The hourglass control's form where it is not the pair form.
            #[serde(skip_serializing_if = "Option::is_none")]
            hourglass_form: Option<galsph::physics::HourglassForm>,
        }
        let s = &self.stabilisers;
        Keys {
            alpha: s.alpha(),
            hourglass: s.beta(),
            shifting: s.shift(),
            delta: s.delta(),
            bulk: s.bulk(),
            negative_pressure: s.negative_pressure,
            clearance: self.clearance,
            shifting_region: s
                .shifting
                .map(|x| x.region)
                .filter(|&r| r != galsph::method::DEFAULT_SHIFTING_REGION),
            hourglass_form: s
                .hourglass
                .map(|x| x.form)
                .filter(|&f| f != galsph::physics::HourglassForm::Pair),
        }
        .serialize(serializer)
    }
}

/// h/dx of the studies: 1.3 for the kernels of support 2h, 1.0 for those of support 3h
/// (quintic spline, truncated Gaussian), about the same neighbour count for both; quadratic MLS
/// needs a wider support for non-singular rows at a free surface (3 dx,
/// [`galsph::scene::min_support_dx`]): 1.6 and 1.1.
pub fn h_over_dx(kernel: galsph::kernel::KernelKind, approximation: ApproxKind) -> f64 {
    match (
        kernel.support() >= 3.0,
        approximation == ApproxKind::MlsQuadratic,
    ) {
        (false, false) => 1.3,
        (false, true) => 1.6,
        (true, false) => 1.0,
        (true, true) => 1.1,
    }
}
