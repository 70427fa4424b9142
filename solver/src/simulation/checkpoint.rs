//! The state a run needs to continue bitwise: particle arrays, clock, the previous step's
//! accelerations and Δt, the positions at which the neighbour rows were last built (so that the
//! rows, and with them the order of every sum, are the same after a restart), the warm start of
//! the consistent mass solve, and the counters. Floating-point values are kept as their bit
//! patterns, so a checkpoint written as text restores every bit.

use super::{Counters, Simulation, V2};
use serde::{Deserialize, Serialize};

/// A checkpoint of a [`Simulation`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    pub nodes: usize,
    pub n_fluid: usize,
    pub time: u64,
    pub steps: u64,
    pub dt_prev: u64,
    pub pos: Vec<[u64; 2]>,
    pub vel: Vec<[u64; 2]>,
    pub rho: Vec<u64>,
    pub mass: Vec<u64>,
    pub acc: Vec<[u64; 2]>,
    /// Positions at the last neighbour build (empty before the first step).
    pub grid_positions: Vec<[u64; 2]>,
    pub mass_solution: Vec<[u64; 2]>,
    pub counters: Counters,
    /// The energy budget's sums, when the run keeps one.
    #[serde(default)]
    pub dissipation: Option<[u64; 5]>,
    /// The energy budget's wall work, when the run keeps one.
    #[serde(default)]
    pub wall_work: Option<u64>,
    #[serde(default)]
    pub body_force_work: Option<u64>,
    /// The inlets' state, when the scene has inlets.
    #[serde(default)]
    pub inlets: Option<InletCheckpoint>,
}

/// The inlets' state: the newest position of every column, the inlet particles' columns and
/// prescribed positions, and what has been injected.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InletCheckpoint {
    pub newest: Vec<[u64; 2]>,
    pub buffer_columns: Vec<u32>,
    pub buffer_x: Vec<[u64; 2]>,
    pub injected: u64,
    pub injected_mass: u64,
}

fn bits(v: &[V2]) -> Vec<[u64; 2]> {
    v.iter().map(|v| [v.x.to_bits(), v.y.to_bits()]).collect()
}

fn vectors(b: &[[u64; 2]]) -> Vec<V2> {
    b.iter()
        .map(|b| V2::new(f64::from_bits(b[0]), f64::from_bits(b[1])))
        .collect()
}

fn scalars(b: &[u64]) -> Vec<f64> {
    b.iter().map(|&b| f64::from_bits(b)).collect()
}

impl Simulation {
    /// The state needed to continue this run bitwise ([`Simulation::restore`]).
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            nodes: self.pos.len(),
            n_fluid: self.n_fluid,
            time: self.time.to_bits(),
            steps: self.steps,
            dt_prev: self.dt_prev.to_bits(),
            pos: bits(&self.pos),
            vel: bits(&self.vel),
            rho: self.rho.iter().map(|r| r.to_bits()).collect(),
            mass: self.mass.iter().map(|m| m.to_bits()).collect(),
            acc: bits(&self.acc),
            grid_positions: bits(&self.grid_positions),
            mass_solution: bits(&self.mass_solution),
            counters: self.counters(),
            dissipation: self.budget.on.then(|| self.budget.totals.to_bits()),
            wall_work: self.budget.on.then(|| self.budget.wall_work.to_bits()),
            body_force_work: self
                .budget
                .on
                .then(|| self.budget.body_force_work.to_bits()),
            inlets: self.inlets.as_ref().map(|i| InletCheckpoint {
                newest: bits(&i.columns.iter().map(|c| c.newest).collect::<Vec<_>>()),
                buffer_columns: i.buffer.iter().map(|b| b.column).collect(),
                buffer_x: bits(&i.buffer.iter().map(|b| b.x).collect::<Vec<_>>()),
                injected: i.injected,
                injected_mass: i.injected_mass.to_bits(),
            }),
        }
    }

    /// Continues from `c` in a simulation built from the same scene: the particle state, the
    /// clock and the counters are replaced, and the neighbour rows are rebuilt at the positions
    /// of their last build. Refuses a checkpoint of another particle layout (with inlets, the
    /// fluid count may differ, the walls may not).
    pub fn restore(&mut self, c: &Checkpoint) -> Result<(), String> {
        if let (Some(ours), Some(theirs)) = (self.inlets.as_ref(), c.inlets.as_ref()) {
            let n = theirs.buffer_x.len();
            if theirs.newest.len() != ours.columns.len()
                || theirs.buffer_columns.len() != n
                || theirs
                    .buffer_columns
                    .iter()
                    .any(|&k| k as usize >= ours.columns.len())
                || c.nodes - c.n_fluid.min(c.nodes) != self.n_walls()
                || c.n_fluid < n
            {
                return Err("the checkpoint's inlets do not match the scene's".into());
            }
            // the particle arrays take the checkpoint's sizes (their values are replaced below)
            self.pos.resize(c.nodes, V2::zeros());
            self.n_fluid = c.n_fluid;
        } else if self.inlets.is_some() != c.inlets.is_some() {
            return Err("the checkpoint and the scene differ in their inlets".into());
        }
        let n = self.pos.len();
        let sizes = [c.pos.len(), c.vel.len(), c.rho.len(), c.mass.len()];
        if c.nodes != n || c.n_fluid != self.n_fluid || sizes.iter().any(|&s| s != n) {
            return Err(format!(
                "the checkpoint holds {} nodes ({} fluid), the scene {n} ({} fluid)",
                c.nodes, c.n_fluid, self.n_fluid
            ));
        }
        if c.acc.len() != self.n_fluid
            || c.mass_solution.len() != self.n_fluid
            || !(c.grid_positions.is_empty() || c.grid_positions.len() == n)
        {
            return Err("the checkpoint's arrays do not match its particle count".into());
        }
        self.pos = vectors(&c.pos);
        self.vel = vectors(&c.vel);
        self.rho = scalars(&c.rho);
        self.mass = scalars(&c.mass);
        self.acc = vectors(&c.acc);
        self.mass_solution = vectors(&c.mass_solution);
        if self.inlets.is_some() {
            self.resize_work_buffers();
        }
        self.time = f64::from_bits(c.time);
        self.steps = c.steps;
        self.dt_prev = f64::from_bits(c.dt_prev);
        let grid = vectors(&c.grid_positions);
        if grid.is_empty() {
            self.grid_positions.clear();
        } else {
            // the rows as the last build made them, from the positions it saw
            let current = std::mem::replace(&mut self.pos, grid);
            self.grid_positions.clear();
            let radius = self.passes.support * self.params.h;
            super::passes::neighbours::refresh_neighbours(self, radius, self.passes.transposed);
            self.pos = current;
        }
        self.counts = c.counters;
        if let (Some(i), Some(ci)) = (self.inlets.as_mut(), c.inlets.as_ref()) {
            for (col, x) in i.columns.iter_mut().zip(vectors(&ci.newest)) {
                col.newest = x;
            }
            i.buffer = ci
                .buffer_columns
                .iter()
                .zip(vectors(&ci.buffer_x))
                .map(|(&column, x)| crate::inlet::BufferParticle { column, x })
                .collect();
            i.injected = ci.injected;
            i.injected_mass = f64::from_bits(ci.injected_mass);
        }
        if let Some(b) = c.dissipation {
            self.budget.on = true;
            self.budget.totals = super::Dissipation::from_bits(b);
            // a checkpoint from before the wall work was counted: NaN, not a wrong zero
            self.budget.wall_work = c.wall_work.map_or(f64::NAN, f64::from_bits);
            self.budget.body_force_work = c.body_force_work.map_or(f64::NAN, f64::from_bits);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::Scene;

    /// Stepping on from a restored checkpoint gives the bits of stepping on without one, with
    /// walls (whose rows and near-wall flags come from the rebuilt neighbour list).
    #[test]
    fn a_restored_checkpoint_continues_bitwise() {
        // and a tank filled through an inlet, whose particle count changes between the two
        let filling = r#"
            [run]
            end_time = 1.0
            output_interval = 0.1
            [method]
            dx = 0.02
            [material]
            rho0 = 1000.0
            c0 = 20.0
            [[inlet]]
            from = [0.1, 0.3]
            to = [0.2, 0.3]
            velocity = [0.0, -1.5]
            [[wall]]
            shape = "polyline"
            points = [[0.0, 0.5], [0.0, 0.0], [0.4, 0.0], [0.4, 0.5]]
            fluid = "left"
        "#;
        for text in [
            include_str!("../../../scenes/wall_impact.toml"),
            include_str!("../../../scenes/hydrostatic.toml"),
            filling,
        ] {
            let scene = Scene::from_toml(text).unwrap();
            let mut a = scene.build().unwrap();
            for _ in 0..75 {
                a.step().unwrap();
            }
            let c = a.checkpoint();
            let mut b = scene.build().unwrap();
            // the inlet has spawned particles: the restore takes the checkpoint's count
            assert_eq!(a.n_fluid != b.n_fluid, !scene.inlets.is_empty());
            b.restore(&c).unwrap();
            assert_eq!(b.checkpoint(), c);
            for _ in 0..60 {
                a.step().unwrap();
                b.step().unwrap();
            }
            assert_eq!(a.pos, b.pos);
            assert_eq!(a.vel, b.vel);
            assert_eq!(a.rho, b.rho);
            assert_eq!(a.counters(), b.counters());
            assert_eq!(a.inlets(), b.inlets());
        }
    }
}
