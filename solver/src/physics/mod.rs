//! The continuum model of §3.1: Tait equation of state (eq. 16–17, 38) and the Newtonian Cauchy
//! stress (eq. 14–15); Monaghan's artificial viscosity and δ-SPH density diffusion, stabilisers
//! the paper does not use.

mod artificial_viscosity;
mod density_diffusion;
mod eos;
mod stress;

pub use artificial_viscosity::{add_artificial_viscosity, PairNodes};
pub use density_diffusion::{add_density_diffusion, DiffusionNodes};
pub use eos::{Material, NegativePressure};
pub use stress::{cauchy_stress, deviatoric_rate};
