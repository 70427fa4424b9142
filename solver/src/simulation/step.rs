//! One step of the scheme, pass by pass (the data flow is in the module notes of
//! [`crate::simulation`]).

use super::shapes::{PairShape, ShapeMode, Shapes};
use super::wall_state::reference_pressure;
use super::{Simulation, StepError, WallModel, CLEARANCE, C_ACCEL, C_VISCOUS, T2, V2};
use crate::approx::Cloud;
use crate::kernel::Kernel;
use crate::mass::{solve_consistent, MassOperator, MassTreatment};
use crate::neighbors::CellGrid;
use crate::par::{first_where, ROW_BLOCK};
use crate::physics::{
    add_artificial_viscosity, add_density_diffusion, cauchy_stress, DiffusionNodes, PairNodes,
};
use rayon::prelude::*;

/// Rebuilds the neighbour rows (support radius plus skin), and the transposed index when
/// `transpose` is set, when some particle has moved more than half the skin since the last
/// build.
fn refresh_neighbours(sim: &mut Simulation, radius: f64, transpose: bool) {
    let skin = sim.skin * radius;
    let moved = sim.grid_positions.len() == sim.pos.len()
        && sim.pos[..sim.n_fluid]
            .par_iter()
            .zip(&sim.grid_positions[..sim.n_fluid])
            .all(|(a, b)| (a - b).norm_squared() < 0.25 * skin * skin);
    if moved {
        return;
    }
    let reach = radius + skin;
    let grid = CellGrid::new(&sim.pos, reach);
    sim.nbrs.rebuild(&grid, &sim.pos, reach);
    sim.grid_positions.clone_from(&sim.pos);
    if transpose {
        sim.nbrs
            .transpose_into(&grid, &mut sim.rank, &mut sim.transpose);
    }
    if sim.n_walls() > 0 {
        let nf = sim.n_fluid;
        let nbrs = &sim.nbrs;
        sim.near_wall
            .par_iter_mut()
            .enumerate()
            .with_min_len(ROW_BLOCK)
            .for_each(|(i, near)| *near = nbrs.row(i).iter().any(|&k| k as usize >= nf));
    }
    sim.rebuilds += 1;
}

/// What the passes read the shape functions from, borrowed field by field from the simulation.
macro_rules! shapes {
    ($sim:expr) => {
        Shapes {
            nbrs: &$sim.nbrs,
            sf: &$sim.sf,
            transpose: &$sim.transpose,
            positions: &$sim.pos,
            volumes: &$sim.vol,
            radial: &$sim.radial,
        }
    };
}

pub(super) fn step<W: WallModel, S: ShapeMode, const VISCOUS: bool, const GRAVITY: bool>(
    sim: &mut Simulation,
) -> Result<(), StepError> {
    let h = sim.params.h;
    let radius = sim.kernels.support * h;
    let nf = sim.n_fluid;
    let m = sim.params.material;
    let g = sim.params.gravity;

    // 1. neighbours
    refresh_neighbours(sim, radius, S::STORED);
    // 2. walls
    (sim.kernels.walls)(sim);
    // 3. volumes, body-force weights, shape functions
    let dx2 = sim.params.dx * sim.params.dx;
    {
        let (mass, rho, pressure) = (&sim.mass, &sim.rho, &sim.pressure);
        sim.vol
            .par_iter_mut()
            .zip(&mut sim.body_weight)
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, (v, bw))| {
                *v = if i < nf || W::BOUNDARY_TERM {
                    mass[i] / rho[i]
                } else {
                    dx2
                };
                // Dummies are ghost fluid: their weight balances the hydrostatic part of their
                // extrapolated pressure gradient, so a dummy without pressure carries no weight.
                *bw = if i < nf || (W::QUADRATURE && pressure[i] > 0.0) {
                    rho[i] * *v
                } else {
                    0.0
                };
            });
    }
    if S::STORED {
        let cloud = Cloud {
            positions: &sim.pos,
            volumes: &sim.vol,
        };
        sim.fallback_rows +=
            (sim.kernels.shape)(&mut sim.sf, h, &sim.pos, &cloud, &sim.nbrs) as u64;
    } else {
        (sim.kernels.radial)(h, &sim.pos, &sim.nbrs, &mut sim.radial);
    }

    // 4. pressure and stress at every node
    let shapes = shapes!(sim);
    if VISCOUS {
        let half_dt = 0.5 * sim.dt_prev;
        let (vel, acc) = (&sim.vel, &sim.acc);
        sim.vstar
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, vs)| {
                *vs = if i < nf {
                    vel[i] + acc[i] * half_dt
                } else {
                    vel[i]
                }
            });
    }
    if VISCOUS {
        let (params, rho, vstar, wall_p) = (&sim.params, &sim.rho, &sim.vstar, &sim.pressure);
        let mu = m.mu;
        sim.stress
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, s)| {
                let p = if k < nf || !W::QUADRATURE {
                    params.pressure(rho[k])
                } else {
                    wall_p[k]
                };
                let mut l = T2::zeros();
                let vk = vstar[k];
                S::own(&shapes, k, |j, pair| {
                    l += (vstar[j] - vk) * pair.grad().transpose();
                });
                *s = cauchy_stress(p, mu, &l);
            });
    } else {
        // σ = −p I: the force pass needs only p, one number per node instead of a tensor
        // (dummy walls keep the extrapolated pressure they already hold)
        let (params, rho) = (&sim.params, &sim.rho);
        sim.pressure
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, p)| {
                if k < nf || !W::QUADRATURE {
                    *p = params.pressure(rho[k]);
                }
            });
    }

    // 5. forces on fluid particles, gathered over k ∈ nbr(i): N_i(x_k) and ∇N_i(x_k) through the
    //    transposed index, or from node i's own row for the kernel estimate (`shapes`)
    {
        let (stress, pressure) = (&sim.stress, &sim.pressure);
        let (vol, bw, mass) = (&sim.vol, &sim.body_weight, &sim.mass);
        let (walls, near_wall, pos) = (&sim.walls, &sim.near_wall, &sim.pos);
        // the support, so that what the correction sees does not depend on the skin
        let support2 = radius * radius;
        sim.acc
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, a)| {
                let mut f = V2::zeros();
                let mut weight = 0.0;
                // particle walls, rows that hold a wall node: the divergence residual of node i
                // and the N_i-weighted mean and the least pressure around it (over the
                // support), for the consistency correction below, made where a wall node lies
                // within the support of N_i
                let corrected = W::BOUNDARY_TERM && near_wall[i];
                let mut touches = false;
                let mut residual = V2::zeros();
                let (mut n_vol, mut p_bar, mut p_min) = (0.0, 0.0, f64::INFINITY);
                S::transposed(&shapes, i, |k, pair| {
                    if W::BOUNDARY_TERM && k >= nf {
                        // eq. 33: N_i(x_k) σ_k n A_k with n the fluid's outward normal
                        let w = k - nf;
                        let nda = walls.normals[w] * (pair.n() * walls.measure[w]);
                        if VISCOUS {
                            f -= stress[k] * nda;
                        } else {
                            f += nda * pressure[k];
                        }
                        residual += nda;
                        touches |= (pos[i] - pos[k]).norm_squared() < support2;
                        return;
                    }
                    if corrected && (pos[i] - pos[k]).norm_squared() < support2 {
                        let gv = pair.grad() * vol[k];
                        residual += gv;
                        let nv = pair.n() * vol[k];
                        // the mean normal stress −½ tr σ is p up to the viscous part
                        let p = if VISCOUS {
                            -0.5 * stress[k].trace()
                        } else {
                            pressure[k]
                        };
                        n_vol += nv;
                        p_bar += p * nv;
                        p_min = p_min.min(p);
                    }
                    if VISCOUS {
                        f -= stress[k] * pair.grad() * vol[k];
                    } else {
                        f += pair.grad() * pressure[k] * vol[k];
                    }
                    if GRAVITY {
                        weight += pair.n() * bw[k];
                    }
                });
                if touches && n_vol > 0.0 {
                    // Consistency of the boundary quadrature with the domain quadrature, a
                    // correction the paper does not make (the constant case of the variationally
                    // consistent integration of Chen, Hillman & Rüter 2013, IJNME 95:387). With one
                    // layer of wall particles, r_i = Σ_k ∇N_i(x_k) V_k + Σ_w N_i(x_w) n_w A_w (n_w
                    // into the fluid) is not the zero that ∫∇N_i dΩ = ∮ N_i n dΓ demands, and a
                    // uniform pressure p pushes node i by p r_i, of order p/dx (0.12 p/(ρ dx) in
                    // the uniform-pressure patch test). Shifting the test-function gradient of i
                    // by a constant times N_i so that r_i vanishes subtracts p_ref r_i, with p_ref
                    // the uniform part of the pressure around i ([`reference_pressure`]). Applied
                    // only to nodes with a wall node within their support (|x_i − x_w| < the
                    // support radius, not the neighbour rows' reach, so that the result does not
                    // depend on the skin): the interior keeps Σ_i f_i = 0.
                    // Nodes one hop further also see the walls through their neighbours' rows
                    // (their patch residual stays 0.005 p/(ρ dx), like dummy walls); correcting
                    // them too zeroes the patch test but reaches further into the free surface
                    // next to a wall, and the hydrostatic column failed sooner.
                    f -= residual * reference_pressure(p_bar / n_vol, p_min);
                }
                if GRAVITY {
                    f += g * weight;
                }
                *a = f / mass[i];
            });
    }

    mass_matrix(sim)?;
    if let Some(pass) = sim.kernels.artificial_viscosity {
        let mut acc = std::mem::take(&mut sim.acc);
        pass(sim, &mut acc);
        sim.acc = acc;
    }
    // 6. time step
    let (vel, rho, acc) = (&sim.vel, &sim.rho, &sim.acc);
    let (max_signal, max_acc) = (0..nf)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| (m.sound_speed(rho[i]) + vel[i].norm(), acc[i].norm()))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let mut dt = sim.params.cfl * h / max_signal.max(f64::MIN_POSITIVE);
    if VISCOUS {
        dt = dt.min(C_VISCOUS * h * h / m.nu());
    }
    if max_acc > 0.0 {
        dt = dt.min(C_ACCEL * (h / max_acc).sqrt());
    }
    if dt.is_nan() || dt < sim.params.dt_floor {
        let worst = (0..nf)
            .max_by(|&a, &b| acc[a].norm().total_cmp(&acc[b].norm()))
            .unwrap_or(0);
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: (nf > 0).then(|| (worst, sim.pos[worst])),
            what: format!(
                "time step {dt:.3e} s fell below the floor {:.3e} s (max |a| = {max_acc:.3e} m/s², \
                 max c + |v| = {max_signal:.3e} m/s)",
                sim.params.dt_floor
            ),
            hint: "run.dt_floor, run.cfl, or the scene's speeds against material.c0",
        });
    }
    dt = dt.min(sim.dt_cap_time - sim.time).max(0.0);

    // 7. velocities (eq. 34), then density (eq. 29, 35) and positions (eq. 36)
    let kick = 0.5 * (sim.dt_prev + dt);
    {
        let acc = &sim.acc;
        sim.vel[..nf]
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .zip(acc)
            .for_each(|(v, a)| *v += a * kick);
    }
    {
        let (vel, rho) = (&sim.vel, &sim.rho);
        let shapes = shapes!(sim);
        sim.drho[..nf]
            .par_iter_mut()
            .zip(&mut sim.vhat[..])
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, (d, vh))| {
                let vi = vel[i];
                let (mut div, mut v) = (0.0, V2::zeros());
                S::own(&shapes, i, |j, pair| {
                    let vj = vel[j];
                    div += (vj - vi).dot(&pair.grad());
                    v += vj * pair.n();
                });
                *d = -rho[i] * div;
                *vh = v;
            });
    }
    if let Some(pass) = sim.kernels.density_diffusion {
        // ∇ρ at the fluid nodes from this step's shape functions, for the gradient term
        let (rho, shapes) = (&sim.rho, shapes!(sim));
        sim.grad_rho.resize(nf, V2::zeros());
        sim.grad_rho
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, g)| {
                let (ri, mut sum) = (rho[i], V2::zeros());
                S::own(&shapes, i, |j, pair| sum += pair.grad() * (rho[j] - ri));
                *g = sum;
            });
        let mut drho = std::mem::take(&mut sim.drho);
        pass(sim, &mut drho[..nf]);
        sim.drho = drho;
    }
    sim.rho[..nf]
        .par_iter_mut()
        .zip(&sim.drho[..nf])
        .with_min_len(ROW_BLOCK)
        .for_each(|(r, d)| *r += dt * d);
    sim.pos[..nf]
        .par_iter_mut()
        .zip(&sim.vhat[..nf])
        .with_min_len(ROW_BLOCK)
        .for_each(|(x, v)| *x += v * dt);
    if W::QUADRATURE || W::BOUNDARY_TERM {
        let (clearance, band) = (CLEARANCE * sim.params.dx, radius);
        let (walls, near) = (&sim.walls, &sim.near_wall);
        sim.wall_corrections += sim.pos[..nf]
            .par_iter_mut()
            .zip(&mut sim.vel[..nf])
            .zip(near)
            .with_min_len(ROW_BLOCK)
            .map(|((x, v), &near)| u64::from(near && walls.keep_clear(x, v, clearance, band)))
            .sum::<u64>();
    }
    sim.time += dt;
    sim.dt_prev = dt;
    sim.steps += 1;

    // checks: the lowest offending index, for any thread count
    let (lo, hi) = sim.params.domain;
    let (pos, vel, rho) = (&sim.pos, &sim.vel, &sim.rho);
    let bad = first_where(nf, |i| {
        !(rho[i].is_finite()
            && rho[i] > 0.0
            && pos[i].x.is_finite()
            && pos[i].y.is_finite()
            && vel[i].x.is_finite()
            && vel[i].y.is_finite())
    });
    if let Some(i) = bad {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: format!(
                "non-finite or non-positive state (ρ = {:e}, v = ({:e}, {:e}))",
                rho[i], vel[i].x, vel[i].y
            ),
            hint: "run.cfl (smaller), method.h_over_dx, material.c0",
        });
    }
    let out = first_where(nf, |i| {
        let p = pos[i];
        p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y
    });
    if let Some(i) = out {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: "particle left the domain".into(),
            hint: "run.domain, or the walls (is the fluid leaking through a wall?)",
        });
    }
    Ok(())
}

/// The artificial-viscosity pass of kernel K over the current state (v^{k−½} for fluid, the
/// wall values for wall nodes).
pub(super) fn artificial_viscosity<K: Kernel>(sim: &Simulation, acc: &mut [V2]) {
    let nodes = PairNodes {
        positions: &sim.pos,
        velocities: &sim.vel,
        densities: &sim.rho,
        masses: &sim.mass,
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_artificial_viscosity::<K>(&nodes, &p.material, p.artificial_viscosity, p.h, acc);
}

/// The δ-SPH density-diffusion pass of kernel K over the current state and the nodal density
/// gradients of this step.
pub(super) fn density_diffusion<K: Kernel>(sim: &Simulation, drho: &mut [f64]) {
    let nodes = DiffusionNodes {
        positions: &sim.pos,
        densities: &sim.rho,
        volumes: &sim.vol,
        gradients: &sim.grad_rho,
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_density_diffusion::<K>(&nodes, p.density_diffusion, p.h, p.material.c0(), drho);
}

/// Replaces the lumped accelerations f_i / M_i of the force pass by the solution of the chosen
/// mass matrix (eq. 30–31, [`crate::mass`]).
fn mass_matrix(sim: &mut Simulation) -> Result<(), StepError> {
    if sim.params.variant.mass == MassTreatment::Lumped {
        return Ok(()); // the force pass already divided by M_i
    }
    let nf = sim.n_fluid;
    let op = MassOperator {
        neighbours: &sim.nbrs,
        transpose: &sim.transpose,
        n: &sim.sf.n,
        quadrature_mass: &sim.body_weight,
        n_fluid: nf,
    };
    sim.row_mass.resize(nf, 0.0);
    sim.node_scratch.resize(sim.pos.len(), 0.0);
    op.row_sums(&mut sim.node_scratch, &mut sim.row_mass);
    if let Some(i) = (0..nf).find(|&i| sim.row_mass[i].is_nan() || sim.row_mass[i] <= 0.0) {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, sim.pos[i])),
            what: format!("row-sum mass {:e} kg is not positive", sim.row_mass[i]),
            hint: "method.mass (\"lumped\" always works), method.h_over_dx",
        });
    }
    match sim.params.variant.mass {
        MassTreatment::Lumped => unreachable!("returned above"),
        MassTreatment::RowSum => {
            let (mass, row) = (&sim.mass, &sim.row_mass);
            sim.acc
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, a)| *a *= mass[i] / row[i]);
        }
        MassTreatment::Consistent => {
            sim.force.clear();
            sim.force
                .extend(sim.acc.iter().zip(&sim.mass).map(|(a, m)| a * *m));
            match solve_consistent(
                &op,
                &sim.force,
                &sim.row_mass,
                &mut sim.mass_solution,
                &mut sim.cg,
            ) {
                Ok(it) => sim.cg_iterations += it as u64,
                Err(residual) => {
                    return Err(StepError {
                        step: sim.steps,
                        time: sim.time,
                        particle: None,
                        what: format!(
                            "the consistent mass solve stopped at relative residual {residual:.2e}"
                        ),
                        hint: "method.mass (\"row_sum\" or \"lumped\")",
                    })
                }
            }
            sim.acc.copy_from_slice(&sim.mass_solution);
        }
    }
    Ok(())
}
