//! What `galsph compare` runs: the case, its variants (approximation, MLS weighting, kernel,
//! mass matrix, walls, stabiliser), its resolutions, the sound-speed multiples that expose the
//! weakly compressible model's error, and the error targets of the cheapest-variant table.

use crate::cases::Stabilisation;
use crate::cases::{CaseKind, Discretisation, Setting};
use crate::report::Level;
use crate::trial;
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::walls::WallTreatment;
use serde::{Deserialize, Serialize};

/// The stabiliser configurations a comparison can name (`--stabiliser`), each a set of the
/// scene's stabiliser keys ([`Stabilisation`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StabiliserChoice {
    /// The default scheme: hourglass control, shifting and δ-SPH, clearance off.
    Recommended,
    /// The paper's scheme: no stabiliser.
    Paper,
    /// The paper's scheme with Monaghan's α = 0.1.
    PaperAlpha,
    /// The studies' former gate: the paper's scheme, α = 0.1 and the wall clearance constraint.
    Former,
    /// The recommended scheme without its hourglass control.
    NoHourglass,
    /// The recommended scheme without particle shifting.
    NoShifting,
    /// The recommended scheme without δ-SPH density diffusion.
    NoDiffusion,
    /// The recommended scheme with the linear bulk viscosity at its former default
    /// ([`crate::cases::FORMER_BULK_VISCOSITY`]).
    BulkViscosity,
    /// The recommended scheme with a surface region for the shift one lattice spacing deep,
    /// `method.shifting_region = 1` ([`NARROW_SURFACE_REGION`]; the default is Sun et al.'s two).
    NarrowSurfaceRegion,
    /// The recommended scheme with the hourglass control's adjoint form,
    /// `method.hourglass_form = "adjoint"`.
    AdjointHourglass,
}

/// The shift's surface region of [`StabiliserChoice::NarrowSurfaceRegion`] (lattice spacings).
pub const NARROW_SURFACE_REGION: f64 = 1.0;

impl StabiliserChoice {
    pub const ALL: [StabiliserChoice; 10] = [
        StabiliserChoice::Recommended,
        StabiliserChoice::Paper,
        StabiliserChoice::PaperAlpha,
        StabiliserChoice::Former,
        StabiliserChoice::NoHourglass,
        StabiliserChoice::NoShifting,
        StabiliserChoice::NoDiffusion,
        StabiliserChoice::BulkViscosity,
        StabiliserChoice::NarrowSurfaceRegion,
        StabiliserChoice::AdjointHourglass,
    ];

    /// The stabilisers and the clearance of the choice.
    pub fn stabilisers(self) -> Stabilisation {
        let [paper, paper_alpha, former, no_hourglass, no_shifting, no_diffusion, bulk] =
            Stabilisation::comparisons();
        match self {
            StabiliserChoice::Recommended => Stabilisation::recommended(),
            StabiliserChoice::NarrowSurfaceRegion => Stabilisation::recommended().with(|s| {
                if let Some(shifting) = &mut s.shifting {
                    shifting.region = NARROW_SURFACE_REGION;
                }
            }),
            StabiliserChoice::Paper => paper,
            StabiliserChoice::PaperAlpha => paper_alpha,
            StabiliserChoice::Former => former,
            StabiliserChoice::NoHourglass => no_hourglass,
            StabiliserChoice::NoShifting => no_shifting,
            StabiliserChoice::NoDiffusion => no_diffusion,
            StabiliserChoice::BulkViscosity => bulk,
            StabiliserChoice::AdjointHourglass => Stabilisation::recommended().adjoint_hourglass(),
        }
    }
}

/// One line of a comparison: a variant of the case's method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Line {
    /// Approximation, MLS weighting, kernel and walls (the stability map's row).
    pub base: Discretisation,
    pub mass: MassTreatment,
    pub stabiliser: StabiliserChoice,
    /// The Courant number (the scene's default when None): a larger step is part of a
    /// variant's cost, and its error shows what the time discretisation adds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cfl: Option<f64>,
}

impl Line {
    /// The default: linear MLS W_V, cubic spline, dummy walls, lumped mass, recommended scheme.
    pub fn default_for(approximation: ApproxKind) -> Self {
        Self {
            base: Discretisation {
                approximation,
                weighting: WeightingKind::Volume,
                kernel: KernelKind::CubicSpline,
                walls: WallTreatment::Dummy,
            },
            mass: MassTreatment::Lumped,
            stabiliser: StabiliserChoice::Recommended,
            cfl: None,
        }
    }

    /// "MLS W_V · cubic spline · dummy", with the mass matrix and stabiliser when they are not
    /// the defaults.
    pub fn label(&self, case: CaseKind) -> String {
        let mut label = self.base.label(case);
        if self.mass != MassTreatment::Lumped {
            label += &format!(" · {} mass", self.mass.name());
        }
        if self.stabiliser != StabiliserChoice::Recommended {
            label += &format!(" · {}", galsph::scene::scene_name(&self.stabiliser));
        }
        if let Some(cfl) = self.cfl {
            label += &format!(" · CFL {cfl}");
        }
        label
    }

    /// The trial knobs that turn the case's scene into this variant's.
    pub fn knobs(&self) -> trial::Knobs {
        trial::Knobs {
            mass: Some(self.mass),
            stabilisers: Some(self.stabiliser.stabilisers()),
            cfl: self.cfl,
            ..trial::Knobs::default()
        }
    }
}

/// The axes a user can give (`--approx`, `--weighting`, `--kernel`, `--mass`, `--walls`,
/// `--stabiliser`, `--cfl`); an empty axis takes the default variant's value.
#[derive(Clone, Debug, Default)]
pub struct Axes {
    pub approximations: Vec<ApproxKind>,
    pub weightings: Vec<WeightingKind>,
    pub kernels: Vec<KernelKind>,
    pub masses: Vec<MassTreatment>,
    pub walls: Vec<WallTreatment>,
    pub stabilisers: Vec<StabiliserChoice>,
    /// Courant numbers (the scene's default where empty).
    pub cfls: Vec<f64>,
}

impl Axes {
    pub fn is_empty(&self) -> bool {
        self.approximations.is_empty()
            && self.weightings.is_empty()
            && self.kernels.is_empty()
            && self.masses.is_empty()
            && self.walls.is_empty()
            && self.stabilisers.is_empty()
            && self.cfls.is_empty()
    }

    /// Every combination of the given values (the default's where an axis is empty). The MLS
    /// weighting applies to MLS only, and walls not to the drop: combinations that differ only
    /// there are one variant.
    pub fn combinations(&self, case: CaseKind) -> Vec<Line> {
        let d = Line::default_for(ApproxKind::MlsLinear);
        fn or<T: Copy>(v: &[T], x: T) -> Vec<T> {
            if v.is_empty() {
                vec![x]
            } else {
                v.to_vec()
            }
        }
        let cfls: Vec<Option<f64>> = self.cfls.iter().map(|&c| Some(c)).collect();
        let mut out: Vec<Line> = Vec::new();
        for &approximation in &or(&self.approximations, d.base.approximation) {
            for &weighting in &or(&self.weightings, d.base.weighting) {
                for &kernel in &or(&self.kernels, d.base.kernel) {
                    for &walls in &or(&self.walls, d.base.walls) {
                        for &mass in &or(&self.masses, d.mass) {
                            let stabilisers = or(&self.stabilisers, d.stabiliser);
                            let cfls = or(&cfls, None);
                            let pairs = stabilisers
                                .iter()
                                .flat_map(|&s| cfls.iter().map(move |&c| (s, c)));
                            for (stabiliser, cfl) in pairs {
                                let mls = matches!(
                                    approximation,
                                    ApproxKind::MlsLinear | ApproxKind::MlsQuadratic
                                );
                                let v = Line {
                                    base: Discretisation {
                                        approximation,
                                        weighting: if mls { weighting } else { d.base.weighting },
                                        kernel,
                                        walls: if case.has_walls() {
                                            walls
                                        } else {
                                            d.base.walls
                                        },
                                    },
                                    mass,
                                    stabiliser,
                                    cfl,
                                };
                                if !out.contains(&v) {
                                    out.push(v);
                                }
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

/// The variants a comparison runs when no axis is given: the classic-SPH baseline (the
/// symmetric form SPH codes run), every approximation of the Galerkin form, the MLS weighting,
/// a second kernel, the row-sum and mixed (α = 0.5) masses and the paper's scheme; with `full`, the other kernels,
/// the stabilisers one at a time and the paper's particle walls too.
pub fn default_variants(case: CaseKind, full: bool) -> Vec<Line> {
    use ApproxKind::*;
    let base = Line::default_for(MlsLinear);
    let with_base = |f: &dyn Fn(&mut Discretisation)| {
        let mut v = base;
        f(&mut v.base);
        v
    };
    let mut out = vec![
        base,
        Line::default_for(SymmetricSph),
        Line::default_for(ClassicSph),
        Line::default_for(CorrectedSph),
        Line::default_for(MlsQuadratic),
        with_base(&|b| b.weighting = WeightingKind::Kernel),
        with_base(&|b| b.kernel = KernelKind::WendlandC2),
        Line {
            mass: MassTreatment::RowSum,
            ..base
        },
        Line {
            mass: MassTreatment::Mixed(0.5),
            ..base
        },
        Line {
            stabiliser: StabiliserChoice::Paper,
            ..base
        },
    ];
    if full {
        for kernel in [
            KernelKind::QuinticSpline,
            KernelKind::WendlandC4,
            KernelKind::TruncatedGaussian,
        ] {
            out.push(with_base(&|b| b.kernel = kernel));
        }
        out.push(Line {
            stabiliser: StabiliserChoice::Paper,
            ..Line::default_for(SymmetricSph)
        });
        for stabiliser in [
            StabiliserChoice::Former,
            StabiliserChoice::NoHourglass,
            StabiliserChoice::NoShifting,
            StabiliserChoice::NoDiffusion,
            StabiliserChoice::BulkViscosity,
        ] {
            out.push(Line { stabiliser, ..base });
        }
        if case.has_walls() {
            out.push(with_base(&|b| b.walls = WallTreatment::Particle));
        }
    }
    out
}

/// A comparison: a case, its variants and resolutions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    pub case: CaseKind,
    pub variants: Vec<Line>,
    /// The case's resolutions, coarse to fine: dx (m) for the drop, H/dx for the column, a/dx
    /// for the dam break.
    pub resolutions: Vec<f64>,
    /// c₀ multiples at which the finest resolution runs again (besides 1).
    pub c0_multiples: Vec<f64>,
    /// How many of the first variants run the c₀ multiples (all of them when None): the
    /// model's error is the model's, not a variant's, so a quick comparison measures it on
    /// the first few.
    pub c0_variants: Option<usize>,
    /// Simulated time of every run (s).
    pub end_time: f64,
    /// The error measure ([`CaseKind::measures`]; the case's first when None).
    pub measure: Option<String>,
    /// Error targets of the cheapest-variant table, in the case's error measure.
    pub targets: Vec<f64>,
}

impl Plan {
    /// The case at `level`'s resolutions with `variants`: the quick level is what the default
    /// `galsph report` and the tests run, the default level what `galsph compare` runs.
    pub fn new(case: CaseKind, level: Level, variants: Vec<Line>) -> Self {
        let setup = case.comparison(level);
        Self {
            case,
            variants,
            resolutions: setup.resolutions,
            // the quick level estimates the model's part from one extra run; a self-converging
            // case's reference is its own finest run at c₀, so it has no model's part to show
            c0_multiples: if case.self_converging() {
                Vec::new()
            } else if level == Level::Quick {
                vec![2.0]
            } else {
                vec![2.0, 4.0]
            },
            c0_variants: (level == Level::Quick).then_some(2),
            end_time: setup.end_time,
            measure: None,
            targets: setup.targets,
        }
    }

    /// The measure called `name`, or why there is none.
    pub fn set_measure(&mut self, name: &str) -> Result<(), String> {
        let known = self.case.measures();
        match known.iter().find(|m| m.0 == name) {
            Some(m) => {
                self.measure = Some(m.0.to_string());
                Ok(())
            }
            None => Err(format!(
                "--measure: the {} has no measure '{name}' (known: {})",
                self.case.name(),
                known.iter().map(|m| m.0).collect::<Vec<_>>().join(", ")
            )),
        }
    }

    /// (name, description) of the plan's error measure.
    pub fn error_measure(&self) -> (&'static str, &'static str) {
        let known = self.case.measures();
        *known
            .iter()
            .find(|m| Some(m.0) == self.measure.as_deref())
            .unwrap_or(&known[0])
    }

    /// The particle spacing (m) at `resolution`.
    pub fn dx(&self, resolution: f64) -> f64 {
        self.case.dx(resolution)
    }

    /// Where a run at `resolution` is set.
    pub fn setting(&self, resolution: f64) -> Setting {
        Setting {
            case: self.case,
            resolution,
            end_time: self.end_time,
        }
    }

    /// The finest resolution (the smallest dx).
    pub fn finest(&self) -> f64 {
        *self
            .resolutions
            .iter()
            .min_by(|a, b| self.dx(**a).total_cmp(&self.dx(**b)))
            .expect("a plan has resolutions")
    }

    /// "dx = 0.025 m", "H/dx = 40", "a/dx = 40", "D/dx = 25", "w/dx = 28".
    pub fn resolution_label(&self, resolution: f64) -> String {
        self.case.resolution_label(resolution)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_scheme_is_the_recommended_one() {
        assert_eq!(
            StabiliserChoice::Recommended.stabilisers(),
            Stabilisation::recommended()
        );
        assert_eq!(
            StabiliserChoice::Paper.stabilisers(),
            Stabilisation::paper()
        );
        assert_eq!(
            StabiliserChoice::Former.stabilisers(),
            Stabilisation::former()
        );
        // every choice is a different set of keys
        for (i, a) in StabiliserChoice::ALL.iter().enumerate() {
            for b in &StabiliserChoice::ALL[i + 1..] {
                assert_ne!(a.stabilisers(), b.stabilisers(), "{a:?} = {b:?}");
            }
        }
    }

    #[test]
    fn combinations_are_the_product_without_duplicates() {
        let axes = Axes {
            approximations: vec![ApproxKind::SymmetricSph, ApproxKind::MlsLinear],
            weightings: vec![WeightingKind::Kernel, WeightingKind::Volume],
            walls: vec![WallTreatment::Dummy, WallTreatment::Particle],
            ..Axes::default()
        };
        // symmetric SPH has no weighting: 2 wall treatments; MLS: 2 × 2
        assert_eq!(axes.combinations(CaseKind::DamBreak).len(), 6);
        // the drop has no walls: 1 + 2
        assert_eq!(axes.combinations(CaseKind::EllipticalDrop).len(), 3);
        assert!(Axes::default().is_empty());
        // the Courant number is an axis like the others, named in the label where it is given
        let axes = Axes {
            stabilisers: vec![StabiliserChoice::Recommended, StabiliserChoice::Paper],
            cfls: vec![0.1, 0.5],
            ..Axes::default()
        };
        let lines = axes.combinations(CaseKind::DamBreak);
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1].cfl, Some(0.5));
        assert_eq!(lines[1].knobs().cfl, Some(0.5));
        assert!(lines[1].label(CaseKind::DamBreak).ends_with(" · CFL 0.5"));
        assert_eq!(Line::default_for(ApproxKind::MlsLinear).knobs().cfl, None);
        assert_eq!(Axes::default().combinations(CaseKind::DamBreak).len(), 1);
    }

    #[test]
    fn default_variants_are_distinct_and_at_least_six() {
        for case in [
            CaseKind::EllipticalDrop,
            CaseKind::HydrostaticColumn,
            CaseKind::DamBreak,
        ] {
            for full in [false, true] {
                let v = default_variants(case, full);
                assert!(v.len() >= 6);
                let labels: std::collections::BTreeSet<String> =
                    v.iter().map(|v| v.label(case)).collect();
                assert_eq!(labels.len(), v.len(), "labels name the variants apart");
            }
        }
    }

    #[test]
    fn every_case_is_known_by_name() {
        for case in CaseKind::ALL {
            let name = if case == CaseKind::HydrostaticColumn {
                "hydrostatic"
            } else {
                case.stem()
            };
            assert_eq!(CaseKind::named(name), Ok(case));
            // a self-converging case's finest run is its reference: its lines need one more
            // resolution, and it has no c₀ multiples
            let plan = Plan::new(case, Level::Default, default_variants(case, false));
            let lines = plan.resolutions.len() - usize::from(case.self_converging());
            assert!(lines >= 3, "{case:?}");
            assert_eq!(plan.c0_multiples.is_empty(), case.self_converging());
        }
        assert!(CaseKind::named("nope").unwrap_err().contains("known:"));
    }
}
