//! δ-SPH density diffusion (Molteni & Colagrossi 2009, Comput. Phys. Commun. 180:861, with the
//! gradient correction of Antuono, Colagrossi, Marrone & Molteni 2010, Comput. Phys. Commun.
//! 181:532, eq. 7): a stabiliser the paper does not use. It adds to the continuity equation
//! (eq. 29) a diffusive term that damps particle-scale density (and so pressure) noise, the
//! noise violent impacts feed:
//!
//! Dρ_i/dt += δ h c₀ Σ_j ψ_ij·∇_i W(x_i − x_j) V_j,
//! ψ_ij = 2(ρ_j − ρ_i)(x_j − x_i)/|x_j − x_i|² − (∇ρ_i + ∇ρ_j),
//!
//! over the fluid neighbours j of fluid particle i (no flux through walls). With
//! ∇_i W = (x_i − x_j)·s, s = W′/|r| (< 0), each pair contributes
//! (−s)[2(ρ_j − ρ_i) − (∇ρ_i + ∇ρ_j)·(x_j − x_i)] V_j, so the term needs no division by |r|².
//!
//! The gradient term removes the linear part of ρ pair by pair: for ρ = a + G·x with the exact
//! gradient G, every pair gives 2G·x_ji − 2G·x_ji = 0, and a hydrostatic column, whose density
//! is linear in depth, feels nothing (without it the term diffuses the hydrostatic profile
//! through the free surface, Antuono et al. 2010 §2). The nodal gradients ∇ρ are those of the
//! run's shape functions, ∇ρ_i = Σ_j (ρ_j − ρ_i) ∇N_j(x_i), exact for linear ρ with MLS.
//!
//! ψ_ij is symmetric in the pair and ∇_i W antisymmetric, so Σ_i V_i (Dρ_i/dt) = 0 over the
//! fluid (to round-off): the term moves density between neighbours and creates none.

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use rayon::prelude::*;

type V2 = Vector<2>;

/// The fluid nodes the term reads (the first `drho.len()` nodes of the arrays are fluid).
pub struct DiffusionNodes<'a> {
    pub positions: &'a [V2],
    pub densities: &'a [f64],
    /// Nodal volumes V = M/ρ (m²).
    pub volumes: &'a [f64],
    /// ∇ρ at every fluid node (kg/m⁴).
    pub gradients: &'a [V2],
    pub neighbours: &'a NeighbourList,
}

/// Adds δ h c₀ Σ_j ψ_ij·∇_i W_ij V_j to `drho[i]` (kg/m³/s) for every fluid particle
/// i < `drho.len()`, over its fluid neighbours. `delta` is the dimensionless δ (0.1 in
/// Antuono et al.), `h` the smoothing length (m), `c0` the reference sound speed (m/s). One
/// parallel loop over particles, each writing only its own entry: deterministic for any
/// thread count.
pub fn add_density_diffusion<K: Kernel>(
    nodes: &DiffusionNodes,
    delta: f64,
    h: f64,
    c0: f64,
    drho: &mut [f64],
) {
    let kernel = ScaledKernel::<K, 2>::new(h);
    let scale = delta * h * c0;
    let nf = drho.len();
    let DiffusionNodes {
        positions: pos,
        densities: rho,
        volumes: vol,
        gradients: grad,
        neighbours: nbrs,
    } = *nodes;
    drho.par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, d)| {
            let (xi, ri, gi) = (pos[i], rho[i], grad[i]);
            let mut sum = 0.0;
            for &j in nbrs.row(i) {
                let j = j as usize;
                if j >= nf {
                    continue; // no flux through walls
                }
                let r = pos[j] - xi;
                let (_, s) = kernel.value_radial(r.norm_squared());
                sum -= s * (2.0 * (rho[j] - ri) - (gi + grad[j]).dot(&r)) * vol[j];
            }
            *d += scale * sum;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::physics::test_patch::{jittered_lattice, Rng, DX};

    /// A jittered 12 × 12 patch of fluid nodes with densities `rho(x)`.
    fn patch(rho: impl Fn(V2) -> f64) -> (Vec<V2>, Vec<f64>, Vec<f64>, NeighbourList, f64) {
        let pos = jittered_lattice(&mut Rng::new(0x2545_f491_4f6c_dd1d));
        let rho: Vec<f64> = pos.iter().map(|&x| rho(x)).collect();
        let vol = vec![DX * DX; pos.len()];
        let h = 1.3 * DX;
        let nbrs = NeighbourList::of_particles(&pos, 2.0 * h);
        (pos, rho, vol, nbrs, h)
    }

    fn diffusion(
        pos: &[V2],
        rho: &[f64],
        vol: &[f64],
        grad: &[V2],
        nbrs: &NeighbourList,
        h: f64,
    ) -> Vec<f64> {
        let nodes = DiffusionNodes {
            positions: pos,
            densities: rho,
            volumes: vol,
            gradients: grad,
            neighbours: nbrs,
        };
        let mut drho = vec![0.0; pos.len()];
        add_density_diffusion::<CubicSpline>(&nodes, 0.1, h, 20.0, &mut drho);
        drho
    }

    /// A linear density with its exact gradient feels nothing, at the patch's edges too (the
    /// free-surface case of a hydrostatic column): each pair's term is zero up to round-off.
    #[test]
    fn a_linear_density_with_its_gradient_is_left_alone() {
        let g = V2::new(3.0, -7.0);
        let (pos, rho, vol, nbrs, h) = patch(|x| 1000.0 + g.dot(&x));
        let grad = vec![g; pos.len()];
        let d = diffusion(&pos, &rho, &vol, &grad, &nbrs, h);
        // ρ_j − ρ_i carries the rounding of two densities of ~1000 (about 2ε ρ each, the
        // difference then doubled), the exact part cancels: per pair |s| 8ε ρ V at most
        let kernel = ScaledKernel::<CubicSpline, 2>::new(h);
        let s_max = (1..200)
            .map(|k| kernel.value_radial((k as f64 * 0.01 * h).powi(2)).1.abs())
            .fold(0.0, f64::max);
        let rho_max = rho.iter().fold(0.0f64, |a, &r| a.max(r));
        let pairs = (0..pos.len()).map(|i| nbrs.row(i).len()).max().unwrap() as f64;
        let bound = 0.1 * h * 20.0 * pairs * s_max * 8.0 * f64::EPSILON * rho_max * vol[0];
        let worst = d.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            worst <= bound,
            "largest rate {worst:e} against the round-off bound {bound:e}"
        );
        // the same field without the gradient term is diffused at the edges: the bound bites
        let bare = diffusion(&pos, &rho, &vol, &vec![V2::zeros(); pos.len()], &nbrs, h);
        assert!(bare.iter().any(|x| x.abs() > 1e6 * bound));
    }

    /// The term moves density between neighbours: Σ_i V_i Dρ_i/dt = 0 to round-off, and it
    /// damps a particle-scale ripple (the rate opposes the ripple where it is largest).
    #[test]
    fn conserves_the_volume_weighted_density_and_damps_a_ripple() {
        let k = std::f64::consts::PI / 0.1; // a wave of two lattice spacings
        let ripple = |x: V2| (k * x.x).cos() * (k * x.y).cos();
        let (pos, rho, vol, nbrs, h) = patch(|x| 1000.0 + 2.0 * ripple(x));
        let grad = vec![V2::zeros(); pos.len()];
        let d = diffusion(&pos, &rho, &vol, &grad, &nbrs, h);
        let total: f64 = d.iter().zip(&vol).map(|(d, v)| d * v).sum();
        let scale: f64 = d.iter().zip(&vol).map(|(d, v)| (d * v).abs()).sum();
        assert!(
            total.abs() <= 16.0 * f64::EPSILON * scale,
            "Σ V Dρ/dt = {total:e} against Σ |V Dρ/dt| = {scale:e}"
        );
        // interior nodes at a crest or trough of the ripple
        let interior = |x: V2| x.x > 0.3 && x.x < 0.8 && x.y > 0.3 && x.y < 0.8;
        let mut checked = 0;
        for i in 0..pos.len() {
            let r = ripple(pos[i]);
            if interior(pos[i]) && r.abs() > 0.7 {
                assert!(d[i] * r < 0.0, "node {i}: rate {} at ripple {r}", d[i]);
                checked += 1;
            }
        }
        assert!(checked > 5, "only {checked} nodes checked");
    }
}
