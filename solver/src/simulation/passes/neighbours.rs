//! Neighbour rows of every node over the support radius plus the skin, reused while no fluid
//! particle has moved more than half the skin since the last build; with them the transposed
//! index (for the force pass of stored shape functions) and the near-wall flags.

use crate::neighbours::CellGrid;
use crate::par::ROW_BLOCK;
use crate::simulation::Simulation;
use rayon::prelude::*;

/// Rebuilds the neighbour rows (support `radius` plus skin), and the transposed index when
/// `transpose` is set, when some particle has moved more than half the skin since the last
/// build. Marks the fluid particles whose row holds a wall node.
pub(in crate::simulation) fn refresh_neighbours(
    sim: &mut Simulation,
    radius: f64,
    transpose: bool,
) {
    let skin = sim.skin * radius;
    let periodic = sim.params.periodic;
    // (a particle that wrapped across a seam has moved by its distance to the nearest image)
    let moved = sim.grid_positions.len() == sim.pos.len()
        && sim.pos[..sim.n_fluid]
            .par_iter()
            .zip(&sim.grid_positions[..sim.n_fluid])
            .all(|(a, b)| (periodic.near(*a, *b) - b).norm_squared() < 0.25 * skin * skin);
    if moved {
        return;
    }
    let reach = radius + skin;
    let grid = CellGrid::periodic(&sim.pos, reach, periodic);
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
    sim.counts.rebuilds += 1;
}
