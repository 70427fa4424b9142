//! Scene files: the typed, validated description of a run (TOML, read with serde).
//!
//! Units are SI throughout: metres, seconds, kilograms, pascals, pascal-seconds. A 2D scene is
//! per unit depth (masses in kg/m). Defaults live here and only here ([`defaults`]). Every
//! invalid input is refused by [`Scene::validate`] / [`Scene::build`] with a [`SceneError`] that
//! names the key and the reason, before any step runs.
//!
//! The parts: the file format (`schema.rs`), the defaults ([`defaults`]), the typed builders
//! (`builders.rs`), validation (`validation.rs`, with `fluid.rs`, `walls.rs` and `material.rs` for
//! the regions, walls and material), and the assembly of the simulation (`assembly.rs`).

use crate::approx::{ApproxKind, WeightingKind};
use crate::kernel::KernelKind;
use crate::math::Vector;
use crate::method::{
    ArtificialViscosity, BulkViscosity, DensityDiffusion, Hourglass, Shifting, Stabilisers,
};
use crate::physics::{DensityDiffusionForm, Material, NegativePressure};
use crate::run::Schedule;
use crate::simulation::{FluidInit, Params, Safeguards, Simulation, Variant};
use crate::walls::{Side, Slip, Wall, WallParticles, WallShape, WallTreatment};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

mod assembly;
mod builders;
pub mod defaults;
mod fluid;
mod inlet_spec;
mod material;
mod periodic_spec;
mod schema;
mod validation;
mod walls;

pub use inlet_spec::InletSpec;
pub use material::{water_preset, water_presets};
pub use periodic_spec::PeriodicSpec;
use schema::exact;
pub use schema::*;
pub use validation::{min_support_dx, MAX_SITES};
use validation::{region_sites, wall_sites};

/// Depth of the dummy-particle layers behind a wall, in support radii: a little past the
/// support, so that the rows of the dummies next to a corner, which the fluid's forces read
/// through their shape functions, are filled too. 1.15 was the neighbour skin's factor when the
/// studies were validated; the layers no longer follow the skin.
pub const DUMMY_DEPTH: f64 = 1.15;

type V2 = Vector<2>;

/// How a scene file spells an enum value (`WallTreatment::Dummy` → `dummy`): serde's own
/// renaming, so code that writes scene text never keeps a second copy of the names.
pub fn scene_name<T: Serialize>(value: &T) -> String {
    match toml::Value::try_from(value) {
        Ok(toml::Value::String(s)) => s,
        other => panic!("not a unit enum value: {other:?}"),
    }
}

/// An invalid scene: the key at fault and why.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneError {
    pub key: String,
    pub reason: String,
}

impl std::fmt::Display for SceneError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.reason)
    }
}

impl std::error::Error for SceneError {}

fn err<T>(key: impl Into<String>, reason: impl Into<String>) -> Result<T, SceneError> {
    Err(SceneError {
        key: key.into(),
        reason: reason.into(),
    })
}

fn positive(key: &str, x: f64) -> Result<(), SceneError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        err(key, format!("must be a positive number, got {x}"))
    }
}

fn v2(a: [f64; 2]) -> V2 {
    V2::new(a[0], a[1])
}

#[cfg(test)]
mod tests;
