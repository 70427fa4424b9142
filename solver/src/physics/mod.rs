//! The continuum model of §3.1: Tait equation of state (eq. 16–17, 38) and the Newtonian Cauchy
//! stress (eq. 14–15).

mod eos;
mod stress;

pub use eos::Material;
pub use stress::{cauchy_stress, deviatoric_rate};
