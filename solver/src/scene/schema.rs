//! The file format: the sections and tables of a scene file, as serde reads them.

use super::*;

/// A whole scene file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Free text shown in outputs.
    #[serde(default)]
    pub name: Option<String>,
    pub run: RunSection,
    pub method: MethodSection,
    pub material: MaterialSection,
    /// Gravity (m/s²).
    #[serde(default = "defaults::gravity", deserialize_with = "exact::pair")]
    pub gravity: [f64; 2],
    /// Fluid regions, `[[fluid]]` tables.
    #[serde(default, rename = "fluid")]
    pub fluids: Vec<FluidRegion>,
    /// Walls, `[[wall]]` tables.
    #[serde(default, rename = "wall")]
    pub walls: Vec<WallSpec>,
    /// Inlets, `[[inlet]]` tables ([`InletSpec`]).
    #[serde(default, rename = "inlet", skip_serializing_if = "Vec::is_empty")]
    pub inlets: Vec<InletSpec>,
    /// `[safeguards]`: the safeguards the paper does not have, each `true` (on, the default) or
    /// `false` (see `galsph::simulation::safeguards`).
    #[serde(default)]
    pub safeguards: Safeguards,
}

/// `[run]`: time span and outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// End time (s), > 0.
    pub end_time: f64,
    /// Interval between output frames (s), > 0.
    pub output_interval: f64,
    /// Courant number of eq. 37, in (0, 1].
    #[serde(default = "defaults::cfl")]
    pub cfl: f64,
    /// A time step below this (s) stops the run.
    #[serde(default = "defaults::dt_floor")]
    pub dt_floor: f64,
    /// Particles leaving this box stop the run; default: the box of the fluid, the walls and
    /// where the inlets' jets would reach by the end flying free, grown by half.
    #[serde(default)]
    pub domain: Option<BoxSpec>,
    /// Periodic axes, `periodic = { x = [lo, hi] }` (m): positions wrap into the period and
    /// pairs are taken across its seam ([`PeriodicSpec`]). None by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub periodic: Option<PeriodicSpec>,
    /// Keep the energy budget: the energy viscosity and each stabiliser take out, summed over
    /// the run (columns of diagnostics.csv; `galsph::simulation::passes::energy_budget`).
    /// Off by default: it costs a few sums per step and changes no result.
    #[serde(default)]
    pub energy_budget: bool,
}

/// An axis-aligned box (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    #[serde(deserialize_with = "exact::pair")]
    pub min: [f64; 2],
    #[serde(deserialize_with = "exact::pair")]
    pub max: [f64; 2],
}

/// `[method]`: the discretisation and the variant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MethodSection {
    /// Particle spacing (m), > 0.
    pub dx: f64,
    /// Smoothing length in units of dx.
    #[serde(default = "defaults::h_over_dx")]
    pub h_over_dx: f64,
    #[serde(default = "defaults::kernel")]
    pub kernel: KernelKind,
    /// "mls_linear" (the paper's, default), "mls_quadratic", "corrected_sph", "classic_sph"
    /// (the kernel estimate inside the Galerkin forms) or "symmetric_sph" (classic SPH with its
    /// own symmetric momentum and continuity equations; lumped masses and dummy walls only).
    #[serde(default = "defaults::approximation")]
    pub approximation: ApproxKind,
    /// MLS weighting: "kernel" (W, eq. 8) or "volume" (W_V, eq. 7).
    #[serde(default = "defaults::weighting")]
    pub weighting: WeightingKind,
    /// Mass matrix (eq. 30–31): "lumped" (physical masses, the paper's choice, default),
    /// "row_sum" (eq. 31), "consistent" (eq. 30, factorised every step) or "mixed" ((1 − α)
    /// lumped + α consistent, with α from `mass_mix`); see [`crate::mass`].
    #[serde(default)]
    pub mass: MassKey,
    /// α in (0, 1) of the mixed mass (–), only with `mass = "mixed"`. Default 0.5.
    #[serde(default)]
    pub mass_mix: Option<f64>,
    /// "dummy" (Adami et al. 2012) or "particle" (the paper's walls, eq. 33).
    #[serde(default = "defaults::walls")]
    pub walls: WallTreatment,
    /// Monaghan's artificial viscosity α ≥ 0 (–), a pair stabiliser the paper does not use
    /// (default 0 in either scheme); 0.1 damps the particle-scale modes of nodal integration,
    /// and a linear velocity field with them.
    #[serde(default)]
    pub artificial_viscosity: f64,
    /// b ≥ 0 of the linear bulk viscosity p_b = −b ρ c h ∇·v (–), a stabiliser the paper does
    /// not use: it damps acoustic waves at b c h k²/2 and leaves every divergence-free motion
    /// alone ([`crate::physics::bulk_viscous_pressure`]). Default: 0 in either scheme.
    #[serde(default)]
    pub bulk_viscosity: Option<f64>,
    /// "recommended" (default) or "paper": the stabilisers a scene gets for the keys it leaves
    /// out ([`Scheme`]). The paper's scheme is the unstabilised one of §3.2.
    #[serde(default)]
    pub scheme: Scheme,
    /// β ≥ 0 of the hourglass control of the pair velocity residual (–), a stabiliser the
    /// paper does not use: Monaghan's pair term on the part of the relative velocity the nodal
    /// velocity gradients do not explain, zero for linear velocity fields. Default: the
    /// scheme's ([`Scheme::hourglass`]).
    #[serde(default)]
    pub hourglass: Option<f64>,
    /// "pair" (default, Monaghan's pair force on the residual) or "adjoint" (the same with
    /// the part the residual owes the nodal gradients: the force of a dissipation function,
    /// whose power is never positive; [`crate::physics::HourglassForm`]).
    #[serde(default)]
    pub hourglass_form: crate::physics::HourglassForm,
    /// A ≥ 0 of the particle shift δr = −A h U Δt ∇C with its free-surface treatment (–), a
    /// regulariser the paper does not use. Default: the scheme's ([`Scheme::shifting`]).
    #[serde(default)]
    pub shifting: Option<f64>,
    /// How deep under a surface particle the shift keeps only its tangential part in full, in
    /// lattice spacings (–, ≥ 1; at most ¾ of the kernel's radius is used): 2, the default, is
    /// Sun et al.'s region; 1 keeps part of the normal shift in the second row, which costs a
    /// free surface accuracy and did not hold thin sheets along walls better once measured
    /// over perturbed runs (see [`crate::physics::shifting`] and the README).
    #[serde(default = "defaults::shifting_region")]
    pub shifting_region: f64,
    /// δ ≥ 0 of the δ-SPH density diffusion (–), a stabiliser the paper does not use;
    /// Antuono et al. (2010) use 0.1. Default: the scheme's ([`Scheme::density_diffusion`]).
    #[serde(default)]
    pub density_diffusion: Option<f64>,
    /// What the density diffusion leaves alone: "gradient" (default, Antuono et al.'s linear
    /// and quadratic densities) or "hydrostatic" (a fluid at rest under gravity, after
    /// Fourtakas et al. 2019; it damps long waves, a tank's acoustic modes among them). See
    /// [`crate::physics::DensityDiffusionForm`].
    #[serde(default)]
    pub density_diffusion_form: DensityDiffusionForm,
    /// "keep" the tension of eq. 16 below ρ₀ (default, the paper's scheme) or "clip" it to
    /// p = max(p, 0), a stabiliser the paper does not use.
    #[serde(default)]
    pub negative_pressure: NegativePressure,
    /// When the wall nodes take their velocities from the fluid: "after_kick" (default) or
    /// "step_start" ([`crate::walls::WallVelocities`], with the measured trade-off).
    #[serde(default)]
    pub wall_velocities: crate::walls::WallVelocities,
    /// The fluid acceleration in the wall pressure's extrapolation: "hydrostatic" (default,
    /// Adami et al.'s eq. 27 for a fixed wall, g only) or "centripetal" (with that of fluid
    /// sliding along a curved wall; [`crate::walls::WallPressure`]). The same along straight
    /// walls.
    #[serde(default)]
    pub wall_pressure: crate::walls::WallPressure,
    /// How the fluid velocity is carried to a wall node: "plain" (default) or "curved" (the
    /// shear-free continuation along a curved wall; [`crate::walls::WallMirror`]). The same
    /// along straight walls.
    #[serde(default)]
    pub wall_mirror: crate::walls::WallMirror,
}

pub use crate::mass::{MassTreatment, DEFAULT_MASS_MIX};

/// The scene's `method.mass` key; with `method.mass_mix` it names a [`MassTreatment`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassKey {
    #[default]
    Lumped,
    RowSum,
    Consistent,
    Mixed,
}

impl MethodSection {
    /// The mass treatment the keys name (validated by [`Scene::validate`]).
    pub fn mass_treatment(&self) -> MassTreatment {
        match self.mass {
            MassKey::Lumped => MassTreatment::Lumped,
            MassKey::RowSum => MassTreatment::RowSum,
            MassKey::Consistent => MassTreatment::Consistent,
            MassKey::Mixed => MassTreatment::Mixed(self.mass_mix.unwrap_or(DEFAULT_MASS_MIX)),
        }
    }

    /// The same section with the keys set to name `mass`.
    pub fn with_mass(mut self, mass: MassTreatment) -> Self {
        (self.mass, self.mass_mix) = match mass {
            MassTreatment::Lumped => (MassKey::Lumped, None),
            MassTreatment::RowSum => (MassKey::RowSum, None),
            MassTreatment::Consistent => (MassKey::Consistent, None),
            MassTreatment::Mixed(alpha) => (MassKey::Mixed, Some(alpha)),
        };
        self
    }
}

pub use crate::method::{
    Scheme, RECOMMENDED_DENSITY_DIFFUSION, RECOMMENDED_HOURGLASS, RECOMMENDED_SHIFTING,
};

/// `[material]`: ρ₀, μ, and the Tait parameters; either a preset or explicit values.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// "water_10c", "water_15c", "water_20c", "water_25c" or "water_30c": ρ₀, μ and the
    /// physical sound speed from `references/water/` (IAPWS-95 via CoolProp). Explicit keys
    /// override the preset.
    pub preset: Option<String>,
    /// Reference density (kg/m³).
    pub rho0: Option<f64>,
    /// Dynamic viscosity (Pa·s); 0 for an inviscid run.
    pub mu: Option<f64>,
    /// Sound speed at ρ₀ (m/s); κ = ρ₀c₀²/γ. Give c0 or kappa, not both.
    pub c0: Option<f64>,
    /// Tait bulk parameter κ (Pa).
    pub kappa: Option<f64>,
    /// Tait exponent γ.
    #[serde(default = "defaults::gamma")]
    pub gamma: f64,
}

/// A `[[fluid]]` region. Keys by shape: rectangle `min`, `max`; circle `centre`, `radius`;
/// ellipse `centre`, `semi_axes`; polygon `points`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidRegion {
    pub shape: RegionShape,
    #[serde(default, deserialize_with = "exact::opt_pair")]
    pub min: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "exact::opt_pair")]
    pub max: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "exact::opt_pair")]
    pub centre: Option<[f64; 2]>,
    pub radius: Option<f64>,
    #[serde(default, deserialize_with = "exact::opt_pair")]
    pub semi_axes: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "exact::opt_pairs")]
    pub points: Option<Vec<[f64; 2]>>,
    /// Initial velocity v₀ (m/s); the velocity is v = v₀ + G·x.
    #[serde(default, deserialize_with = "exact::pair")]
    pub velocity: [f64; 2],
    /// Initial velocity gradient G (1/s), rows: [[∂vx/∂x, ∂vx/∂y], [∂vy/∂x, ∂vy/∂y]].
    #[serde(default, deserialize_with = "exact::matrix")]
    pub velocity_gradient: [[f64; 2]; 2],
    /// Height of the free surface (m) for the hydrostatic initial densities; default: the top
    /// of the region. Ignored without gravity.
    pub surface_level: Option<f64>,
    /// "hydrostatic" (eq. 17, the default under gravity), "equilibrium" (the weakly
    /// compressible fluid at rest, dp/dz = −ρg; not in the paper) or "reference" (ρ = ρ₀).
    #[serde(default)]
    pub initial_density: Option<InitialDensity>,
    /// Random displacement of the particles from their lattice sites, a fraction of dx in
    /// [0, 0.5): each coordinate moves by a uniform amount in ±jitter·dx, drawn from a PCG64
    /// stream seeded with `jitter_seed` and the region's index, and the velocity and the
    /// hydrostatic density are taken at the moved position. Default 0 (the lattice). For
    /// stress tests of stability (`galsph report stability` runs 0.1, 0.2 and 0.3).
    #[serde(default)]
    pub jitter: f64,
    /// Seed of the jitter's random stream (default 0).
    #[serde(default)]
    pub jitter_seed: u64,
    /// Fourier modes added to the initial velocity and pressure, `[[fluid.modes]]` tables
    /// ([`Mode`]): a Taylor–Green vortex, a standing acoustic wave. None by default.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<Mode>,
}

/// One Fourier mode of a region's initial state: at a particle at x, the velocity gains
/// `velocity`·sin(k·x + φ) and the pressure `pressure`·sin(k·x + φ), the density following from
/// the pressure by the equation of state (eq. 16), with k = `wavevector`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mode {
    /// k (rad/m).
    #[serde(deserialize_with = "exact::pair")]
    pub wavevector: [f64; 2],
    /// φ (rad), default 0.
    #[serde(default)]
    pub phase: f64,
    /// The velocity amplitude (m/s), default 0.
    #[serde(default, deserialize_with = "exact::pair")]
    pub velocity: [f64; 2],
    /// The pressure amplitude (Pa), default 0.
    #[serde(default)]
    pub pressure: f64,
}

impl Mode {
    /// This mode's velocity (m/s) and pressure (Pa) at `x`.
    pub fn at(&self, x: V2) -> (V2, f64) {
        let s = (self.wavevector[0] * x.x + self.wavevector[1] * x.y + self.phase).sin();
        (v2(self.velocity) * s, self.pressure * s)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionShape {
    Rectangle,
    Circle,
    Ellipse,
    Polygon,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialDensity {
    /// Eq. 17: the density whose pressure is ρ₀g × depth (the incompressible profile).
    Hydrostatic,
    /// The weakly compressible fluid's own equilibrium, dp/dz = −ρg (not in the paper;
    /// [`crate::physics::Material::equilibrium_density`]).
    Equilibrium,
    /// ρ = ρ₀.
    Reference,
}

/// A `[[wall]]`. Keys by shape: polyline `points` and `fluid` = "left"/"right" (side of travel);
/// arc `centre`, `radius`, `start_deg`, `end_deg`, `fluid` = "inside"/"outside"; circle
/// `centre`, `radius`, `fluid` = "inside"/"outside".
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    pub shape: WallKind,
    #[serde(default, deserialize_with = "exact::opt_pairs")]
    pub points: Option<Vec<[f64; 2]>>,
    #[serde(default, deserialize_with = "exact::opt_pair")]
    pub centre: Option<[f64; 2]>,
    pub radius: Option<f64>,
    pub start_deg: Option<f64>,
    pub end_deg: Option<f64>,
    pub fluid: Side,
    #[serde(default)]
    pub slip: Slip,
    /// The velocity of a no-slip wall that slides along itself (m/s; its tangential part at
    /// each node counts, the geometry stays where it is): the moving plate of Couette flow.
    /// Default: at rest.
    #[serde(
        default,
        deserialize_with = "exact::pair",
        skip_serializing_if = "is_rest"
    )]
    pub velocity: [f64; 2],
}

/// A wall at rest (what `[[wall]]` leaves out when written).
fn is_rest(v: &[f64; 2]) -> bool {
    *v == [0.0, 0.0]
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    Polyline,
    Arc,
    Circle,
}

/// Fixed-length arrays read strictly: a 2D point, vector or 2×2 matrix with any other number of
/// entries is refused (serde's arrays would ignore extra entries, so `gravity = [0, -9.81, 0]`
/// would silently lose its third component).
pub(super) mod exact {
    use serde::de::{Deserializer, Error};
    use serde::Deserialize;

    fn two<E: Error>(v: Vec<f64>) -> Result<[f64; 2], E> {
        let n = v.len();
        <[f64; 2]>::try_from(v).map_err(|_| E::invalid_length(n, &"exactly 2 numbers"))
    }

    pub fn pair<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        two(Vec::<f64>::deserialize(d)?)
    }

    pub fn opt_pair<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Vec<f64>>::deserialize(d)?.map(two).transpose()
    }

    pub fn opt_pairs<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<[f64; 2]>>, D::Error> {
        Option::<Vec<Vec<f64>>>::deserialize(d)?
            .map(|v| v.into_iter().map(two).collect())
            .transpose()
    }

    pub fn matrix<'de, D: Deserializer<'de>>(d: D) -> Result<[[f64; 2]; 2], D::Error> {
        let rows = Vec::<Vec<f64>>::deserialize(d)?;
        let n = rows.len();
        let rows: Vec<[f64; 2]> = rows.into_iter().map(two).collect::<Result<_, _>>()?;
        <[[f64; 2]; 2]>::try_from(rows).map_err(|_| D::Error::invalid_length(n, &"2 rows"))
    }
}
