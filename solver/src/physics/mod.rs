//! The continuum model of §3.1: Tait equation of state (eq. 16–17, 38) and the Newtonian Cauchy
//! stress (eq. 14–15), and Monaghan's artificial viscosity, a stabiliser the paper does not use.

mod artificial_viscosity;
mod eos;
mod stress;

pub use artificial_viscosity::{add_artificial_viscosity, PairNodes};
pub use eos::Material;
pub use stress::{cauchy_stress, deviatoric_rate};
