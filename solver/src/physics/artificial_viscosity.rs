//! Monaghan's artificial viscosity (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30:543, eq. 4.1;
//! Monaghan 1994, J. Comput. Phys. 110:399): a stabiliser the paper does not use.
//!
//! Why it is needed with this scheme: the Galerkin operators with nodal integration (eq. 29, 32)
//! are blind to particle-scale velocity modes (a velocity field that alternates from particle to
//! particle has an almost vanishing MLS gradient), so neither the physical viscosity of eq. 15,
//! which acts through that gradient, nor a bulk viscosity built on it damps them. A hydrostatic
//! column left to itself grows such modes from its free surface (reports/hydrostatic). The pair
//! term below acts on the relative velocity of each pair of neighbours directly, so it sees
//! them:
//!
//! dv_i/dt += −Σ_j M_j Π_ij ∇_i W(x_i − x_j),
//! Π_ij = −α c̄_ij μ_ij / ρ̄_ij  where v_ij·x_ij < 0, else 0,
//! μ_ij = h v_ij·x_ij / (|x_ij|² + 0.01 h²),
//!
//! with v_ij = v_i − v_j, x_ij = x_i − x_j, c̄ and ρ̄ the pair means. Π_ij is symmetric and ∇W
//! antisymmetric, so the pair forces cancel (linear momentum is conserved exactly), and the
//! kinetic-energy rate Σ_i M_i v_i·a_i = ½ Σ_ij M_i M_j Π_ij v_ij·∇_i W_ij is never positive.

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use crate::physics::Material;
use rayon::prelude::*;

type V2 = Vector<2>;

/// The nodes a pair term reads: every node (fluid first, then walls) with its neighbour rows.
pub struct PairNodes<'a> {
    pub positions: &'a [V2],
    pub velocities: &'a [V2],
    pub densities: &'a [f64],
    pub masses: &'a [f64],
    pub neighbours: &'a NeighbourList,
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
}

/// Monaghan's Π_ij = −α c̄ μ_ij / ρ̄ with μ_ij = h (u·x_ij) / (|x_ij|² + ε) for a pair velocity
/// u (`u_dot_r` = u·x_ij, `r2` = |x_ij|², `c_mean` = c̄, `rho_sum` = ρ_i + ρ_j), shared by the
/// artificial viscosity (u = v_ij) and the hourglass control (u = the residual ε_ij).
#[inline(always)]
pub(crate) fn monaghan_pi(
    alpha: f64,
    h: f64,
    eps: f64,
    u_dot_r: f64,
    r2: f64,
    c_mean: f64,
    rho_sum: f64,
) -> f64 {
    let mu = h * u_dot_r / (r2 + eps);
    -alpha * c_mean * mu / (0.5 * rho_sum)
}

/// Adds the artificial-viscosity acceleration to `acc[i]` for every i < `acc.len()` (the fluid
/// particles), from all their neighbours (fluid and wall nodes alike). `alpha` is Monaghan's α
/// (–), `h` the smoothing length (m). One parallel loop over particles, each writing only its
/// own entry: deterministic for any thread count.
pub fn add_artificial_viscosity<K: Kernel>(
    nodes: &PairNodes,
    material: &Material,
    alpha: f64,
    h: f64,
    acc: &mut [V2],
) {
    let kernel = ScaledKernel::<K, 2>::new(h);
    let eps = 0.01 * h * h;
    let PairNodes {
        positions: pos,
        velocities: vel,
        densities: rho,
        masses: mass,
        neighbours: nbrs,
        periodic,
    } = *nodes;
    acc.par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, a)| {
            let ci = material.sound_speed(rho[i]);
            let mut sum = V2::zeros();
            for &j in nbrs.row(i) {
                let j = j as usize;
                let r = pos[i] - periodic.near(pos[j], pos[i]);
                let vr = (vel[i] - vel[j]).dot(&r);
                if vr >= 0.0 {
                    continue; // receding pairs (and i itself) carry no viscosity
                }
                let c = 0.5 * (ci + material.sound_speed(rho[j]));
                let pi = monaghan_pi(alpha, h, eps, vr, r.norm_squared(), c, rho[i] + rho[j]);
                let (_, grad) = kernel.value_gradient(&r);
                sum -= grad * (mass[j] * pi);
            }
            *a += sum;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::physics::test_patch::{jittered_lattice, Rng, DX};

    /// A jittered 12 × 12 patch with random velocities, all nodes fluid.
    fn patch() -> (Vec<V2>, Vec<V2>, Vec<f64>, Vec<f64>, NeighbourList, f64) {
        let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
        let pos = jittered_lattice(&mut rng);
        let vel: Vec<V2> = pos
            .iter()
            .map(|_| V2::new(rng.next(), rng.next()))
            .collect();
        let rho: Vec<f64> = pos
            .iter()
            .map(|_| 1000.0 * (1.0 + 0.01 * rng.next()))
            .collect();
        let mass: Vec<f64> = rho.iter().map(|r| r * DX * DX).collect();
        let h = 1.3 * DX;
        let nbrs = NeighbourList::of_particles(&pos, 2.0 * h);
        (pos, vel, rho, mass, nbrs, h)
    }

    #[test]
    fn conserves_momentum_and_dissipates_kinetic_energy() {
        let (pos, vel, rho, mass, nbrs, h) = patch();
        let material = Material::with_sound_speed(1000.0, 0.0, 20.0, 7.0);
        let nodes = PairNodes {
            positions: &pos,
            velocities: &vel,
            densities: &rho,
            masses: &mass,
            neighbours: &nbrs,
            periodic: Default::default(),
        };
        let mut acc = vec![V2::zeros(); pos.len()];
        add_artificial_viscosity::<CubicSpline>(&nodes, &material, 0.1, h, &mut acc);
        let (mut force, mut scale, mut power) = (V2::zeros(), 0.0, 0.0);
        for i in 0..pos.len() {
            force += acc[i] * mass[i];
            scale += (acc[i] * mass[i]).norm();
            power += mass[i] * vel[i].dot(&acc[i]);
        }
        // Σ_i M_i a_i cancels pair by pair: zero up to the round-off of the sum
        assert!(
            force.norm() <= 16.0 * f64::EPSILON * scale,
            "net force {force:?} against Σ|f| = {scale:e}"
        );
        assert!(
            power < 0.0,
            "kinetic-energy rate {power:e} must be negative"
        );
    }
}
