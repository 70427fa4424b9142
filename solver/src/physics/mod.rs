//! The continuum model of §3.1: Tait equation of state (eq. 16–17, 38) and the Newtonian Cauchy
//! stress (eq. 14–15); Monaghan's artificial viscosity, hourglass control of the pair velocity
//! residual and δ-SPH density diffusion, stabilisers the paper does not use; particle
//! shifting, a regulariser it does not use either.

pub(crate) mod artificial_viscosity;
mod bulk_viscosity;
mod density_diffusion;
mod eos;
mod hourglass;
pub mod shifting;
mod stress;

pub use artificial_viscosity::{add_artificial_viscosity, PairNodes};
pub use bulk_viscosity::bulk_viscous_pressure;
pub use density_diffusion::{
    add_density_diffusion, add_hydrostatic_density_diffusion, hydrostatic_potential, Bracket,
    DensityDiffusionForm, DiffusionNodes, DiffusionPairs, GradientBracket, HydrostaticBracket,
    HydrostaticDiffusionNodes,
};
pub use eos::{Material, NegativePressure};
pub use hourglass::{
    add_hourglass_control, add_hourglass_control_and_density_diffusion, HourglassForm,
    HourglassNodes, HourglassScratch,
};
pub use shifting::{shift_displacements, Shift, ShiftCounts, ShiftNodes, ShiftRow};
pub use stress::{cauchy_stress, deviatoric_rate};

/// Seeded inputs for the tests of the pair terms.
#[cfg(test)]
pub(crate) mod test_patch {
    use crate::math::Vector;

    /// Lattice spacing of [`jittered_lattice`] (m).
    pub const DX: f64 = 0.1;

    /// A linear congruential generator, uniform on [−½, ½).
    pub struct Rng(u64);

    impl Rng {
        pub fn new(seed: u64) -> Self {
            Self(seed)
        }
        pub fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        }
    }

    /// A 12 × 12 lattice of spacing [`DX`], each node moved by up to ±15 % of it.
    pub fn jittered_lattice(rng: &mut Rng) -> Vec<Vector<2>> {
        let n = 12;
        (0..n * n)
            .map(|k| {
                let (i, j) = ((k % n) as f64, (k / n) as f64);
                Vector::<2>::new((i + 0.3 * rng.next()) * DX, (j + 0.3 * rng.next()) * DX)
            })
            .collect()
    }
}
