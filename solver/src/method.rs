//! The scheme's stabilisers as one typed value: which of the stabilisers the paper does not
//! use a run has on, and with which coefficients. A stabiliser that is off is `None`; there is
//! no "on when > 0" anywhere past the scene file.
//!
//! The scene's `[method]` keys are read into a [`Stabilisers`] once
//! ([`crate::scene::MethodSection::stabilisers`]) and written back from one
//! ([`crate::scene::MethodSection::with_stabilisers`]); [`crate::simulation::Params`] carries it
//! and the step selects its passes from it ([`crate::simulation::passes::stabilisers`]). Adding
//! a stabiliser means its physics (`physics/`), its pass (`simulation/passes/stabilisers.rs`),
//! a field here with its scene key (`scene/schema.rs`, read and written in
//! `scene/builders.rs`) and its row in `docs/method.md`.

use crate::physics::{DensityDiffusionForm, HourglassForm, NegativePressure};
use serde::{Deserialize, Serialize};

/// Monaghan's artificial viscosity ([`crate::physics::add_artificial_viscosity`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ArtificialViscosity {
    /// α > 0 (–).
    pub alpha: f64,
}

/// The linear bulk viscosity p_b = −b ρ c h ∇·v ([`crate::physics::bulk_viscous_pressure`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BulkViscosity {
    /// b > 0 (–).
    pub b: f64,
}

/// Hourglass control of the pair velocity residual ([`crate::physics::add_hourglass_control`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hourglass {
    /// β > 0 (–).
    pub beta: f64,
    /// The pair force alone, or with its adjoint part ([`HourglassForm`]).
    pub form: HourglassForm,
}

/// Particle shifting δr = −A h U Δt ∇C with its free-surface treatment
/// ([`crate::physics::shifting`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Shifting {
    /// A > 0 (–).
    pub a: f64,
    /// Depth of the surface region, in lattice spacings (≥ 1).
    pub region: f64,
}

/// δ-SPH density diffusion ([`crate::physics::add_density_diffusion`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DensityDiffusion {
    /// δ > 0 (–).
    pub delta: f64,
    /// What the diffusion leaves alone.
    pub form: DensityDiffusionForm,
}

/// The stabilisers of a run, each `None` when off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stabilisers {
    pub artificial_viscosity: Option<ArtificialViscosity>,
    pub bulk_viscosity: Option<BulkViscosity>,
    pub hourglass: Option<Hourglass>,
    pub shifting: Option<Shifting>,
    pub density_diffusion: Option<DensityDiffusion>,
    /// Tension kept (eq. 16 as it stands) or clipped to p = max(p, 0).
    pub negative_pressure: NegativePressure,
}

/// `method.scheme`: the stabilisers a scene gets for the `[method]` keys it leaves out. Either
/// way the artificial viscosity is off and tension is kept, and an explicit key wins over the
/// scheme's value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// The recommended configuration: hourglass control ([`RECOMMENDED_HOURGLASS`]), particle
    /// shifting ([`RECOMMENDED_SHIFTING`]) and δ-SPH density diffusion
    /// ([`RECOMMENDED_DENSITY_DIFFUSION`]), the combination that runs the studies and the wall
    /// impacts of `scenes/` with no other stabiliser (see `docs/method.md`). The linear bulk
    /// viscosity is off: the tuning rule chose b = 0 (`reports/tuning/`).
    #[default]
    Recommended,
    /// The paper's scheme (§3.2) without any stabiliser: nodal integration grows particle-scale
    /// modes from a free surface and blows up (the studies show where).
    Paper,
}

/// β of the hourglass control in the recommended configuration.
pub const RECOMMENDED_HOURGLASS: f64 = 0.5;
/// A of the particle shift in the recommended configuration.
pub const RECOMMENDED_SHIFTING: f64 = 4.0;
/// δ of the density diffusion in the recommended configuration (Antuono et al.'s value).
pub const RECOMMENDED_DENSITY_DIFFUSION: f64 = 0.1;
/// The depth of the shift's surface region by default, in lattice spacings: Sun et al.'s two.
pub const DEFAULT_SHIFTING_REGION: f64 = 2.0;

impl Scheme {
    /// The stabilisers of the scheme.
    pub fn stabilisers(self) -> Stabilisers {
        match self {
            Scheme::Recommended => Stabilisers::recommended(),
            Scheme::Paper => Stabilisers::paper(),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Scheme::Recommended => "recommended",
            Scheme::Paper => "paper",
        }
    }
}

impl Stabilisers {
    /// The paper's scheme: none, tension kept.
    pub const fn paper() -> Self {
        Self {
            artificial_viscosity: None,
            bulk_viscosity: None,
            hourglass: None,
            shifting: None,
            density_diffusion: None,
            negative_pressure: NegativePressure::Keep,
        }
    }

    /// The recommended scheme ([`Scheme::Recommended`]).
    pub const fn recommended() -> Self {
        Self {
            artificial_viscosity: None,
            // off: the tuning rule's choice on the tuning cases (`reports/tuning/`)
            bulk_viscosity: None,
            hourglass: Some(Hourglass {
                beta: RECOMMENDED_HOURGLASS,
                form: HourglassForm::Pair,
            }),
            shifting: Some(Shifting {
                a: RECOMMENDED_SHIFTING,
                region: DEFAULT_SHIFTING_REGION,
            }),
            density_diffusion: Some(DensityDiffusion {
                delta: RECOMMENDED_DENSITY_DIFFUSION,
                form: DensityDiffusionForm::Gradient,
            }),
            negative_pressure: NegativePressure::Keep,
        }
    }

    /// α of the artificial viscosity, 0 when off.
    pub fn alpha(&self) -> f64 {
        self.artificial_viscosity.map_or(0.0, |s| s.alpha)
    }

    /// b of the bulk viscosity, 0 when off.
    pub fn bulk(&self) -> f64 {
        self.bulk_viscosity.map_or(0.0, |s| s.b)
    }

    /// β of the hourglass control, 0 when off.
    pub fn beta(&self) -> f64 {
        self.hourglass.map_or(0.0, |s| s.beta)
    }

    /// A of the shift, 0 when off.
    pub fn shift(&self) -> f64 {
        self.shifting.map_or(0.0, |s| s.a)
    }

    /// δ of the density diffusion, 0 when off.
    pub fn delta(&self) -> f64 {
        self.density_diffusion.map_or(0.0, |s| s.delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemes_name_their_presets() {
        assert_eq!(Scheme::Paper.stabilisers(), Stabilisers::paper());
        assert_eq!(
            Scheme::Recommended.stabilisers(),
            Stabilisers::recommended()
        );
        assert_ne!(Stabilisers::paper(), Stabilisers::recommended());
    }
}
