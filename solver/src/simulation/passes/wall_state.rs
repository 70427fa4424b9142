//! The state of the wall nodes each step, taken from the fluid around them (Adami, Hu & Adams
//! 2012 for both treatments; the paper leaves open how a wall particle's pressure is found).
//!
//! Pressure and density come from the fluid at x^k, ρ^k at the start of the step, for the forces
//! of that step, and so do the velocities, from the fluid's v^{k−½} (the hourglass control and
//! the artificial viscosity read them with the fluid's v^{k−½}). The continuity rate and the
//! interpolated velocity (eq. 29, 36) run after the kick, on the fluid's v^{k+½}: by default
//! (`method.wall_velocities = "after_kick"`, [`crate::walls::WallVelocities`]) the velocities
//! are taken again from v^{k+½} after the kick, and from the predicted v* for the viscous stress
//! ([`dummy_velocities`], [`particle_wall_velocities`]); with `"step_start"` those passes read
//! the wall velocities of the step's start, a step behind. That lag is an energy source in a
//! column at rest (its kinetic energy grows at a rate that falls as Δt², the time
//! integration's; at H/dx = 10 over 20 s it grows with the lag and falls without, tested in
//! `solver/tests/simulation.rs`), and it stiffens a wall against a decelerating jet by giving
//! the wall nodes the approach speed of the step before (the trade-off measured in
//! [`crate::walls::WallVelocities`] and the README).

use crate::kernel::{Kernel, ScaledKernel};
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use crate::simulation::safeguards::wall_pressure;
use crate::simulation::{Simulation, V2};
use crate::walls::{Slip, WallMirror, WallParticles, WallPressure};
use rayon::prelude::*;

/// A wall node faces fluid, for the wall tension floor with `wall_mirrors_tension`, when a
/// fluid node lies within this many lattice spacings of its mirror point x_w + 2 depth n (the
/// point in front of the wall that it stands for; a particle wall's own position): 0.75 takes
/// the lattice's fluid node in front of a dummy (distance 0) or beside a particle-wall node
/// (0.5), and leaves out the wall nodes above a free surface (1 and more). Looked for only
/// where the extrapolated pressure is a tension and the key is on.
pub(in crate::simulation) const FACING: f64 = 0.75;

/// What the extrapolation did at a wall node, for the counts of the run summary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Extrapolation {
    /// The value extrapolated from the fluid.
    Plain,
    /// No fluid node in the support: p = 0, ρ = ρ₀, v the wall's velocity (zero at rest).
    NoFluid,
    /// The extrapolated tension was clamped to p = 0 (the wall tension floor).
    TensionClamped,
}

/// Dummy-particle state from the fluid, Adami, Hu & Adams (2012) eq. 27:
/// p_w = [Σ_f p_f W_wf + g·Σ_f ρ_f (x_w − x_f) W_wf] / Σ_f W_wf (with `method.wall_pressure =
/// "centripetal"`, along a curved wall, the fluid's centripetal acceleration κ |v_t|² n taken
/// from g, [`WallPressure`]: + κ Σ_f ρ_f |v_t,f|² (x_f − x_w)·n W_wf / Σ_f W_wf); ρ_w from the
/// inverse of eq. 16;
/// velocity mirrored about the wall, ṽ = Σ_f v_f W_wf / Σ_f W_wf with its normal part reversed,
/// and for the viscous stress −ṽ at a no-slip wall ([`DUMMY`]); the sums run over the fluid
/// nodes in front of the node's wall line, (x_f − x_w)·n ≥ depth.
pub(in crate::simulation) fn update_dummies<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, DUMMY);
    continue_no_slip::<K>(sim, Velocities::Current);
}

/// How a wall treatment turns the interpolated fluid velocity ṽ in front of a node into the
/// node's velocity: `kinematic(ṽ, n, slip, u)` for every pass but the viscous stress (the
/// continuity rate, eq. 36, the velocity gradients of the stabilisers), `viscous(ṽ, n, slip,
/// u)` for the viscous stress, u the wall's sliding velocity at the node (zero at rest). A
/// no-slip dummy's viscous velocity is then set by [`continue_no_slip`].
#[derive(Clone, Copy)]
struct WallVelocityRule {
    kinematic: fn(V2, V2, Slip, V2) -> V2,
    viscous: fn(V2, V2, Slip, V2) -> V2,
}

/// Dummies: the mirror image of ṽ in the wall, its normal part reversed, for the kinematics
/// whatever the tangential condition (no penetration); the tangential condition acts through
/// the viscous stress alone, as Adami, Hu & Adams (2012) use their extrapolated no-slip
/// velocity for the viscous term only: for no-slip, the continuation of [`continue_no_slip`]
/// (here the wall's velocity u, which it replaces). Mirrored
/// whole in the continuity rate and eq. 36 too (as before), a no-slip wall put the fluid's
/// tangential velocity jump into ∇·v and v̂ next to it; that is no condition an inviscid fluid
/// has, and it was an energy source: a column at rest with no-slip walls (H/dx = 20, μ = 0)
/// reached KE = 1.1e-3 M g H by 40 s against 5.3e-8 with free-slip walls (README).
const DUMMY: WallVelocityRule = WallVelocityRule {
    kinematic: |v, n, _, _| mirror_normal(v, n),
    viscous: |v, n, slip, u| match slip {
        Slip::NoSlip => u,
        Slip::FreeSlip => mirror_normal(v, n),
    },
};

/// Particle walls lie on the wall line: their velocity is the wall's (at rest, no-slip) or ṽ's
/// tangential part (free-slip), for every pass.
const PARTICLE_WALL: WallVelocityRule = WallVelocityRule {
    kinematic: particle_wall_velocity,
    viscous: particle_wall_velocity,
};

/// ṽ, the fluid's velocity at x̃ (the kernel-weighted mean position of the fluid it came
/// from, `x_w − mean_r()`, a second sweep of the row taken only here, so that the plain
/// mirror's sums have no term for it), carried to wall node x_w of signed curvature `kappa`, `depth` behind
/// its wall line with normal `n` ([`WallMirror::Curved`]): in the polar frame about the centre
/// of curvature, u_θ / r kept (no shear) and u_r kept, each taken from x̃'s frame to x_w's.
/// The node's rule then reverses the normal part as for a straight wall. A rigid rotation
/// about that centre, ṽ = ω ẑ × (x̃ − c), comes out as ω ẑ × (x_w − c) and continues into the
/// wall as itself. `v` itself, bit for bit, along a straight wall and with the plain mirror.
#[inline(always)]
fn carry(
    (mirror, kappa, depth, n): (WallMirror, f64, f64, V2),
    mean_r: impl FnOnce() -> V2,
    v: V2,
) -> V2 {
    if mirror == WallMirror::Plain || kappa == 0.0 {
        return v;
    }
    let mean_r = mean_r();
    // the centre of curvature, from x_w: (1/κ + d) along n (behind the node for a core)
    let to_centre = n * (1.0 / kappa + depth);
    // x̃ − c and x_w − c, from x_w's frame
    let (at_fluid, at_wall) = (-mean_r - to_centre, -to_centre);
    let (rf, rw) = (at_fluid.norm(), at_wall.norm());
    let (er_f, er_w) = (at_fluid / rf, at_wall / rw);
    let perp = |e: V2| V2::new(-e.y, e.x);
    let (ut, ur) = (v.dot(&perp(er_f)), v.dot(&er_f));
    perp(er_w) * (ut * rw / rf) + er_w * ur
}

/// Σ_f (x_w − x_f) W_wf / Σ_f W_wf over the fluid in front of wall node `w` (which has some).
#[inline(always)]
fn mean_offset<K: Kernel>(
    kernel: &ScaledKernel<K, 2>,
    pos: (&[V2], Periodicity<2>),
    nbrs: &NeighbourList,
    walls: &WallParticles,
    nf: usize,
    w: usize,
) -> V2 {
    let (mut sw, mut sr) = (0.0, V2::zeros());
    for_fluid_in_front(pos, nbrs, walls, nf, w, |_, r| {
        let wk = kernel.value(&r);
        sw += wk;
        sr += r * wk;
    });
    sr / sw
}

/// ṽ with its normal part reversed.
fn mirror_normal(v: V2, n: V2) -> V2 {
    v - n * (2.0 * v.dot(&n))
}

/// A particle-wall node's velocity from ṽ: the wall's own (no-slip) or ṽ's tangential part.
fn particle_wall_velocity(v: V2, n: V2, slip: Slip, u: V2) -> V2 {
    match slip {
        Slip::NoSlip => u,
        Slip::FreeSlip => v - n * v.dot(&n),
    }
}

/// The fluid velocities a wall refresh mirrors ([`mirror_velocities`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::simulation) enum Velocities {
    /// `vel`: after the kick, v^{k+½}.
    Current,
    /// `vstar`: the predicted velocities v* of the viscous stress.
    Predicted,
}

/// The dummies' velocities again from the fluid velocities `which` ([`mirror_velocities`] with
/// the dummies' rule).
pub(in crate::simulation) fn dummy_velocities<K: Kernel>(sim: &mut Simulation, which: Velocities) {
    mirror_velocities::<K>(sim, which, DUMMY);
    if which == Velocities::Predicted {
        continue_no_slip::<K>(sim, Velocities::Predicted);
    }
}

/// The viscous velocities of the no-slip dummies (into `vstar`) from the fluid's velocities
/// `from` (v^{k−½} at the step's start, v* after the kick): the velocity continued linearly
/// through the wall's, u − c d_w, d_w the node's depth behind its wall line and c the
/// kernel-weighted least-squares slope, through u at the wall line, of v − u against the
/// signed distance s in front of that line over the nodes of the node's row whose velocity is
/// known: the fluid in front of the line, and the dummies of shallower depth bands
/// (c = Σ W s (v − u) / Σ W s², bands dx deep, taken in turn from the wall outwards; u where
/// none is known). A velocity linear in the distance to the wall
/// (Couette flow) continues into every dummy exactly, so the no-slip condition is second
/// order; a node that comes into reach enters with its kernel weight, from zero.
///
/// Adami et al.'s mirror 2u − ṽ (tried first) puts the fluid average ṽ's distance at each
/// node's own depth, which holds for no layer: the first fluid layer slipped and the steady
/// channel profiles converged at first order or less. Deep dummies out of the fluid's reach
/// left at rest (also tried) bent the velocity gradient at the dummies nearer a sliding wall,
/// and broke Galilean invariance (`docs/findings/viscous_flows.md`); taken from the one fluid
/// node that had just come into reach, their velocity jumped when it did.
fn continue_no_slip<K: Kernel>(sim: &mut Simulation, from: Velocities) {
    // most scenes have free-slip walls only: no band, nothing to do
    if sim.no_slip.bands.is_empty() {
        return;
    }
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let (nf, dx) = (sim.n_fluid, sim.params.dx);
    let mut no_slip = std::mem::take(&mut sim.no_slip);
    let band = |w: usize| (sim.walls.depth[w - nf] / dx).floor() as usize;
    for (b, nodes) in no_slip.bands.iter().enumerate() {
        let (pos, periodic, nbrs, walls) = (&sim.pos, sim.params.periodic, &sim.nbrs, &sim.walls);
        let (vstar, fluid) = match from {
            Velocities::Current => (&sim.vstar, &sim.vel),
            Velocities::Predicted => (&sim.vstar, &sim.vstar),
        };
        no_slip.values.resize(nodes.len(), V2::zeros());
        no_slip
            .values
            .par_iter_mut()
            .zip(nodes)
            .with_min_len(ROW_BLOCK)
            .for_each(|(value, &k)| {
                let k = k as usize;
                let w = nf + k;
                let (normal, depth, u) = (walls.normals[k], walls.depth[k], walls.velocity[k]);
                let (mut ss, mut sv) = (0.0, V2::zeros());
                for &j in nbrs.row(w) {
                    let j = j as usize;
                    let r = pos[w] - periodic.near(pos[j], pos[w]);
                    // the signed distance of j in front of w's wall line
                    let s = -r.dot(&normal) - depth;
                    let known = if j < nf {
                        s >= 0.0
                    } else {
                        walls.slip[j - nf] == Slip::NoSlip && band(j) < b && s < 0.0
                    };
                    if !known {
                        continue;
                    }
                    let wk = kernel.value(&r);
                    let vj = if j < nf { fluid[j] } else { vstar[j] };
                    ss += wk * s * s;
                    sv += (vj - u) * (wk * s);
                }
                *value = if ss > 0.0 { u - sv * (depth / ss) } else { u };
            });
        for (&k, &v) in nodes.iter().zip(&no_slip.values) {
            sim.vstar[nf + k as usize] = v;
        }
    }
    sim.no_slip = no_slip;
}

/// The no-slip wall nodes by depth band (wall-node indices, ascending in each band), which
/// [`continue_no_slip`] processes outward, and its scratch: fixed with the walls, so found once
/// when the simulation is built, and nothing is allocated per step.
#[derive(Clone, Debug, Default)]
pub(in crate::simulation) struct NoSlipBands {
    /// Band b holds the no-slip nodes between b dx and (b + 1) dx behind their wall line; empty
    /// when no wall is no-slip.
    bands: Vec<Vec<u32>>,
    /// The viscous velocities of one band, before they are written.
    values: Vec<V2>,
}

impl NoSlipBands {
    pub fn of(walls: &WallParticles, dx: f64) -> Self {
        let mut bands: Vec<Vec<u32>> = Vec::new();
        for (k, slip) in walls.slip.iter().enumerate() {
            if *slip == Slip::NoSlip {
                let b = (walls.depth[k] / dx).floor() as usize;
                if bands.len() <= b {
                    bands.resize(b + 1, Vec::new());
                }
                bands[b].push(k as u32);
            }
        }
        Self {
            bands,
            values: Vec::new(),
        }
    }

    pub fn heap_bytes(&self) -> usize {
        use crate::simulation::memory::vec_bytes;
        self.bands.iter().map(vec_bytes).sum::<usize>() + vec_bytes(&self.values)
    }
}

/// The particle-wall nodes' velocities again from the fluid velocities `which`.
pub(in crate::simulation) fn particle_wall_velocities<K: Kernel>(
    sim: &mut Simulation,
    which: Velocities,
) {
    mirror_velocities::<K>(sim, which, PARTICLE_WALL);
}

/// The wall nodes' velocities again from the fluid velocities `which` (at the positions of the
/// step's start): ṽ = Σ_f v_f W_wf / Σ_f W_wf over the fluid in front of the node's wall line,
/// turned into the node's velocity by the treatment's rule, the kinematic one for v^{k+½}, the
/// viscous one for v*; the wall's own velocity for a node without fluid (zero at rest; a
/// sliding wall's deep dummies at rest made its first fluid layer lag by 6 % of the wall's
/// speed in Couette flow, a drag the wall at rest does not see). Each wall node writes only its
/// own entry.
fn mirror_velocities<K: Kernel>(sim: &mut Simulation, which: Velocities, rule: WallVelocityRule) {
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let nf = sim.n_fluid;
    let (pos, nbrs, walls) = ((&sim.pos[..], sim.params.periodic), &sim.nbrs, &sim.walls);
    let (field, rule) = match which {
        Velocities::Current => (&mut sim.vel, rule.kinematic),
        Velocities::Predicted => (&mut sim.vstar, rule.viscous),
    };
    let mirror = sim.params.wall_mirror;
    let (fluid, wall) = field.split_at_mut(nf);
    let fluid = &*fluid;
    wall.par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(w, vw)| {
            let w = nf + w;
            let k = w - nf;
            let (normal, depth) = (walls.normals[k], walls.depth[k]);
            let (mut sw, mut sv) = (0.0, V2::zeros());
            for_fluid_in_front(pos, nbrs, walls, nf, w, |f, r| {
                let wk = kernel.value(&r);
                sw += wk;
                sv += fluid[f] * wk;
            });
            *vw = if sw <= 0.0 {
                walls.velocity[k]
            } else {
                let wall = (mirror, walls.curvature[k], depth, normal);
                let mean_r = || mean_offset(&kernel, pos, nbrs, walls, nf, w);
                let v = carry(wall, mean_r, sv / sw);
                rule(v, normal, walls.slip[k], walls.velocity[k])
            };
        });
}

/// Calls `visit(f, x_w − x_f)` for every fluid node f in wall node w's row that lies in front of
/// w's wall line, (x_f − x_w)·n ≥ depth: fluid on the far side of a thin wall, or behind the
/// wall's line (an inlet's particles below the wall beside its gate, a particle that got
/// through), is not the fluid this wall bounds.
#[inline(always)]
fn for_fluid_in_front(
    (pos, periodic): (&[V2], Periodicity<2>),
    nbrs: &crate::neighbours::NeighbourList,
    walls: &crate::walls::WallParticles,
    nf: usize,
    w: usize,
    mut visit: impl FnMut(usize, V2),
) {
    let (normal, depth) = (walls.normals[w - nf], walls.depth[w - nf]);
    for &f in nbrs.row(w) {
        let f = f as usize;
        if f >= nf {
            continue;
        }
        let r = pos[w] - periodic.near(pos[f], pos[w]);
        if -r.dot(&normal) < depth {
            continue;
        }
        visit(f, r);
    }
}

/// Particle walls take their pressure (and the density it implies, which sets their volume in
/// the shape functions) from the fluid each step by the dummy extrapolation above, the paper
/// leaving open how a wall particle's pressure is found. They lie on the wall line, so their
/// velocity is the wall's: at rest (no-slip) or the tangential part of ṽ (free-slip).
///
/// Evolving wall densities by continuity at the wall nodes instead (tried first) failed the
/// hydrostatic column within 0.3 s at H/dx = 40: a pressure checkerboard grew where the floor
/// meets the side walls and at the wall nodes above the free surface.
pub(in crate::simulation) fn update_particle_walls<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, PARTICLE_WALL);
}

/// Pressure, density and velocity of every wall node from the fluid around it (the sums of
/// [`update_dummies`]); the treatment's `rule` turns the interpolated fluid velocity ṽ into
/// the node's velocity: the kinematic one into `vel`, the viscous one into `vstar` (what the
/// viscous stress reads when `method.wall_velocities = "step_start"`; after the kick by
/// default, [`mirror_velocities`] takes it again from v*).
fn extrapolate_to_walls<K: Kernel>(sim: &mut Simulation, rule: WallVelocityRule) {
    let mut state = std::mem::take(&mut sim.dummy_state);
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let nf = sim.n_fluid;
    let m = sim.params.material;
    let params = &sim.params;
    let g = sim.params.gravity;
    let tension_floor = sim.params.safeguards.wall_tension_floor;
    let mirrors_tension = sim.params.safeguards.wall_mirrors_tension;
    // a wall node faces fluid when a fluid node lies within FACING of its mirror point
    let facing2 = (FACING * sim.params.dx).powi(2);
    let (pos, nbrs, walls) = ((&sim.pos[..], sim.params.periodic), &sim.nbrs, &sim.walls);
    let (vel_f, rho_f) = (&sim.vel[..nf], &sim.rho[..nf]);
    let centripetal = params.wall_pressure == WallPressure::Centripetal;
    let sim_fluid = FluidAround::of(sim);
    (nf..pos.0.len())
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|w| {
            let (mut sw, mut sp, mut sr, mut sv) = (0.0, 0.0, V2::zeros(), V2::zeros());
            let (normal, depth) = (walls.normals[w - nf], walls.depth[w - nf]);
            for_fluid_in_front(pos, nbrs, walls, nf, w, |f, r| {
                let wk = kernel.value(&r);
                sw += wk;
                sp += params.pressure(rho_f[f]) * wk;
                sr += r * (rho_f[f] * wk);
                sv += vel_f[f] * wk;
            });
            // the signed curvature of the node's wall line where its fluid's centripetal
            // acceleration counts: 0 along a straight wall and by default, where its sum is
            // not taken (a second sweep of the row, so that the default's has no branch)
            let kappa = if centripetal {
                walls.curvature[w - nf]
            } else {
                0.0
            };
            let sc = if kappa != 0.0 {
                centripetal_sum(&kernel, sim_fluid, w, normal)
            } else {
                0.0
            };
            if sw <= 0.0 {
                let u = walls.velocity[w - nf];
                return (0.0, m.rho0, u, u, Extrapolation::NoFluid);
            }
            // the wall tension floor (a safeguard): a wall does not pull on the fluid; with
            // `wall_mirrors_tension`, only where it faces none (above a free surface that meets
            // it), and where it does it mirrors the fluid, tension included (a lid on a full
            // tank)
            let extrapolated = if kappa != 0.0 {
                (sp + g.dot(&sr) + kappa * sc) / sw
            } else {
                (sp + g.dot(&sr)) / sw
            };
            let faces_fluid = || faces_fluid(sim_fluid, w, normal * (2.0 * depth), facing2);
            let clamp = tension_floor && !(mirrors_tension && extrapolated < 0.0 && faces_fluid());
            let p = wall_pressure(extrapolated, clamp);
            let what = if p != extrapolated {
                Extrapolation::TensionClamped
            } else {
                Extrapolation::Plain
            };
            let k = w - nf;
            let (n, slip, u) = (walls.normals[k], walls.slip[k], walls.velocity[k]);
            let wall = (params.wall_mirror, walls.curvature[k], depth, n);
            let mean_r = || mean_offset(&kernel, pos, nbrs, walls, nf, w);
            let v = carry(wall, mean_r, sv / sw);
            let (vw, vs) = (
                (rule.kinematic)(v, n, slip, u),
                (rule.viscous)(v, n, slip, u),
            );
            let rho = wall_density(&m, p);
            (p, rho, vw, vs, what)
        })
        .collect_into_vec(&mut state);
    store_wall_state(sim, state);
}

/// A wall node's extrapolated p, ρ, kinematic and viscous velocities, and what the
/// extrapolation did.
pub(in crate::simulation) type WallState = (f64, f64, V2, V2, Extrapolation);

impl<'a> FluidAround<'a> {
    fn of(sim: &'a Simulation) -> Self {
        let nf = sim.n_fluid;
        Self {
            pos: &sim.pos,
            periodic: sim.params.periodic,
            nbrs: &sim.nbrs,
            walls: &sim.walls,
            nf,
            vel: &sim.vel[..nf],
            rho: &sim.rho[..nf],
        }
    }
}

/// A fluid node lies within √`facing2` of wall node `w`'s mirror point, `to_mirror` from it
/// (the node faces fluid).
#[inline(always)]
fn faces_fluid(fluid: FluidAround, w: usize, to_mirror: V2, facing2: f64) -> bool {
    let mirror = fluid.pos[w] + to_mirror;
    fluid.nbrs.row(w).iter().any(|&f| {
        let f = f as usize;
        f < fluid.nf
            && (fluid.periodic.near(fluid.pos[f], mirror) - mirror).norm_squared() < facing2
    })
}

/// The density of a wall node at pressure `p`: a tension beyond −κ (possible with the tension
/// floor off) has none, and the wall is held at the most negative one.
#[inline(always)]
fn wall_density(m: &crate::physics::Material, p: f64) -> f64 {
    m.density(p)
        .unwrap_or_else(|| m.density(-0.999 * m.kappa).unwrap())
}

/// The fluid a wall node's sums read.
#[derive(Clone, Copy)]
struct FluidAround<'a> {
    pos: &'a [V2],
    periodic: Periodicity<2>,
    nbrs: &'a NeighbourList,
    walls: &'a WallParticles,
    nf: usize,
    vel: &'a [V2],
    rho: &'a [f64],
}

/// Σ_f ρ_f W |v_t,f|² (x_f − x_w)·n over the fluid in front of wall node `w`: the sum of the
/// fluid's centripetal acceleration along a curved wall, −a_f·(x_w − x_f) with a_f = κ |v_t|² n
/// (its curvature κ applied by the caller).
#[inline(always)]
fn centripetal_sum<K: Kernel>(
    kernel: &ScaledKernel<K, 2>,
    fluid: FluidAround,
    w: usize,
    normal: V2,
) -> f64 {
    let mut sc = 0.0;
    for_fluid_in_front(
        (fluid.pos, fluid.periodic),
        fluid.nbrs,
        fluid.walls,
        fluid.nf,
        w,
        |f, r| {
            let (v, wk) = (fluid.vel[f], kernel.value(&r));
            let vn = v.dot(&normal);
            sc += fluid.rho[f] * wk * (v.norm_squared() - vn * vn) * (-r.dot(&normal));
        },
    );
    sc
}

/// The wall nodes' pressure, density and velocities from `state`, counting what the
/// extrapolation did; `state` is kept as the next step's buffer.
fn store_wall_state(sim: &mut Simulation, state: Vec<WallState>) {
    let nf = sim.n_fluid;
    for (w, &(p, rho, v, vs, what)) in (nf..sim.pos.len()).zip(&state) {
        sim.pressure[w] = p;
        sim.rho[w] = rho;
        sim.vel[w] = v;
        sim.vstar[w] = vs;
        match what {
            Extrapolation::Plain => {}
            Extrapolation::NoFluid => sim.counts.empty_wall_nodes += 1,
            Extrapolation::TensionClamped => sim.counts.wall_tension_clamps += 1,
        }
    }
    sim.dummy_state = state;
}

#[cfg(test)]
mod tests {
    use crate::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene, WallSpec};
    use crate::simulation::V2;
    use crate::walls::{Side, Slip, WallPressure};

    /// Couette flow u = U y/H between a no-slip wall at rest (y = 0) and one sliding at U
    /// (y = H), periodic in x: the dummies' viscous velocities continue the linear profile
    /// exactly, those with fluid in reach from it and those beyond it from the dummies in front
    /// of them ([`super::continue_no_slip`]). Adami et al.'s mirror 2u − ṽ misses by about
    /// U dx/H at every dummy, and a deep dummy left at rest behind the sliding wall by U.
    #[test]
    fn no_slip_dummies_continue_a_linear_profile_exactly() {
        let (h, u, n) = (1.0, 2.0, 16);
        let dx = h / n as f64;
        let run = RunSection {
            periodic: Some(crate::scene::PeriodicSpec {
                x: Some([0.0, 8.0 * dx]),
                y: None,
            }),
            ..RunSection::new(1.0, 1.0)
        };
        let wall = |y: f64, side: Side, velocity: [f64; 2]| WallSpec {
            velocity,
            ..WallSpec::polyline(vec![[-1.0, y], [2.0, y]], side).with_slip(Slip::NoSlip)
        };
        let mut sim = Scene::new(
            run,
            MethodSection::new(dx),
            MaterialSection::new(1.0, 10.0, 0.1),
        )
        .with_gravity([0.0, 0.0])
        .with_fluid(FluidRegion {
            velocity_gradient: [[0.0, u / h], [0.0, 0.0]],
            ..FluidRegion::rectangle([0.0, 0.0], [8.0 * dx, h])
        })
        .with_wall(wall(0.0, Side::Left, [0.0, 0.0]))
        .with_wall(wall(h, Side::Right, [u, 0.0]))
        .build()
        .expect("builds");
        sim.accelerations().expect("a zero-length step");
        let nf = sim.n_fluid;
        let (mut worst, mut deep): (f64, usize) = (0.0, 0);
        for w in nf..sim.pos.len() {
            let exact = V2::new(u * sim.pos[w].y / h, 0.0);
            worst = worst.max((sim.vstar[w] - exact).norm());
            deep += usize::from(sim.walls().depth[w - nf] > 2.0 * dx);
        }
        assert!(deep > 0, "no dummy beyond the fluid's reach");
        let bound = 1e3 * f64::EPSILON * u;
        assert!(
            worst <= bound,
            "worst dummy velocity error {worst:e} > {bound:e}"
        );
    }

    /// Fluid in rigid rotation ω inside a circular cavity (no gravity) holds the pressure
    /// p(r) = p₀ + ρ₀ ω² r² / 2, which the dummies behind the wall continue. Eq. 27 with only
    /// g misses its rise from the fluid to the node, ρ₀ ω² R d over a distance d; with the
    /// fluid's centripetal acceleration it is left with ρ₀ ω² d² / 2 of the quadratic and
    /// ρ₀ ω² d (R − r_f) of taking the wall's curvature 1/R for that of the particle's path
    /// 1/r_f: O(d/R) of the rise. Returns the worst error at a dummy of the first ring (those
    /// behind it have no fluid in reach here), over ρ₀ ω² R dx.
    fn wall_pressure_error(mode: WallPressure) -> f64 {
        let (radius, dx, omega, p0) = (0.5, 0.02, 4.0, 1.0e3);
        let rho0 = 1000.0;
        let method = MethodSection {
            wall_pressure: mode,
            ..MethodSection::new(dx)
        };
        let scene = Scene::new(
            RunSection::new(1.0, 1.0),
            method,
            MaterialSection::new(rho0, 40.0, 0.0),
        )
        .with_gravity([0.0, 0.0])
        .with_fluid(FluidRegion::circle([0.0, 0.0], radius - dx))
        .with_wall(WallSpec::circle([0.0, 0.0], radius, Side::Inside));
        let mut sim = scene.build().expect("builds");
        let exact = |x: &V2| p0 + 0.5 * rho0 * omega * omega * x.norm_squared();
        let nf = sim.n_fluid;
        for f in 0..nf {
            let x = sim.pos[f];
            sim.vel[f] = V2::new(-omega * x.y, omega * x.x);
            sim.rho[f] = sim.params.material.density(exact(&x)).expect("p > −κ");
        }
        sim.accelerations().expect("a zero-length step");
        let scale = rho0 * omega * omega * radius * dx;
        (nf..sim.pos.len())
            .filter(|&w| sim.walls().depth[w - nf] < dx)
            .map(|w| (sim.pressure[w] - exact(&sim.pos[w])).abs() / scale)
            .fold(0.0, f64::max)
    }

    /// Along a curved wall the fluid's centripetal acceleration sets the wall pressure: with it
    /// the error is a small fraction of the rise eq. 27 misses without it.
    #[test]
    fn a_rotating_fluid_continues_its_pressure_into_a_curved_wall() {
        let with = wall_pressure_error(WallPressure::Centripetal);
        let without = wall_pressure_error(WallPressure::Hydrostatic);
        // without: the first ring lies ≈ 2 dx behind the fluid's weighted centroid, so the
        // missed rise is about 2 ρ₀ ω² R dx (measured 1.95); with: d/R ≈ 0.08 of it and the
        // quadratic's ρ₀ ω² d²/2 (measured 0.18)
        assert!(without > 1.0, "without the centripetal part: {without}");
        assert!(with < 0.15 * without, "{with} against {without} without");
    }
}
