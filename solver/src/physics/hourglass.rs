//! Hourglass control of the pair velocity residual, after Ganzenmüller (An hourglass control
//! algorithm for Lagrangian Smooth Particle Hydrodynamics, CMAME 286:87–106, 2015): a
//! stabiliser the paper does not use.
//!
//! The nodal velocity gradients L_i = Σ_j (v_j − v_i) ⊗ ∇N_j(x_i) explain a pair's relative
//! velocity up to the residual
//!
//! ε_ij = v_ij − ½(L_i + L_j) x_ij,  v_ij = v_i − v_j, x_ij = x_i − x_j,
//!
//! which is what a particle-scale (hourglass) mode consists of and what the Galerkin operators
//! with nodal integration do not see. Monaghan's pair viscosity applied to that residual instead
//! of the whole relative velocity, for approaching and receding pairs alike,
//!
//! dv_i/dt += −Σ_j M_j Π_ij ∇_i W(x_ij),  Π_ij = −β c̄_ij h (ε_ij·x_ij) / (ρ̄_ij (|x_ij|² + 0.01 h²)),
//!
//! vanishes for every velocity field the basis reproduces (a linear field with MLS: rigid
//! motion, the elliptical drop's affine flow), so it does not damp them as the artificial
//! viscosity does. ε_ij·x_ij is symmetric in the pair and ∇W antisymmetric and along x_ij, so
//! the pair forces cancel (linear momentum) and are central (angular momentum): both are
//! conserved exactly. Unlike Monaghan's term its power is not of one sign for every field (the
//! residual and the relative velocity differ). Only fluid–fluid pairs take part (wall nodes
//! have no velocity gradient of their own).

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::{Tensor, Vector};
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use crate::physics::density_diffusion::{Bracket, DiffusionPairs};
use rayon::prelude::*;
use wide::f64x4;

type V2 = Vector<2>;

/// Which force the hourglass control's pair residual gives (`method.hourglass_form`).
///
/// Both start from the same pair terms κ_ij u_ij, u_ij = ε_ij·x_ij, κ_ij ≥ 0 (Monaghan's
/// coefficient with α = β). The pair form applies them along x_ij and stops there: its
/// power is not of one sign. The adjoint form is the force of the dissipation function
/// D = ¼ Σ_i Σ_j κ_ij u_ij² over the velocities, F = −∂D/∂v, which adds the residual's
/// dependence on the nodal gradients L_i to the pair form. Its power is −2D ≤ 0 for any field
/// when the wall nodes' velocities do not move with the fluid's, and D is unchanged by rigid
/// motion wherever the shape functions reproduce linear fields. So the adjoint form conserves
/// linear and angular momentum, and vanishes for every field the basis reproduces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HourglassForm {
    /// Monaghan's pair force on the residual, after Ganzenmüller (2015); the default.
    #[default]
    Pair,
    /// The pair force and the gradients' part of −∂D/∂v.
    Adjoint,
}

/// The nodes the hourglass term reads: the fluid nodes first (`gradients.len()` of them, with
/// their velocity gradients), then any wall nodes, with their neighbour rows.
pub struct HourglassNodes<'a> {
    pub positions: &'a [V2],
    pub velocities: &'a [V2],
    pub densities: &'a [f64],
    pub masses: &'a [f64],
    /// L_i = ∂v/∂x at the fluid nodes (1/s).
    pub gradients: &'a [Tensor<2>],
    /// c(ρ_i) of the same nodes as `gradients` (eq. 38), computed once per node, not per pair.
    pub sound_speeds: &'a [f64],
    pub neighbours: &'a NeighbourList,
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
}

/// What the pair loop reads of a node, in one record: position, velocity, velocity gradient
/// (row by row), sound speed, density and mass ([`Record::X`] …). A neighbour's data is then
/// one gather from two cache lines instead of one from each of six arrays.
#[derive(Clone, Copy, Default)]
#[repr(C, align(32))]
struct Record([f64; 12]);

impl Record {
    const X: usize = 0;
    const V: usize = 2;
    const G: usize = 4;
    const C: usize = 8;
    const RHO: usize = 9;
    const M: usize = 10;
}

/// The hourglass control's work array, kept by the caller so that a step does not allocate.
#[derive(Clone, Default)]
pub struct HourglassScratch {
    records: Vec<Record>,
}

impl HourglassScratch {
    pub fn heap_bytes(&self) -> usize {
        self.records.capacity() * std::mem::size_of::<Record>()
    }

    /// The records of the first `n` nodes (the fluid's; those past `nodes.gradients`, inlet
    /// particles, without a gradient or sound speed, which no hourglass lane reads).
    fn fill(&mut self, nodes: &HourglassNodes, n: usize) -> &[Record] {
        let nf = nodes.gradients.len();
        self.records.resize(n, Record::default());
        self.records
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, r)| {
                let (x, v) = (nodes.positions[k], nodes.velocities[k]);
                let (g, c) = if k < nf {
                    (nodes.gradients[k], nodes.sound_speeds[k])
                } else {
                    (Tensor::<2>::zeros(), 0.0)
                };
                *r = Record([
                    x.x,
                    x.y,
                    v.x,
                    v.y,
                    g[(0, 0)],
                    g[(0, 1)],
                    g[(1, 0)],
                    g[(1, 1)],
                    c,
                    nodes.densities[k],
                    nodes.masses[k],
                    0.0,
                ]);
            });
        &self.records
    }
}

/// Adds the hourglass-control acceleration to `acc[i]` for every fluid node i. `beta` is the
/// coefficient β (–), `h` the smoothing length (m). One parallel loop over particles, each
/// writing only its own entry: deterministic for any thread count.
pub fn add_hourglass_control<K: Kernel>(
    nodes: &HourglassNodes,
    (beta, h): (f64, f64),
    scratch: &mut HourglassScratch,
    acc: &mut [V2],
) {
    let nf = nodes.gradients.len();
    let records = scratch.fill(nodes, nf);
    acc[..nf]
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, a)| *a += hourglass_row::<K, ()>(nodes, records, (beta, h), &(), i).0);
}

/// [`add_hourglass_control`] and, in the same pair loop, the density diffusion's rates
/// `rates[i]` = δ h c₀ Σ_j (−s_ij) b_ij V_j of every fluid node i < `diffusion.fluid`: the
/// two terms read the same pairs at the same positions x^k, so their separations, distances
/// and kernel gradients are formed once. Each sum keeps its own pass's order and operations:
/// the same bits as the two passes one after the other (tested). The rates are of ρ^k, which
/// the kick does not change; the caller adds them to the continuity rates after that pass.
/// Inlet particles (fluid nodes past `nodes.gradients`) take no part in the hourglass
/// control but do in the diffusion, their rows summed one pair at a time as in its own pass.
pub fn add_hourglass_control_and_density_diffusion<K: Kernel, B: Bracket>(
    nodes: &HourglassNodes,
    (beta, h): (f64, f64),
    diffusion: &DiffusionPairs<B>,
    scratch: &mut HourglassScratch,
    (acc, rates): (&mut [V2], &mut [f64]),
) {
    let (nd, hourglass_nodes) = (diffusion.fluid, nodes.gradients.len());
    // the diffusion's fluid holds the hourglass control's (and the inlet particles after it)
    assert!(
        nd >= hourglass_nodes,
        "the diffusion's nodes cover the hourglass control's"
    );
    let records = scratch.fill(nodes, nd);
    acc[..nd]
        .par_iter_mut()
        .zip(&mut rates[..nd])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, (a, d))| {
            let (force, rate) = hourglass_row::<K, _>(nodes, records, (beta, h), diffusion, i);
            if i < hourglass_nodes {
                *a += force;
            }
            *d = diffusion.scale * rate;
        });
}

/// What the hourglass pair loop sums besides its own term, per lane of four pairs.
trait PairSum: Sync {
    /// Whether anything is summed (no lanes, no work, when not).
    const ON: bool;
    /// The nodes below this take part.
    fn fluid(&self) -> usize;
    /// Node i's whole row, one pair at a time (for rows the hourglass control does not take).
    fn row<K: Kernel>(&self, kernel: &ScaledKernel<K, 2>, i: usize) -> f64;
    /// Node i's term of the pair (i, j), at separation `r` = x_j − x_i with s = W′/|r|.
    fn pair(&self, i: usize, j: usize, r: V2, s: f64) -> f64;
}

/// Nothing besides the hourglass control.
impl PairSum for () {
    const ON: bool = false;
    fn fluid(&self) -> usize {
        0
    }
    fn row<K: Kernel>(&self, _: &ScaledKernel<K, 2>, _: usize) -> f64 {
        0.0
    }
    fn pair(&self, _: usize, _: usize, _: V2, _: f64) -> f64 {
        0.0
    }
}

impl<B: Bracket> PairSum for DiffusionPairs<'_, B> {
    const ON: bool = true;
    fn fluid(&self) -> usize {
        self.fluid
    }
    fn row<K: Kernel>(&self, kernel: &ScaledKernel<K, 2>, i: usize) -> f64 {
        self.row_sum(kernel, i)
    }
    #[inline(always)]
    fn pair(&self, i: usize, j: usize, r: V2, s: f64) -> f64 {
        s * self.bracket.of(i, j, r) * self.volumes[j]
    }
}
/// Node i's hourglass acceleration and the sum `extra` adds over the same row (zero for the
/// nodes that take no part in either).
#[inline(always)]
fn hourglass_row<K: Kernel, E: PairSum>(
    nodes: &HourglassNodes,
    records: &[Record],
    (beta, h): (f64, f64),
    extra: &E,
    i: usize,
) -> (V2, f64) {
    let kernel = ScaledKernel::<K, 2>::new(h);
    let eps = 0.01 * h * h;
    let (nbrs, periodic) = (nodes.neighbours, nodes.periodic);
    let nf = nodes.gradients.len();
    if i >= nf {
        // an inlet particle: no hourglass control, its row of the other sum alone
        return (V2::zeros(), extra.row(&kernel, i));
    }
    let ne = extra.fluid();
    let row = nbrs.row(i);
    let Record(ri) = records[i];
    let xi = V2::new(ri[Record::X], ri[Record::X + 1]);
    let (mut sum, mut other) = (V2::zeros(), 0.0);
    // four pairs at a time: the divisions and the square root, which bound this loop, run
    // packed, with the operations of the scalar pair term lane by lane ([`pair_term`]); the
    // terms are then summed in row order, as before (the same bits)
    for js in row.chunks(4) {
        // lanes past the row's end and pairs that take no part (wall nodes, the node itself)
        // read node i and are not added
        let lane = |l: usize, n: usize| match js.get(l) {
            Some(&j) if (j as usize) < n && j as usize != i => Some(j as usize),
            _ => None,
        };
        let lanes = [lane(0, nf), lane(1, nf), lane(2, nf), lane(3, nf)];
        let others = if E::ON {
            [lane(0, ne), lane(1, ne), lane(2, ne), lane(3, ne)]
        } else {
            [None; 4]
        };
        if lanes.iter().chain(&others).all(Option::is_none) {
            continue;
        }
        let js = lanes.map(|l| l.unwrap_or(i));
        // the positions of every pair either sum takes (the other sum's nodes may be inlet
        // particles, which have no velocity gradient: the hourglass lanes read node i there)
        let at_pos: [usize; 4] = std::array::from_fn(|l| others[l].unwrap_or(js[l]));
        let rj = js.map(|j| &records[j].0);
        // field k of the four lanes' records, and node i's
        let at = |k: usize| f64x4::new(rj.map(|r| r[k]));
        let own = |k: usize| f64x4::splat(ri[k]);
        let pj = at_pos.map(|j| {
            let r = &records[j].0;
            periodic.near(V2::new(r[Record::X], r[Record::X + 1]), xi)
        });
        let rx = f64x4::splat(xi.x) - f64x4::new(pj.map(|p| p.x));
        let ry = f64x4::splat(xi.y) - f64x4::new(pj.map(|p| p.y));
        // (G_i + G_j) r, row by row: (G00 rx + G01 ry, G10 rx + G11 ry)
        let g = |r: usize, c: usize| own(Record::G + 2 * r + c) + at(Record::G + 2 * r + c);
        let half = f64x4::splat(0.5);
        let ex = (own(Record::V) - at(Record::V)) - (g(0, 0) * rx + g(0, 1) * ry) * half;
        let ey = (own(Record::V + 1) - at(Record::V + 1)) - (g(1, 0) * rx + g(1, 1) * ry) * half;
        let c = half * (own(Record::C) + at(Record::C));
        let u = ex * rx + ey * ry;
        let r2 = rx * rx + ry * ry;
        let pi = monaghan_pi4(beta, h, eps, u, r2, c, own(Record::RHO) + at(Record::RHO));
        let (_, s) = kernel.value_radial4(r2);
        let f = at(Record::M) * pi;
        let (tx, ty) = ((rx * s) * f, (ry * s) * f);
        let (tx, ty) = (tx.to_array(), ty.to_array());
        for l in 0..4 {
            if lanes[l].is_some() {
                sum -= V2::new(tx[l], ty[l]);
            }
        }
        if E::ON {
            // the other sum one pair at a time: packing its gathers too was slower (the
            // a/dx = 80 dam break: 3.24 against 3.06 ms for the fused pass, three runs each)
            let (rx, ry, s) = (rx.to_array(), ry.to_array(), s.to_array());
            for (l, j) in others.iter().enumerate() {
                if let Some(j) = *j {
                    // x_j − x_i, the other pass's separation: a negation, exact
                    other -= extra.pair(i, j, V2::new(-rx[l], -ry[l]), s[l]);
                }
            }
        }
    }
    (sum, other)
}

/// [`crate::physics::artificial_viscosity::monaghan_pi`] of four pairs, the same operations lane by lane.
#[inline(always)]
fn monaghan_pi4(
    alpha: f64,
    h: f64,
    eps: f64,
    u_dot_r: f64x4,
    r2: f64x4,
    c_mean: f64x4,
    rho_sum: f64x4,
) -> f64x4 {
    let mu = f64x4::splat(h) * u_dot_r / (r2 + f64x4::splat(eps));
    f64x4::splat(-alpha) * c_mean * mu / (f64x4::splat(0.5) * rho_sum)
}

/// The hourglass acceleration node i takes from fluid node j ≠ i, one pair at a time: the term
/// [`add_hourglass_control`] sums four at a time in packed arithmetic (the reference its test
/// compares with, bit for bit).
#[cfg(test)]
fn pair_term<K: Kernel>(
    nodes: &HourglassNodes,
    kernel: &ScaledKernel<K, 2>,
    (beta, h, eps): (f64, f64, f64),
    i: usize,
    j: usize,
) -> V2 {
    use crate::physics::artificial_viscosity::monaghan_pi;
    let (pos, vel, grad_v, sound) = (
        nodes.positions,
        nodes.velocities,
        nodes.gradients,
        nodes.sound_speeds,
    );
    let r = pos[i] - nodes.periodic.near(pos[j], pos[i]);
    let residual = (vel[i] - vel[j]) - (grad_v[i] + grad_v[j]) * r * 0.5;
    let c = 0.5 * (sound[i] + sound[j]);
    let u = residual.dot(&r);
    let rho_sum = nodes.densities[i] + nodes.densities[j];
    let pi = monaghan_pi(beta, h, eps, u, r.norm_squared(), c, rho_sum);
    let (_, grad) = kernel.value_gradient(&r);
    grad * (nodes.masses[j] * pi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::physics::test_patch::{jittered_lattice, Rng, DX};
    use crate::physics::Material;

    /// Positions, velocities, densities, masses, velocity gradients, rows, h.
    type Patch = (
        Vec<V2>,
        Vec<V2>,
        Vec<f64>,
        Vec<f64>,
        Vec<Tensor<2>>,
        NeighbourList,
        f64,
    );

    fn setup(vel: impl Fn(V2) -> V2, grad: Tensor<2>) -> Patch {
        let mut rng = Rng::new(0x2545_f491_4f6c_dd1d);
        let pos = jittered_lattice(&mut rng);
        let v: Vec<V2> = pos.iter().map(|&x| vel(x)).collect();
        let rho: Vec<f64> = pos
            .iter()
            .map(|_| 1000.0 * (1.0 + 0.01 * rng.next()))
            .collect();
        let mass: Vec<f64> = rho.iter().map(|r| r * DX * DX).collect();
        let h = 1.3 * DX;
        let nbrs = NeighbourList::of_particles(&pos, 2.0 * h);
        let grads = vec![grad; pos.len()];
        (pos, v, rho, mass, grads, nbrs, h)
    }

    fn accelerations(s: &Patch) -> Vec<V2> {
        let (pos, vel, rho, mass, grads, nbrs, h) = s;
        let material = Material::with_sound_speed(1000.0, 0.0, 20.0, 7.0);
        let sound: Vec<f64> = rho.iter().map(|&r| material.sound_speed(r)).collect();
        let nodes = HourglassNodes {
            positions: pos,
            velocities: vel,
            densities: rho,
            masses: mass,
            gradients: grads,
            sound_speeds: &sound,
            neighbours: nbrs,
            periodic: Default::default(),
        };
        let mut acc = vec![V2::zeros(); pos.len()];
        add_hourglass_control::<CubicSpline>(&nodes, (1.0, *h), &mut Default::default(), &mut acc);
        acc
    }

    /// The packed loop sums the terms of [`pair_term`] in row order: the same bits as the pair
    /// loop it replaced, on random velocities and gradients, with the last nodes of the patch
    /// standing for wall nodes (in the rows, without gradients: they take no part).
    #[test]
    fn the_packed_pair_loop_gives_the_bits_of_the_scalar_one() {
        let mut rng = Rng::new(11);
        let (pos, _, rho, mass, _, nbrs, h) = setup(|_| V2::zeros(), Tensor::<2>::zeros());
        let vel: Vec<V2> = pos
            .iter()
            .map(|_| V2::new(rng.next(), rng.next()))
            .collect();
        let nf = pos.len() - 20;
        let grads: Vec<Tensor<2>> = (0..nf)
            .map(|_| Tensor::<2>::new(rng.next(), rng.next(), rng.next(), rng.next()) * 10.0)
            .collect();
        let sound: Vec<f64> = (0..nf).map(|_| 20.0 + rng.next()).collect();
        let nodes = HourglassNodes {
            positions: &pos,
            velocities: &vel,
            densities: &rho,
            masses: &mass,
            gradients: &grads,
            sound_speeds: &sound,
            neighbours: &nbrs,
            periodic: Default::default(),
        };
        let mut acc = vec![V2::new(0.25, -1.0); nf];
        add_hourglass_control::<CubicSpline>(&nodes, (0.5, h), &mut Default::default(), &mut acc);
        let kernel = ScaledKernel::<CubicSpline, 2>::new(h);
        for (i, a) in acc.iter().enumerate() {
            let mut sum = V2::zeros();
            for &j in nbrs.row(i) {
                let j = j as usize;
                if j < nf && j != i {
                    sum -= pair_term(&nodes, &kernel, (0.5, h, 0.01 * h * h), i, j);
                }
            }
            let expected = V2::new(0.25, -1.0) + sum;
            assert_eq!(a.map(f64::to_bits), expected.map(f64::to_bits), "node {i}");
        }
    }

    /// The fused pass gives the bits of the hourglass control and the density diffusion run
    /// one after the other, in both forms, on a patch whose last nodes stand for wall nodes
    /// (in the rows, in neither sum) and the ten before them for inlet particles (in the
    /// density diffusion only).
    #[test]
    fn the_fused_pass_gives_the_bits_of_the_two_passes() {
        use crate::physics::{DiffusionPairs, GradientBracket, HydrostaticBracket};
        let mut rng = Rng::new(23);
        let (pos, _, rho, mass, _, nbrs, h) = setup(|_| V2::zeros(), Tensor::<2>::zeros());
        let vel: Vec<V2> = pos
            .iter()
            .map(|_| V2::new(rng.next(), rng.next()))
            .collect();
        let (walls, inlets) = (20, 10);
        let nd = pos.len() - walls;
        let nf = nd - inlets;
        let grads: Vec<Tensor<2>> = (0..nf)
            .map(|_| Tensor::<2>::new(rng.next(), rng.next(), rng.next(), rng.next()) * 10.0)
            .collect();
        let sound: Vec<f64> = (0..nf).map(|_| 20.0 + rng.next()).collect();
        let vol: Vec<f64> = mass.iter().zip(&rho).map(|(m, r)| m / r).collect();
        let rho_grad: Vec<V2> = (0..nd)
            .map(|_| V2::new(rng.next(), rng.next()) * 50.0)
            .collect();
        let phi: Vec<[f64; 2]> = (0..nd).map(|_| [rng.next(), 1.0 + rng.next()]).collect();
        let nodes = HourglassNodes {
            positions: &pos,
            velocities: &vel,
            densities: &rho,
            masses: &mass,
            gradients: &grads,
            sound_speeds: &sound,
            neighbours: &nbrs,
            periodic: Default::default(),
        };
        fn pairs<'a, B: Bracket>(
            (pos, vol, nbrs): (&'a [V2], &'a [f64], &'a NeighbourList),
            (nd, h): (usize, f64),
            bracket: B,
        ) -> DiffusionPairs<'a, B> {
            DiffusionPairs {
                positions: pos,
                volumes: vol,
                neighbours: nbrs,
                periodic: Default::default(),
                fluid: nd,
                scale: 0.1 * h * 20.0,
                bracket,
            }
        }
        let at = (&pos[..], &vol[..], &nbrs);
        fn check<B: Bracket>(nodes: &HourglassNodes, pairs: &DiffusionPairs<B>, h: f64) {
            let nd = pairs.fluid;
            let start = vec![V2::new(0.25, -1.0); nd];
            let mut acc = start.clone();
            add_hourglass_control::<CubicSpline>(
                nodes,
                (0.5, h),
                &mut Default::default(),
                &mut acc,
            );
            let mut rates = vec![0.0; nd];
            pairs.add_to::<CubicSpline>(h, &mut rates);
            let (mut fused_acc, mut fused_rates) = (start, vec![f64::NAN; nd]);
            add_hourglass_control_and_density_diffusion::<CubicSpline, _>(
                nodes,
                (0.5, h),
                pairs,
                &mut Default::default(),
                (&mut fused_acc, &mut fused_rates),
            );
            for i in 0..nd {
                assert_eq!(
                    acc[i].map(f64::to_bits),
                    fused_acc[i].map(f64::to_bits),
                    "{i}"
                );
                assert_eq!(rates[i].to_bits(), fused_rates[i].to_bits(), "node {i}");
            }
            assert!(rates.iter().any(|&r| r != 0.0));
        }
        let gradient = GradientBracket {
            densities: &rho,
            gradients: &rho_grad,
        };
        check(&nodes, &pairs(at, (nd, h), gradient), h);
        let hydrostatic = HydrostaticBracket { potentials: &phi };
        check(&nodes, &pairs(at, (nd, h), hydrostatic), h);
    }

    /// A linear velocity field with its exact gradient (a rigid rotation plus a stretch) has no
    /// residual: the term is round-off against what it would be if the gradient were not
    /// subtracted (L = 0, the field then acts like Monaghan's viscosity on every pair). The
    /// residual of a pair is a difference of velocities of size |G| L_patch, so it rounds at
    /// ε times that, against |G| r for the unsubtracted one: ε L_patch/r ≈ 12 ε, and 1e3 ε
    /// leaves room for the pair sums.
    #[test]
    fn a_linear_velocity_field_is_not_damped() {
        let g = Tensor::<2>::new(0.5, -2.0, 2.0, -0.5);
        let field = |x: V2| V2::new(0.3, -0.1) + g * x;
        let worst = |acc: Vec<V2>| acc.iter().map(|a| a.norm()).fold(0.0, f64::max);
        let exact = worst(accelerations(&setup(field, g)));
        let unsubtracted = worst(accelerations(&setup(field, Tensor::<2>::zeros())));
        assert!(unsubtracted > 0.0);
        assert!(
            exact <= 1e3 * f64::EPSILON * unsubtracted,
            "hourglass term {exact:e} on a linear field, {unsubtracted:e} without the gradient"
        );
    }

    /// Random velocities: the pair forces cancel and are central, so Σ M a = 0 and
    /// Σ x × M a = 0 to round-off; an alternating (hourglass) mode, which the gradients do not
    /// see (L = 0), loses kinetic energy.
    #[test]
    fn conserves_linear_and_angular_momentum_and_damps_an_hourglass_mode() {
        let mut rng = Rng::new(7);
        let noise: Vec<V2> = (0..144).map(|_| V2::new(rng.next(), rng.next())).collect();
        let cell = |x: V2| ((x.x / DX).round() as usize, (x.y / DX).round() as usize);
        let s = setup(
            |x| {
                let (i, j) = cell(x);
                noise[(i * 12 + j) % 144]
            },
            Tensor::<2>::zeros(),
        );
        let acc = accelerations(&s);
        let (pos, _, _, mass, _, _, _) = &s;
        let (mut f, mut torque, mut scale) = (V2::zeros(), 0.0, 0.0);
        for i in 0..pos.len() {
            let fi = acc[i] * mass[i];
            f += fi;
            torque += pos[i].perp(&fi);
            scale += fi.norm();
        }
        assert!(f.norm() <= 16.0 * f64::EPSILON * scale, "net force {f:?}");
        assert!(
            torque.abs() <= 16.0 * f64::EPSILON * scale * 12.0 * DX,
            "net torque {torque:e}"
        );
        // the checkerboard: v = ±u alternating by lattice site
        let u = V2::new(0.2, 0.1);
        let s = setup(
            |x| {
                let (i, j) = cell(x);
                if (i + j) % 2 == 0 {
                    u
                } else {
                    -u
                }
            },
            Tensor::<2>::zeros(),
        );
        let acc = accelerations(&s);
        let power: f64 = (0..s.0.len()).map(|i| s.3[i] * s.1[i].dot(&acc[i])).sum();
        assert!(
            power < 0.0,
            "kinetic-energy rate {power:e} of an hourglass mode"
        );
    }
}
