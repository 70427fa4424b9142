//! Particle shifting with a free-surface treatment, a regulariser the paper does not use: after
//! Lind, Xu, Stansby & Rogers (JCP 231:1499–1523, 2012) and the δ⁺-SPH shift of Sun, Colagrossi,
//! Marrone & Zhang (CMAME 315:25–49, 2017).
//!
//! Each step every fluid particle i moves, besides its flow, by
//!
//! δr_i = −A h U Δt Σ_j V_j [1 + R (W_ij / W(dx))⁴] ∇_i W_ij,  R = 0.2,
//!
//! down the gradient of the particle concentration (A = 4 is Sun et al.'s CFL·Ma·(2h)² written
//! with the step's Δt and the largest fluid speed U; the R-term is Monaghan's anti-clumping
//! correction). Wall nodes count in the concentration, so a particle that comes closer to a
//! dummy layer than the lattice spacing is moved away from it.
//!
//! At a free surface the concentration falls off and an unmodified shift would spread the fluid
//! outwards. The surface is found from the MLS moment matrix of the particle's own row, with the
//! volume weighting and the linear basis about the weighted centroid, M = diag(Σ_j V_j W_ij, C/h²),
//! C = Σ_j V_j W_ij (x_j − x̄)(x_j − x̄)ᵀ (the matrix the linear row inverts,
//! [`crate::approx::mls`]): its smallest eigenvalue over that of a full lattice,
//! λ_i = min(M₀₀ / M₀₀ᵉ, λ_min(C) / Cᵉ), is 1 in the bulk and drops where the support is cut.
//! Below [`SURFACE`] only the tangential part (I − n nᵀ) δr_i is kept, with the particle's own
//! outward normal n = −(x̄ − x_i)/|x̄ − x_i|; so it is for a particle with such a surface
//! particle within `method.shifting_region` lattice spacings, at most [`SURFACE_REGION`] of the
//! kernel's radius (Sun et al.'s surface region is the support of a surface particle), and in
//! part for one further away, by the taper W_ij / W(r_full) of the nearest one (the part taken
//! off ramps from 1 at λ = [`SURFACE`] to 0 at [`SURFACE_END`], so the shift is continuous in
//! the positions); below [`ISOLATED`] (a splash, a filament) the particle is not shifted. Where
//! the region reaches deeper than one spacing and the offset |x̄ − x_i| is under
//! [`NORMAL_OFFSET`] dx, its direction is noise, and the part taken off falls with it. The
//! thresholds are choices, calibrated on a lattice under a flat surface with the
//! cubic spline and h = 1.3 dx, where λ = 0.35, 0.93 and 1 in the first three rows (tested: the
//! first row is treated as surface, the second is not; a threshold between 0.93 and 1 would
//! also flag bulk particles that a close neighbour has moved, and keep them from being pushed
//! apart).
//!
//! Each shift is capped at [`MAX_SHIFT`] dx. The fields are then carried to the new position by
//! their Taylor expansion (in [`crate::simulation::passes::shifting`], which also keeps linear
//! and angular momentum: the velocity corrections Σ_i M_i L_i δr_i alone would change them).

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use rayon::prelude::*;

type V2 = Vector<2>;

/// Monaghan's anti-clumping coefficient R of the shift (Sun et al. 2017).
pub const ANTI_CLUMPING: f64 = 0.2;
/// λ below which a particle is at the free surface and shifts only tangentially.
pub const SURFACE: f64 = 0.75;
/// λ above which a particle is bulk: between [`SURFACE`] and this, its normal shift is taken off
/// in part.
pub const SURFACE_END: f64 = 0.85;
/// λ below which a particle is not shifted at all.
pub const ISOLATED: f64 = 0.15;
/// The most of the kernel's support around a surface particle (a fraction of its radius) in
/// which a neighbour's normal shift is taken off in full, as in Sun et al.'s surface region,
/// whatever depth the scene asks (`method.shifting_region`); beyond it the part taken off falls
/// with the kernel, W_ij / W(r_full), to zero at the support's edge, so that the shift stays
/// continuous in the positions.
pub const SURFACE_REGION: f64 = 0.75;
/// The centroid offset |x̄ − x_i| (in units of dx) below which the part of the normal shift taken
/// off falls in proportion, where the region reaches deeper than one lattice spacing: the
/// offset is 0.32 dx in the surface row of a lattice under a flat surface (cubic spline,
/// h = 1.3 dx), 0.019 dx in the second and zero below, and the direction of a smaller one is
/// set by the neighbours' disorder or by round-off more than by a surface (without this the
/// two-spacing region broke the neighbour-skin invariance).
pub const NORMAL_OFFSET: f64 = 0.01;
/// The largest shift in one step, in units of dx.
pub const MAX_SHIFT: f64 = 0.05;

/// The nodes the shift reads: fluid nodes first (`n_fluid`), then wall nodes, with the volumes
/// V_j of this step and the neighbour rows.
pub struct ShiftNodes<'a> {
    pub positions: &'a [V2],
    pub volumes: &'a [f64],
    pub neighbours: &'a NeighbourList,
    pub n_fluid: usize,
    /// The periodic axes the positions wrap on.
    pub periodic: Periodicity<2>,
}

/// The shift of one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shift {
    /// δr_i (m).
    pub displacement: V2,
    /// The particle is at a free surface (or isolated): its shift is tangential (or zero), and
    /// its row's gradients are not used to carry the fields.
    pub at_surface: bool,
    /// The particle is isolated (a splash): it is not shifted.
    pub isolated: bool,
}

/// What the shift did in one step, for the run's counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ShiftCounts {
    /// Particles shifted tangentially only (at the free surface or next to it).
    pub surface: u64,
    /// Particles not shifted (isolated).
    pub isolated: u64,
    /// Shifts cut to [`MAX_SHIFT`].
    pub capped: u64,
}

/// The moments of a full square lattice of spacing dx about one of its nodes: M₀₀ᵉ = Σ dx² W
/// and Cᵉ = Σ dx² W x² (the bulk values of the surface indicator).
#[derive(Clone, Copy, Debug)]
pub struct LatticeMoments {
    pub shepard: f64,
    pub second: f64,
}

impl LatticeMoments {
    pub fn of<K: Kernel>(h: f64, dx: f64) -> Self {
        let kernel = ScaledKernel::<K, 2>::new(h);
        let n = (kernel.radius() / dx).ceil() as i64;
        let (mut shepard, mut second) = (0.0, 0.0);
        for a in -n..=n {
            for b in -n..=n {
                let r = V2::new(a as f64 * dx, b as f64 * dx);
                let w = kernel.value(&r) * dx * dx;
                shepard += w;
                second += w * r.x * r.x;
            }
        }
        Self { shepard, second }
    }
}

/// The surface indicator λ and the outward normal (zero where the row is balanced) from the
/// row's moments s0 = Σ V W, s1 = Σ V W (x_j − x_i), s2 = Σ V W (x_j − x_i)(x_j − x_i)ᵀ.
pub fn surface_indicator(s0: f64, s1: V2, s2: [f64; 3], reference: &LatticeMoments) -> (f64, V2) {
    if s0 <= 0.0 {
        return (0.0, V2::zeros());
    }
    // the covariance about the weighted centroid, C = s2 − s1 s1ᵀ / s0
    let (cxx, cxy, cyy) = (
        s2[0] - s1.x * s1.x / s0,
        s2[1] - s1.x * s1.y / s0,
        s2[2] - s1.y * s1.y / s0,
    );
    let mean = 0.5 * (cxx + cyy);
    let radius = (0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy).sqrt();
    let lambda = (s0 / reference.shepard).min((mean - radius) / reference.second);
    let norm = s1.norm();
    let normal = if norm > 0.0 { -s1 / norm } else { V2::zeros() };
    (lambda, normal)
}

/// The part of the normal shift a particle of indicator λ loses: 1 below [`SURFACE`], 0 above
/// [`SURFACE_END`], linear between (continuous, so that round-off in λ is not amplified).
#[inline]
fn surface_weight(lambda: f64) -> f64 {
    ((SURFACE_END - lambda) / (SURFACE_END - SURFACE)).clamp(0.0, 1.0)
}

/// A particle's raw shift, surface indicator λ, outward normal and centroid offset |x̄ − x_i|
/// (m): the first of the shift's two passes.
pub type ShiftRow = (V2, f64, V2, f64);

/// The shift δr_i of every fluid particle into `shift` (m), with `scale` = A h U Δt (m²) and the
/// surface region `region_depth` lattice spacings deep (`method.shifting_region`): two
/// parallel loops over particles, each writing only its own entry (deterministic for any thread
/// count); `rows` is the work buffer between them, kept by the caller so that a step does not
/// allocate. Returns what the free-surface treatment and the cap did.
pub fn shift_displacements<K: Kernel>(
    nodes: &ShiftNodes,
    h: f64,
    dx: f64,
    scale: f64,
    region_depth: f64,
    rows: &mut Vec<ShiftRow>,
    shift: &mut [Shift],
) -> ShiftCounts {
    let kernel = ScaledKernel::<K, 2>::new(h);
    let reference = LatticeMoments::of::<K>(h, dx);
    let w_dx = kernel.value(&V2::new(dx, 0.0));
    // the kernel at the edge of the surface region's full part, where the taper reaches 1
    let full_region = (SURFACE_REGION * kernel.radius()).min(region_depth * dx);
    let w_region = kernel.value(&V2::new(full_region, 0.0));
    // the offset's ramp where the region reaches below the second row; a region of one spacing
    // keeps its part whole (an infinite scale: min(∞·offset, 1) = 1, also for a zero offset,
    // whose NaN product f64::min passes over), the rule its measurements were made with
    let offset_scale = if region_depth > 1.0 {
        1.0 / (NORMAL_OFFSET * dx)
    } else {
        f64::INFINITY
    };
    let max_shift = MAX_SHIFT * dx;
    let nf = nodes.n_fluid;
    // first the raw shift, the indicator and the normal of every particle
    (0..nf)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| raw_shift(&kernel, nodes, &reference, w_dx, scale, i))
        .collect_into_vec(rows);
    let rows = &rows[..];
    // then the free-surface treatment: a particle at the surface, or with a surface particle
    // in its row, keeps only the tangential part of its shift (Sun et al.'s surface region)
    let rule = SurfaceRule {
        w_region,
        offset_scale,
        max_shift,
    };
    shift[..nf]
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .map(|(i, out)| surface_treatment(&kernel, nodes, rows, &rule, i, out))
        .reduce(ShiftCounts::default, |a, b| ShiftCounts {
            surface: a.surface + b.surface,
            isolated: a.isolated + b.isolated,
            capped: a.capped + b.capped,
        })
}

/// What the free-surface treatment of the shift reads besides the rows: the kernel at the edge
/// of the surface region's full part, the centroid offset's ramp and the largest shift (m).
struct SurfaceRule {
    w_region: f64,
    offset_scale: f64,
    max_shift: f64,
}

/// Particle i's raw shift, surface indicator λ, outward normal and centroid offset: the first
/// pass of [`shift_displacements`].
#[inline(always)]
fn raw_shift<K: Kernel>(
    kernel: &ScaledKernel<K, 2>,
    nodes: &ShiftNodes,
    reference: &LatticeMoments,
    w_dx: f64,
    scale: f64,
    i: usize,
) -> ShiftRow {
    let (pos, vol, nbrs) = (nodes.positions, nodes.volumes, nodes.neighbours);
    let rel = |j: usize| pos[i] - nodes.periodic.near(pos[j], pos[i]);
    let row = nbrs.row(i);
    let r2 = row.iter().map(|&j| rel(j as usize).norm_squared());
    kernel.radial_row(r2, |w, s| {
        let (mut s0, mut s1, mut s2) = (0.0, V2::zeros(), [0.0; 3]);
        let mut g = V2::zeros();
        for ((&j, &w), &s) in row.iter().zip(w).zip(s) {
            let j = j as usize;
            let r = rel(j);
            let vw = vol[j] * w;
            s0 += vw;
            s1 -= r * vw;
            s2[0] += vw * r.x * r.x;
            s2[1] += vw * r.x * r.y;
            s2[2] += vw * r.y * r.y;
            let q = w / w_dx;
            g += r * s * (vol[j] * (1.0 + ANTI_CLUMPING * (q * q) * (q * q)));
        }
        let (lambda, n) = surface_indicator(s0, s1, s2, reference);
        let offset = if s0 > 0.0 { s1.norm() / s0 } else { 0.0 };
        (-g * scale, lambda, n, offset)
    })
}

/// Particle i's shift after the free-surface treatment and the cap, into `out`, with what they
/// did: the second pass of [`shift_displacements`].
#[inline(always)]
fn surface_treatment<K: Kernel>(
    kernel: &ScaledKernel<K, 2>,
    nodes: &ShiftNodes,
    rows: &[ShiftRow],
    rule: &SurfaceRule,
    i: usize,
    out: &mut Shift,
) -> ShiftCounts {
    let (pos, nbrs, nf) = (nodes.positions, nodes.neighbours, nodes.n_fluid);
    let SurfaceRule {
        w_region,
        offset_scale,
        max_shift,
    } = *rule;
    let (mut d, lambda, n, offset) = rows[i];
    // how much of the normal part goes: all of it at the surface and within the full
    // part of a surface particle's region, less towards its edge (continuous in the
    // positions, so that a round-off change of a neighbour's λ changes the shift only
    // by round-off)
    let mut normal_part = surface_weight(lambda);
    for &j in nbrs.row(i) {
        let j = j as usize;
        // most neighbours are bulk (weight 0), whose term cannot raise the maximum:
        // the kernel is evaluated only for the others (the same result, bit for bit)
        let weight = if j < nf && j != i {
            surface_weight(rows[j].1)
        } else {
            0.0
        };
        if weight > 0.0 {
            let taper = kernel.value(&(pos[i] - nodes.periodic.near(pos[j], pos[i]))) / w_region;
            normal_part = normal_part.max(weight * taper.min(1.0));
        }
    }
    // the normal is the direction of the particle's centroid offset, which the cut
    // support sets; where the offset is too small to say (the support is whole), so
    // is the part taken off, which keeps the noise of that direction out of the shift
    normal_part *= (offset * offset_scale).min(1.0);
    let mut counts = ShiftCounts::default();
    if lambda < ISOLATED {
        d = V2::zeros();
        counts.isolated = 1;
    } else if normal_part > 0.0 {
        d -= n * (normal_part * d.dot(&n));
        counts.surface = 1;
    }
    let len = d.norm();
    if len > max_shift {
        d *= max_shift / len;
        counts.capped = 1;
    }
    *out = Shift {
        displacement: d,
        at_surface: lambda < SURFACE,
        isolated: lambda < ISOLATED,
    };
    counts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::CubicSpline;
    use crate::physics::test_patch::{jittered_lattice, Rng, DX};

    const H: f64 = 1.3 * DX;

    fn lattice(n: usize) -> Vec<V2> {
        (0..n * n)
            .map(|k| V2::new((k % n) as f64 * DX, (k / n) as f64 * DX))
            .collect()
    }

    /// The shifts with the default surface region (two lattice spacings).
    fn shifts(pos: &[V2], scale: f64) -> (Vec<V2>, ShiftCounts) {
        shifts_in(pos, scale, crate::scene::defaults::shifting_region())
    }

    fn shifts_in(pos: &[V2], scale: f64, depth: f64) -> (Vec<V2>, ShiftCounts) {
        let (out, counts) = shifts_flagged(pos, scale, depth);
        (out.iter().map(|s| s.displacement).collect(), counts)
    }

    fn shifts_flagged(pos: &[V2], scale: f64, depth: f64) -> (Vec<Shift>, ShiftCounts) {
        let nbrs = NeighbourList::of_particles(pos, 2.0 * H);
        let vol = vec![DX * DX; pos.len()];
        let nodes = ShiftNodes {
            positions: pos,
            volumes: &vol,
            neighbours: &nbrs,
            n_fluid: pos.len(),
            periodic: Default::default(),
        };
        let mut out = vec![Shift::default(); pos.len()];
        let counts = shift_displacements::<CubicSpline>(
            &nodes,
            H,
            DX,
            scale,
            depth,
            &mut Vec::new(),
            &mut out,
        );
        (out, counts)
    }

    fn indicator(pos: &[V2], i: usize) -> (f64, V2) {
        let kernel = ScaledKernel::<CubicSpline, 2>::new(H);
        let (mut s0, mut s1, mut s2) = (0.0, V2::zeros(), [0.0; 3]);
        for x in pos {
            let r = *x - pos[i];
            let vw = DX * DX * kernel.value(&r);
            s0 += vw;
            s1 += r * vw;
            s2 = [
                s2[0] + vw * r.x * r.x,
                s2[1] + vw * r.x * r.y,
                s2[2] + vw * r.y * r.y,
            ];
        }
        surface_indicator(s0, s1, s2, &LatticeMoments::of::<CubicSpline>(H, DX))
    }

    /// The bulk of a lattice has λ = 1 to round-off and is not shifted (its concentration is
    /// uniform): the shift vanishes for the arrangement it drives towards.
    #[test]
    fn a_lattice_bulk_is_left_alone() {
        let n = 12;
        let pos = lattice(n);
        let centre = n / 2 * n + n / 2;
        let (lambda, _) = indicator(&pos, centre);
        assert!((lambda - 1.0).abs() < 64.0 * f64::EPSILON, "λ = {lambda}");
        let (d, _) = shifts(&pos, 1.0);
        // the bulk's terms V|∇W| cancel to round-off of their sum
        let kernel = ScaledKernel::<CubicSpline, 2>::new(H);
        let size: f64 = pos
            .iter()
            .map(|x| DX * DX * kernel.value_gradient(&(pos[centre] - x)).1.norm())
            .sum();
        let tol = 64.0 * f64::EPSILON * size;
        for row in 3..n - 3 {
            for col in 3..n - 3 {
                let k = row * n + col;
                assert!(d[k].norm() < tol, "node {k}: {:?}", d[k]);
            }
        }
    }

    /// The first row under a flat free surface is a surface row (λ < SURFACE), the second and
    /// third are bulk; the normal points out of the fluid. This is the calibration the
    /// thresholds were chosen on.
    #[test]
    fn the_flat_surface_rows_are_detected_with_their_normal() {
        let n = 12;
        let pos = lattice(n);
        let col = n / 2;
        let lambda = |row: usize| indicator(&pos, row * n + col);
        let (top, normal) = lambda(n - 1);
        let (second, _) = lambda(n - 2);
        let (third, _) = lambda(n - 3);
        assert!(top > ISOLATED && top < SURFACE, "top row λ = {top}");
        assert!(second >= SURFACE, "second row λ = {second}");
        assert!(third >= SURFACE, "third row λ = {third}");
        assert!(
            (normal - V2::new(0.0, 1.0)).norm() < 1e3 * f64::EPSILON,
            "{normal:?}"
        );
    }

    /// At the surface of a jittered patch the shift has no normal component, and a lone
    /// particle is not moved.
    #[test]
    fn surface_shifts_are_tangential_and_lone_particles_stay() {
        let mut rng = Rng::new(0x9e37_79b9_7f4a_7c15);
        let mut pos = jittered_lattice(&mut rng);
        pos.push(V2::new(30.0 * DX, 30.0 * DX));
        let (d, counts) = shifts(&pos, 1e-3 * DX * DX);
        assert!(counts.surface > 0 && counts.isolated >= 1, "{counts:?}");
        assert_eq!(d[pos.len() - 1], V2::zeros());
        for (i, di) in d.iter().enumerate().take(pos.len() - 1) {
            let (lambda, n) = indicator(&pos, i);
            if (ISOLATED..SURFACE).contains(&lambda) {
                assert!(
                    di.dot(&n).abs() <= 1e3 * f64::EPSILON * di.norm(),
                    "node {i}"
                );
            }
        }
    }

    /// A particle pushed down towards the row below is pushed back up in the bulk, but with a
    /// two-spacing surface region not under a flat free surface, where it moves only along the
    /// surface (here not at all, by the mirror symmetry about its column): Sun et al.'s surface
    /// region (the default). A one-spacing region keeps part of its push (its taper is below 1
    /// at 1.2 dx from the surface particle above).
    #[test]
    fn the_surface_region_shifts_only_tangentially() {
        let n = 12;
        let col = n / 2;
        let pushed = |row: usize, depth: f64| {
            let mut pos = lattice(n);
            pos[row * n + col].y -= 0.2 * DX;
            let (d, _) = shifts_in(&pos, 1e-3 * DX * DX, depth);
            d[row * n + col]
        };
        let bulk = pushed(n / 2, 2.0);
        assert!(bulk.y > 0.0, "{bulk:?}");
        assert_eq!(bulk, pushed(n / 2, 1.0), "the bulk is not in either region");
        // the second row, 1.2 lattice spacings under the surface row, is well within the
        // two-spacing region's full part
        assert!(1.2 * DX < SURFACE_REGION * ScaledKernel::<CubicSpline, 2>::new(H).radius());
        let region = pushed(n - 2, 2.0);
        assert!(
            region.norm() <= 1e3 * f64::EPSILON * bulk.norm(),
            "{region:?} against {bulk:?} in the bulk"
        );
        let narrow = pushed(n - 2, 1.0);
        assert!(
            narrow.y > 0.1 * bulk.y,
            "{narrow:?} against {bulk:?} in the bulk"
        );
    }

    /// Under a flat free surface the second row, whose support is cut but which is not itself a
    /// surface row, would be pushed up towards the first; next to a surface particle only the
    /// tangential part is kept, which on a lattice is none.
    #[test]
    fn the_row_below_the_surface_is_not_pushed_into_it() {
        let n = 12;
        let pos = lattice(n);
        let (d, _) = shifts(&pos, 1.0);
        let col = n / 2;
        let second = d[(n - 2) * n + col];
        assert!(second.norm() < 1e3 * f64::EPSILON * DX, "{second:?}");
    }

    /// Two particles closer than the lattice spacing in the bulk are pushed apart, each by the
    /// same amount (the pair sums are antisymmetric), and no shift exceeds the cap.
    #[test]
    fn a_close_pair_is_pushed_apart_within_the_cap() {
        let n = 12;
        let mut pos = lattice(n);
        let (a, b) = (n / 2 * n + n / 2, n / 2 * n + n / 2 + 1);
        pos[a].x += 0.2 * DX;
        pos[b].x -= 0.2 * DX;
        let (d, counts) = shifts(&pos, 1e-2 * DX * DX);
        assert!(d[a].x < 0.0 && d[b].x > 0.0, "{:?} {:?}", d[a], d[b]);
        assert!((d[a].x + d[b].x).abs() < 1e3 * f64::EPSILON * d[a].x.abs());
        let (big, _) = shifts(&pos, 1e3 * DX * DX);
        assert!(big
            .iter()
            .all(|d| d.norm() <= MAX_SHIFT * DX * (1.0 + 4.0 * f64::EPSILON)));
        assert!(counts.capped == 0);
    }
}
