//! Where the passes of a step read the shape functions, a type per way:
//!
//! - [`Stored`]: the rows N_j(x_k), ∇N_j(x_k) computed once per step for every node
//!   ([`ShapeFunctions`]), read in row order by the passes that sum over a node's own row
//!   (stress, continuity, eq. 36) and through the transposed neighbour index by the force pass,
//!   which needs N_i(x_k), ∇N_i(x_k) from the rows of i's neighbours k (eq. 32–33). Every
//!   approximation works this way.
//! - [`KernelEstimate`]: classic SPH with lumped masses, whose shape functions are the kernel
//!   itself, N_j(x) = V_j W(x − x_j), ∇N_j(x) = V_j (x − x_j) s(|x − x_j|) with the radial
//!   factor s = W′/|r|. The pass before stores the pair's W and s, which are symmetric in the
//!   pair, and the passes form N and ∇N from them, the positions and the volumes: the force pass
//!   takes N_i(x_k) = V_i W and ∇N_i(x_k) = V_i (x_k − x_i) s from node i's own row. So 16 bytes
//!   per pair are written instead of 24, the force pass reads its own row in order instead of
//!   gathering through the transposed index, and the transposed index is not built. The values
//!   are the bits [`Stored`] would hold (the same operations on the same operands), so the two
//!   give bitwise identical runs (tested). At 100k particles this took the classic step from
//!   42 to 35 ms on one thread and from 23 to 18 ms on two.

use super::V2;
use crate::approx::ShapeFunctions;
use crate::kernel::{Kernel, ScaledKernel};
use crate::neighbours::NeighbourList;
use crate::par::try_fill_rows2;
use crate::periodic::Periodicity;
use wide::f64x4;

/// Fills `radial[s]` = (W, s) with ∇W(x_k − x_j) = (x_k − x_j)·s for every pair s = (k, j) of
/// the neighbour rows (the kernel of the [`KernelEstimate`] passes, chosen once per kernel).
pub(super) type RadialFn = fn(f64, &[V2], &Periodicity<2>, &NeighbourList, &mut Vec<[f64; 2]>);

/// The [`RadialFn`] of kernel K: four pairs at a time in packed arithmetic, the operations of
/// the kernel estimate lane by lane.
pub(super) fn radial_rows<K: Kernel>(
    h: f64,
    positions: &[V2],
    periodic: &Periodicity<2>,
    nbrs: &NeighbourList,
    radial: &mut Vec<[f64; 2]>,
) {
    let kernel = ScaledKernel::<K, 2>::new(h);
    crate::par::resize_exact(radial, nbrs.pairs(), [0.0; 2]);
    let _ = try_fill_rows2(
        &nbrs.offsets,
        radial,
        &mut [] as &mut [()],
        nbrs.len(),
        &|k, out, _| {
            let x = positions[k];
            let row = nbrs.row(k);
            let mut done = 0;
            for (js, out) in row.chunks_exact(4).zip(out.chunks_exact_mut(4)) {
                let p =
                    [js[0], js[1], js[2], js[3]].map(|j| periodic.near(positions[j as usize], x));
                let rx = f64x4::new(p.map(|p| x[0] - p[0]));
                let ry = f64x4::new(p.map(|p| x[1] - p[1]));
                let (w, s) = kernel.value_radial4(rx * rx + ry * ry);
                let (w, s) = (w.to_array(), s.to_array());
                for l in 0..4 {
                    out[l] = [w[l], s[l]];
                }
                done += 4;
            }
            for (&j, out) in row[done..].iter().zip(&mut out[done..]) {
                let xj = periodic.near(positions[j as usize], x);
                let (w, s) = kernel.value_radial((x - xj).norm_squared());
                *out = [w, s];
            }
            Ok::<(), ()>(())
        },
    );
}

/// What the passes of a step read shape functions from (borrowed for one pass).
pub(super) struct Shapes<'a> {
    pub nbrs: &'a NeighbourList,
    /// The stored rows ([`Stored`] only).
    pub sf: &'a ShapeFunctions<2>,
    /// The transposed neighbour index ([`Stored`] only).
    pub transpose: &'a [u32],
    pub positions: &'a [V2],
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
    /// Nodal volumes V (m²).
    pub volumes: &'a [f64],
    /// W and the radial factor of ∇W per pair ([`KernelEstimate`] only).
    pub radial: &'a [[f64; 2]],
}

/// One pair's N and ∇N, read only when a pass asks for them.
pub(super) trait PairShape {
    fn n(&self) -> f64;
    fn grad(&self) -> V2;
}

/// A way of providing N and ∇N to the passes of a step.
pub(super) trait ShapeMode: 'static {
    /// Rows are computed and stored each step, and the transposed index is built.
    const STORED: bool;
    type Pair<'a>: PairShape;
    /// Calls `visit(j, pair)` with N_j(x_i), ∇N_j(x_i) for every neighbour j of node i, in row
    /// order.
    fn own<'a>(s: &Shapes<'a>, i: usize, visit: impl FnMut(usize, Self::Pair<'a>));
    /// Calls `visit(k, pair)` with N_i(x_k), ∇N_i(x_k) for every neighbour k of node i, in row
    /// order.
    fn transposed<'a>(s: &Shapes<'a>, i: usize, visit: impl FnMut(usize, Self::Pair<'a>));
}

/// Shape functions stored per pair.
pub(super) struct Stored;

/// Entry `slot` of the stored rows.
#[derive(Clone, Copy)]
pub(super) struct StoredPair<'a> {
    sf: &'a ShapeFunctions<2>,
    slot: usize,
}

impl PairShape for StoredPair<'_> {
    #[inline(always)]
    fn n(&self) -> f64 {
        self.sf.n[self.slot]
    }
    #[inline(always)]
    fn grad(&self) -> V2 {
        self.sf.grad[self.slot]
    }
}

impl ShapeMode for Stored {
    const STORED: bool = true;
    type Pair<'a> = StoredPair<'a>;

    #[inline(always)]
    fn own<'a>(s: &Shapes<'a>, i: usize, mut visit: impl FnMut(usize, StoredPair<'a>)) {
        let sf = s.sf;
        for slot in s.nbrs.offsets[i]..s.nbrs.offsets[i + 1] {
            visit(s.nbrs.indices[slot] as usize, StoredPair { sf, slot });
        }
    }

    #[inline(always)]
    fn transposed<'a>(s: &Shapes<'a>, i: usize, mut visit: impl FnMut(usize, StoredPair<'a>)) {
        let sf = s.sf;
        let row = s.nbrs.offsets[i]..s.nbrs.offsets[i + 1];
        for (&k, &slot) in s.nbrs.indices[row.clone()].iter().zip(&s.transpose[row]) {
            visit(
                k as usize,
                StoredPair {
                    sf,
                    slot: slot as usize,
                },
            );
        }
    }
}

/// The classic SPH kernel estimate from the kernel's values per pair.
pub(super) struct KernelEstimate;

/// V·W and V·∇W of one pair, with ∇W = r·s formed only when asked for (V_j and r = x_i − x_j for
/// the own row; V_i and r = x_k − x_i for the transposed one).
#[derive(Clone, Copy)]
pub(super) struct KernelPair {
    w: f64,
    s: f64,
    r: V2,
    volume: f64,
}

impl PairShape for KernelPair {
    #[inline(always)]
    fn n(&self) -> f64 {
        self.w * self.volume
    }
    #[inline(always)]
    fn grad(&self) -> V2 {
        self.r * self.s * self.volume
    }
}

impl ShapeMode for KernelEstimate {
    const STORED: bool = false;
    type Pair<'a> = KernelPair;

    #[inline(always)]
    fn own<'a>(s: &Shapes<'a>, i: usize, mut visit: impl FnMut(usize, Self::Pair<'a>)) {
        let (x, volumes) = (s.positions[i], s.volumes);
        let row = s.nbrs.offsets[i]..s.nbrs.offsets[i + 1];
        for (&j, &[w, f]) in s.nbrs.indices[row.clone()].iter().zip(&s.radial[row]) {
            let j = j as usize;
            let (r, volume) = (x - s.periodic.near(s.positions[j], x), volumes[j]);
            visit(j, KernelPair { w, s: f, r, volume });
        }
    }

    #[inline(always)]
    fn transposed<'a>(s: &Shapes<'a>, i: usize, mut visit: impl FnMut(usize, Self::Pair<'a>)) {
        let (x, volume) = (s.positions[i], s.volumes[i]);
        let row = s.nbrs.offsets[i]..s.nbrs.offsets[i + 1];
        for (&k, &[w, f]) in s.nbrs.indices[row.clone()].iter().zip(&s.radial[row]) {
            let k = k as usize;
            let r = s.periodic.separation(s.positions[k], x);
            visit(k, KernelPair { w, s: f, r, volume });
        }
    }
}
