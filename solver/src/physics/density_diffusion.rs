//! δ-SPH density diffusion (Molteni & Colagrossi 2009, Comput. Phys. Commun. 180:861): a
//! stabiliser the paper does not use. It adds to the continuity equation (eq. 29) a diffusive
//! term that damps density (and so pressure) noise, the noise violent impacts feed:
//!
//! Dρ_i/dt += δ h c₀ Σ_j ψ_ij·∇_i W(x_i − x_j) V_j
//!
//! over the fluid neighbours j of fluid particle i (no flux through walls). The plain term,
//! ψ_ij = 2(ρ_j − ρ_i)(x_j − x_i)/|x_j − x_i|², diffuses every non-uniform density, the
//! hydrostatic profile too, out through a free surface (Antuono et al. 2010 §2). Each form
//! ([`DensityDiffusionForm`]) takes out of ρ_j − ρ_i the part it must leave alone:
//!
//! - **gradient** (Antuono, Colagrossi, Marrone & Molteni 2010, Comput. Phys. Commun. 181:532,
//!   eq. 7): ψ_ij = 2(ρ_j − ρ_i)x_ji/|x_ji|² − (∇ρ_i + ∇ρ_j). With ∇_i W = (x_i − x_j)·s,
//!   s = W′/|r| (< 0), each pair contributes (−s)[2(ρ_j − ρ_i) − (∇ρ_i + ∇ρ_j)·x_ji] V_j, so the
//!   term needs no division by |r|². For ρ = a + G·x with the exact gradient G every pair gives
//!   zero, and for a quadratic ρ too (the bracket is the trapezoidal rule's error, cubic in
//!   |x_ji|): long waves, the acoustic modes of a tank among them, are damped only at O(h³k⁴).
//!   The nodal gradients are those of the run's shape functions,
//!   ∇ρ_i = Σ_j (ρ_j − ρ_i) ∇N_j(x_i), exact for linear ρ with MLS.
//! - **hydrostatic** (after Fourtakas, Domínguez, Vacondio & Rogers 2019, Comput. Fluids
//!   190:346, who take the hydrostatic density difference out of the plain term): each pair
//!   compares Φ = h(ρ) − g·x, h the specific enthalpy of eq. 16
//!   ([`crate::physics::Material::enthalpy`]), which is the same everywhere in a fluid at
//!   rest (∇h = ∇p/ρ = g), at any depth and for any direction of g. The pair's density
//!   difference is (Φ_j − Φ_i) w̄_ij, w = ρ/(dp/dρ) = 1/h′(ρ) (the plain ρ_j − ρ_i to first
//!   order without gravity), so ψ_ij = (Φ_j − Φ_i)(w_i + w_j) x_ji/|x_ji|² and each pair
//!   contributes (−s)(Φ_j − Φ_i)(w_i + w_j) V_j. Where Fourtakas et al. linearise the
//!   hydrostatic difference from a free surface (ρ₀ g z_ji/c₀²), Φ makes the term vanish to
//!   round-off for the discrete equilibrium of eq. 16 ([`crate::physics::Material::equilibrium_density`]).
//!   Away from rest it is the plain term's Laplacian, δ h c₀ ∇²ρ to leading order: a long wave
//!   of wavenumber k is damped at the rate δ h c₀ k², O(h), and a free surface sees the plain
//!   term's one-sided sum for whatever is not hydrostatic.
//!
//! ψ_ij is antisymmetric in the pair, ∇_i W too, so Σ_i V_i (Dρ_i/dt) = 0 over the fluid (to
//! round-off) in either form: the term moves density between neighbours and creates none.

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use crate::physics::Material;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

type V2 = Vector<2>;

/// `method.density_diffusion_form`: what the density diffusion leaves alone (module docs).
/// The default is the gradient form. The hydrostatic form damps the acoustic modes a start from
/// rest excites in a tank, which the gradient form leaves (its bracket vanishes for quadratic
/// densities), but it was measured less robust in violent impacts (README, "Known
/// limitations": a coarse dam break at Ma ≈ 0.3 throws a particle over the wall with it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DensityDiffusionForm {
    /// Antuono et al.'s gradient term: linear (and quadratic) densities.
    #[default]
    Gradient,
    /// The hydrostatic part (after Fourtakas et al. 2019): a fluid at rest under gravity.
    Hydrostatic,
}

/// The fluid nodes the term reads (the first `drho.len()` nodes of the arrays are fluid).
pub struct DiffusionNodes<'a> {
    pub positions: &'a [V2],
    pub densities: &'a [f64],
    /// Nodal volumes V = M/ρ (m²).
    pub volumes: &'a [f64],
    /// ∇ρ at every fluid node (kg/m⁴).
    pub gradients: &'a [V2],
    pub neighbours: &'a NeighbourList,
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
}

/// Adds δ h c₀ Σ_j ψ_ij·∇_i W_ij V_j of the gradient form to `drho[i]` (kg/m³/s) for every
/// fluid particle i < `drho.len()`, over its fluid neighbours. `delta` is the dimensionless δ
/// (0.1 in Antuono et al.), `h` the smoothing length (m), `c0` the reference sound speed
/// (m/s). One parallel loop over particles, each writing only its own entry: deterministic
/// for any thread count.
pub fn add_density_diffusion<K: Kernel>(
    nodes: &DiffusionNodes,
    delta: f64,
    h: f64,
    c0: f64,
    drho: &mut [f64],
) {
    let DiffusionNodes {
        positions: pos,
        densities: rho,
        volumes: vol,
        gradients: grad,
        neighbours: nbrs,
        periodic,
    } = *nodes;
    let pairs = DiffusionPairs {
        positions: pos,
        volumes: vol,
        neighbours: nbrs,
        periodic,
        fluid: drho.len(),
        scale: delta * h * c0,
        bracket: GradientBracket {
            densities: rho,
            gradients: grad,
        },
    };
    pairs.add_to::<K>(h, drho);
}

/// Φ = h(ρ) − g·x (m²/s²) and w = ρ/(dp/dρ) (kg s²/m⁵) of a fluid node at `x` with density
/// `rho` under gravity `g` (m/s²): what the hydrostatic form reads of it.
#[inline]
pub fn hydrostatic_potential(material: &Material, g: V2, x: V2, rho: f64) -> [f64; 2] {
    [
        material.enthalpy(rho) - g.dot(&x),
        rho / material.pressure_slope(rho),
    ]
}

/// The fluid nodes the hydrostatic form reads.
pub struct HydrostaticDiffusionNodes<'a> {
    pub positions: &'a [V2],
    /// Nodal volumes V = M/ρ (m²).
    pub volumes: &'a [f64],
    /// [Φ, w] of every fluid node ([`hydrostatic_potential`]).
    pub potentials: &'a [[f64; 2]],
    pub neighbours: &'a NeighbourList,
    /// The periodic axes the positions wrap on (the potentials take no body force along
    /// them, [`crate::periodic::Periodicity::open_part`]).
    pub periodic: Periodicity<2>,
}

/// Adds δ h c₀ Σ_j ψ_ij·∇_i W_ij V_j of the hydrostatic form to `drho[i]` (kg/m³/s), as
/// [`add_density_diffusion`] does for the gradient form.
pub fn add_hydrostatic_density_diffusion<K: Kernel>(
    nodes: &HydrostaticDiffusionNodes,
    delta: f64,
    h: f64,
    c0: f64,
    drho: &mut [f64],
) {
    let HydrostaticDiffusionNodes {
        positions: pos,
        volumes: vol,
        potentials: phi,
        neighbours: nbrs,
        periodic,
    } = *nodes;
    let pairs = DiffusionPairs {
        positions: pos,
        volumes: vol,
        neighbours: nbrs,
        periodic,
        fluid: drho.len(),
        scale: delta * h * c0,
        bracket: HydrostaticBracket { potentials: phi },
    };
    pairs.add_to::<K>(h, drho);
}

/// The pair bracket b_ij of a form, ψ_ij·∇_i W_ij = (−s) b_ij with s = W′/|r|.
pub trait Bracket: Sync {
    /// b_ij for the fluid pair (i, j) at separation `r` = x_j − x_i.
    fn of(&self, i: usize, j: usize, r: V2) -> f64;
}

/// The gradient form's bracket 2(ρ_j − ρ_i) − (∇ρ_i + ∇ρ_j)·x_ji.
#[derive(Clone, Copy)]
pub struct GradientBracket<'a> {
    pub densities: &'a [f64],
    /// ∇ρ at every fluid node (kg/m⁴).
    pub gradients: &'a [V2],
}

impl Bracket for GradientBracket<'_> {
    #[inline(always)]
    fn of(&self, i: usize, j: usize, r: V2) -> f64 {
        let (rho, grad) = (self.densities, self.gradients);
        2.0 * (rho[j] - rho[i]) - (grad[i] + grad[j]).dot(&r)
    }
}

/// The hydrostatic form's bracket (Φ_j − Φ_i)(w_i + w_j).
#[derive(Clone, Copy)]
pub struct HydrostaticBracket<'a> {
    /// [Φ, w] of every fluid node ([`hydrostatic_potential`]).
    pub potentials: &'a [[f64; 2]],
}

impl Bracket for HydrostaticBracket<'_> {
    #[inline(always)]
    fn of(&self, i: usize, j: usize, _: V2) -> f64 {
        let ([pi, wi], [pj, wj]) = (self.potentials[i], self.potentials[j]);
        (pj - pi) * (wi + wj)
    }
}

/// The pair sums of one form over the first `fluid` nodes: its own pass
/// ([`DiffusionPairs::add_to`]) or summed in the hourglass control's pair loop, which reads
/// the same pairs and their kernel ([`crate::physics::add_hourglass_control_and_density_diffusion`]).
pub struct DiffusionPairs<'a, B: Bracket> {
    pub positions: &'a [V2],
    /// Nodal volumes V = M/ρ (m²).
    pub volumes: &'a [f64],
    pub neighbours: &'a NeighbourList,
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
    /// The fluid nodes, which alone take part (no flux through walls).
    pub fluid: usize,
    /// δ h c₀ (m²/s).
    pub scale: f64,
    pub bracket: B,
}

impl<B: Bracket> DiffusionPairs<'_, B> {
    /// drho[i] += scale Σ_j (−s_ij) b_ij V_j over the fluid neighbours j of every fluid node
    /// i < `drho.len()`, s = W′/|r| of kernel K at smoothing length `h`.
    pub fn add_to<K: Kernel>(&self, h: f64, drho: &mut [f64]) {
        let kernel = ScaledKernel::<K, 2>::new(h);
        drho.par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, d)| *d += self.scale * self.row_sum(&kernel, i));
    }

    /// Σ_j (−s_ij) b_ij V_j over node i's fluid neighbours, in row order, one pair at a time.
    #[inline]
    pub fn row_sum<K: Kernel>(&self, kernel: &ScaledKernel<K, 2>, i: usize) -> f64 {
        let (pos, vol) = (self.positions, self.volumes);
        let xi = pos[i];
        let mut sum = 0.0;
        for &j in self.neighbours.row(i) {
            let j = j as usize;
            if j >= self.fluid {
                continue; // no flux through walls
            }
            let r = self.periodic.separation(pos[j], xi);
            let (_, s) = kernel.value_radial(r.norm_squared());
            sum -= s * self.bracket.of(i, j, r) * vol[j];
        }
        sum
    }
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
            periodic: Default::default(),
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

    /// The hydrostatic form of [`patch`]'s nodes with densities `rho`, gravity `g`, water with
    /// c₀ = 20 m/s.
    fn hydrostatic(pos: &[V2], rho: &[f64], nbrs: &NeighbourList, h: f64, g: V2) -> Vec<f64> {
        let material = water();
        let phi: Vec<[f64; 2]> = pos
            .iter()
            .zip(rho)
            .map(|(&x, &r)| hydrostatic_potential(&material, g, x, r))
            .collect();
        let vol = vec![DX * DX; pos.len()];
        let nodes = HydrostaticDiffusionNodes {
            positions: pos,
            volumes: &vol,
            potentials: &phi,
            neighbours: nbrs,
            periodic: Default::default(),
        };
        let mut drho = vec![0.0; pos.len()];
        add_hydrostatic_density_diffusion::<CubicSpline>(&nodes, 0.1, h, 20.0, &mut drho);
        drho
    }

    fn water() -> Material {
        Material::with_sound_speed(1000.0, 0.0, 20.0, 7.0)
    }

    /// A fluid at rest under gravity, in the equilibrium of eq. 16 (not linear in depth), feels
    /// nothing from the hydrostatic form, at the patch's edges (free surfaces) too and for a
    /// gravity along no lattice axis; the plain term and the gradient form, whose gradient
    /// term removes only the linear part, do diffuse it.
    #[test]
    fn the_hydrostatic_form_leaves_a_fluid_at_rest_alone() {
        let material = water();
        let g = V2::new(3.0, -7.0);
        let gn = g.norm();
        // depth along g, zero at the patch's highest corner
        let top = [
            V2::new(0.0, 0.0),
            V2::new(0.0, 1.2),
            V2::new(1.2, 0.0),
            V2::new(1.2, 1.2),
        ]
        .iter()
        .map(|x| g.dot(x) / gn)
        .fold(f64::INFINITY, f64::min);
        let depth = |x: V2| g.dot(&x) / gn - top;
        let (pos, rho, vol, nbrs, h) = patch(|x| material.equilibrium_density(gn, depth(x)));
        let d = hydrostatic(&pos, &rho, &nbrs, h, g);
        // Φ = h(ρ) − g·x rounds to a few ε of c₀²/(γ − 1) (the enthalpy's scale) plus |g·x|,
        // its differences to twice that; w = ρ/(dp/dρ) ≤ ρ_max/c₀²
        let kernel = ScaledKernel::<CubicSpline, 2>::new(h);
        let s_max = (1..200)
            .map(|k| kernel.value_radial((k as f64 * 0.01 * h).powi(2)).1.abs())
            .fold(0.0, f64::max);
        let pairs = (0..pos.len()).map(|i| nbrs.row(i).len()).max().unwrap() as f64;
        let rho_max = rho.iter().fold(0.0f64, |a, &r| a.max(r));
        let phi_err = 16.0 * f64::EPSILON * (20.0f64.powi(2) / 6.0 + gn * 1.2 * 2f64.sqrt());
        let w_max = rho_max / 20.0f64.powi(2);
        let bound = 0.1 * h * 20.0 * pairs * s_max * phi_err * 2.0 * w_max * vol[0];
        let worst = d.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        assert!(
            worst <= bound,
            "largest rate {worst:e} against the round-off bound {bound:e}"
        );
        let bare = diffusion(&pos, &rho, &vol, &vec![V2::zeros(); pos.len()], &nbrs, h);
        assert!(bare.iter().any(|x| x.abs() > 1e6 * bound));
        // the gradient form with the densities' exact gradients: only the linear part goes
        let grad: Vec<V2> = rho
            .iter()
            .map(|&r| g * (r / material.pressure_slope(r)))
            .collect();
        let gradient = diffusion(&pos, &rho, &vol, &grad, &nbrs, h);
        assert!(gradient.iter().any(|x| x.abs() > 100.0 * bound));
    }

    /// A long wave, here a quadratic density with no gravity: the gradient form with the exact
    /// gradients leaves it alone (its pair bracket is the trapezoidal rule's error, zero for a
    /// quadratic), the hydrostatic form diffuses it at δ h c₀ ∇²ρ in the interior, to the
    /// accuracy of the plain term's Laplacian on a jittered lattice with volumes dx².
    #[test]
    fn the_hydrostatic_form_damps_a_long_wave_the_gradient_form_leaves() {
        let (a, c) = (1.0, V2::new(0.55, 0.55)); // ρ = ρ₀ + a|x − c|², kg/m⁵
        let (pos, rho, vol, nbrs, h) = patch(|x| 1000.0 + a * (x - c).norm_squared());
        let d = hydrostatic(&pos, &rho, &nbrs, h, V2::zeros());
        let grad: Vec<V2> = pos.iter().map(|&x| (x - c) * (2.0 * a)).collect();
        let gradient = diffusion(&pos, &rho, &vol, &grad, &nbrs, h);
        let exact = 0.1 * h * 20.0 * 4.0 * a;
        let interior = |x: V2| x.x > 0.3 && x.x < 0.8 && x.y > 0.3 && x.y < 0.8;
        let mut ratios = Vec::new();
        for i in (0..pos.len()).filter(|&i| interior(pos[i])) {
            ratios.push(d[i] / exact);
            assert!(
                gradient[i].abs() <= 1e-9 * exact,
                "node {i}: the gradient form's rate {:e}",
                gradient[i]
            );
        }
        let (lo, hi) = ratios
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, u), &r| (l.min(r), u.max(r)));
        let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
        assert!(ratios.len() > 10);
        assert!(
            (mean - 1.0).abs() < 0.05 && lo > 0.5 && hi < 1.5,
            "rate over δ h c₀ ∇²ρ: mean {mean}, range {lo}–{hi}"
        );
    }

    /// The hydrostatic form conserves Σ_i V_i ρ_i to round-off under gravity too.
    #[test]
    fn the_hydrostatic_form_conserves_the_volume_weighted_density() {
        let k = std::f64::consts::PI / 0.1;
        let (pos, rho, vol, nbrs, h) =
            patch(|x| 1000.0 + 2.0 * (k * x.x).cos() * (k * x.y).cos() + 3.0 * x.y);
        let d = hydrostatic(&pos, &rho, &nbrs, h, V2::new(0.0, -9.81));
        let total: f64 = d.iter().zip(&vol).map(|(d, v)| d * v).sum();
        let scale: f64 = d.iter().zip(&vol).map(|(d, v)| (d * v).abs()).sum();
        assert!(
            total.abs() <= 16.0 * f64::EPSILON * scale,
            "Σ V Dρ/dt = {total:e} against Σ |V Dρ/dt| = {scale:e}"
        );
    }
}
