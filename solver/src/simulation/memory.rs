//! What a simulation holds in memory, in two parts: arrays of one entry per node (the state and
//! the per-node work buffers) and arrays of one entry per neighbour pair (the rows, their
//! transposed index, stored shape functions or kernel values). Counted from the arrays'
//! capacities, so it is what is allocated, not what a step happens to use; small fixed parts
//! (the step's function table, the inlets' gate list) are left out.

use super::Simulation;

/// Heap bytes of a simulation's arrays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct Memory {
    /// Arrays of one entry per node (fluid and wall), with the wall particles' data.
    pub per_node: usize,
    /// Arrays of one entry per neighbour pair.
    pub per_pair: usize,
    /// Nodes (fluid and wall) and stored pairs, the denominators of the two figures.
    pub nodes: usize,
    pub pairs: usize,
}

impl Memory {
    pub fn total(&self) -> usize {
        self.per_node + self.per_pair
    }

    /// Bytes per node of the per-node arrays.
    pub fn bytes_per_node(&self) -> f64 {
        self.per_node as f64 / self.nodes.max(1) as f64
    }

    /// Bytes per pair of the per-pair arrays.
    pub fn bytes_per_pair(&self) -> f64 {
        self.per_pair as f64 / self.pairs.max(1) as f64
    }
}

/// Heap bytes of a vector's allocation (its capacity), for this module's and the others' counts.
pub(crate) fn vec_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl Simulation {
    /// The heap bytes of the arrays this simulation holds now.
    pub fn memory(&self) -> Memory {
        let per_node = vec_bytes(&self.pos)
            + vec_bytes(&self.vel)
            + vec_bytes(&self.rho)
            + vec_bytes(&self.mass)
            + vec_bytes(&self.acc)
            + vec_bytes(&self.grid_positions)
            + vec_bytes(&self.rank)
            + vec_bytes(&self.vol)
            + vec_bytes(&self.body_weight)
            + vec_bytes(&self.pressure)
            + vec_bytes(&self.stress)
            + vec_bytes(&self.vstar)
            + vec_bytes(&self.drho)
            + vec_bytes(&self.vhat)
            + self.gradients.heap_bytes()
            + self.passes.stabilisers.heap_bytes()
            + vec_bytes(&self.near_wall)
            + vec_bytes(&self.row_mass)
            + vec_bytes(&self.node_scratch)
            + self.cg.heap_bytes()
            + self.consistent.heap_bytes()
            + vec_bytes(&self.force)
            + vec_bytes(&self.mass_solution)
            + vec_bytes(&self.dummy_state)
            + self.no_slip.heap_bytes()
            + self.walls.heap_bytes()
            + self.budget.heap_bytes()
            + self.inlets.as_ref().map_or(0, |i| i.heap_bytes())
            + self.nbrs.row_bytes();
        let per_pair = self.nbrs.pair_bytes()
            + vec_bytes(&self.transpose)
            + vec_bytes(&self.sf.n)
            + vec_bytes(&self.sf.grad)
            + vec_bytes(&self.radial);
        Memory {
            per_node,
            per_pair,
            nodes: self.pos.len(),
            pairs: self.nbrs.pairs(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene};

    /// A drop's arrays: per node at least its state (position, velocity, density, mass,
    /// acceleration: 56 bytes), per pair at least the index, its transpose and the stored linear
    /// MLS shape functions (4 + 4 + 8 + 16 bytes).
    #[test]
    fn counts_at_least_the_state_and_the_stored_pairs() {
        let dx = 0.05;
        let method = MethodSection {
            approximation: crate::approx::ApproxKind::MlsLinear,
            ..MethodSection::new(dx).paper()
        };
        let mut sim = Scene::new(
            RunSection::new(1.0, 1.0),
            method,
            MaterialSection::new(1000.0, 20.0, 0.0),
        )
        .with_gravity([0.0, 0.0])
        .with_fluid(FluidRegion::circle([0.0, 0.0], 0.5))
        .build()
        .unwrap();
        sim.step().unwrap();
        let m = sim.memory();
        assert_eq!(m.nodes, sim.pos.len());
        assert_eq!(m.pairs, sim.neighbours().pairs());
        assert!(m.bytes_per_node() >= 56.0, "{m:?}");
        assert!(m.bytes_per_pair() >= 32.0, "{m:?}");
        // and not wildly more: the per-pair arrays are the ones named above and the rebuild's
        // block buffers (another 4 bytes), with Vec's growth slack
        assert!(m.bytes_per_pair() <= 2.0 * 36.0, "{m:?}");
    }
}
