//! Inlets: a gate segment through which fluid enters at a prescribed velocity (the mould's gate,
//! paper §4). Not in the paper's text, which does not say how its jet enters; this is the buffer
//! of inflow particles of open-boundary SPH (Lastiwka, Basa & Quinlan, IJNMF 61, 2009; Federico
//! et al., Eur. J. Mech. B 34, 2012), written for the Galerkin nodes of this solver.
//!
//! Upstream of the gate line lie `layers` layers of **inlet particles** at spacing dx, in
//! columns of width w/n across the gate (n = round(w/dx)). While the gate is open they move at
//! their column's prescribed velocity U_k, whatever the forces on them; they are nodes of the
//! approximation and quadrature points like fluid particles, so the fluid downstream sees a full
//! support. Their density is held at ρ₀, so the gate is at the ambient pressure p = 0: right for
//! a jet entering open space (the mould before it fills), not for a gate with a filled cavity
//! behind it, which would need a pressure condition. (Evolving their density by continuity was
//! tried first: the dummies of the wall beside the gate, mirroring the jet's velocity, compressed
//! the inlet particles at the gate's corners by 0.5 %, and the jet left the gate 3 % too fast at
//! w/dx = 16.) When an inlet particle crosses the
//! gate line it becomes fluid and is then free; when the newest particle of a column has moved
//! dx along the gate normal, a new one is spawned dx behind it. Each column therefore passes one
//! particle of mass ρ₀ (w/n) dx every dx/(U_k·n̂) seconds: the mass inflow is exactly
//! ρ₀ (w/n) Σ_k U_k·n̂, which is ρ₀ U w for a uniform profile (tested to round-off in particle
//! count × mass). Outside `[start, end)` the gate is shut: its particles stand still.
//!
//! In the simulation's arrays the inlet particles are the last `n_buffer` of the fluid range
//! (fluid, then inlet, then walls); a crossing particle is swapped to the front of that block,
//! and a spawned one appended at its end, so a scene without an inlet carries none of this.

use crate::math::Vector;
use serde::{Deserialize, Serialize};

type V2 = Vector<2>;

/// The velocity profile across a gate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// The same velocity in every column.
    #[default]
    Uniform,
    /// Plane Poiseuille, 6 s (1 − s) times the mean at the column centres s ∈ (0, 1) (the
    /// columns' mean is then (1 + 1/(2n²)) times it: their flux is what the report states).
    Parabolic,
}

/// One gate: the segment from `a` to `b`, the (mean) inflow velocity and when it is open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gate {
    pub a: V2,
    pub b: V2,
    /// Inflow velocity (m/s); its component along the gate normal must be positive.
    pub velocity: V2,
    pub profile: Profile,
    /// Open from `start` (s) ...
    pub start: f64,
    /// ... until `end` (s).
    pub end: f64,
}

impl Gate {
    pub fn width(&self) -> f64 {
        (self.b - self.a).norm()
    }

    /// Unit tangent from `a` to `b`.
    pub fn tangent(&self) -> V2 {
        (self.b - self.a) / self.width()
    }

    /// Unit normal of the gate line on the side the fluid enters (U·n̂ > 0; zero if U is
    /// along the gate).
    pub fn normal(&self) -> V2 {
        let t = self.tangent();
        let n = V2::new(-t.y, t.x);
        match self.velocity.dot(&n) {
            s if s > 0.0 => n,
            s if s < 0.0 => -n,
            _ => V2::zeros(),
        }
    }

    /// Number of columns at spacing ≈ dx.
    pub fn columns(&self, dx: f64) -> usize {
        (self.width() / dx).round().max(1.0) as usize
    }

    /// The prescribed velocity of column `k` of `n`.
    pub fn column_velocity(&self, k: usize, n: usize) -> V2 {
        match self.profile {
            Profile::Uniform => self.velocity,
            Profile::Parabolic => {
                let s = (k as f64 + 0.5) / n as f64;
                self.velocity * (6.0 * s * (1.0 - s))
            }
        }
    }

    /// Open at time `t`.
    pub fn is_open(&self, t: f64) -> bool {
        t >= self.start && t < self.end
    }

    /// Signed distance of `x` past the gate line along its normal (m): negative upstream.
    pub fn past(&self, x: &V2) -> f64 {
        (x - self.a).dot(&self.normal())
    }

    /// Whether `x` lies in the strip the inlet particles occupy: across the gate, and within
    /// `depth` upstream of it.
    pub fn in_buffer(&self, x: &V2, depth: f64) -> bool {
        let along = (x - self.a).dot(&self.tangent());
        let s = self.past(x);
        (0.0..=self.width()).contains(&along) && s < 0.0 && s > -depth
    }
}

/// One column of inlet particles: its velocity, mass per particle, and where its newest
/// (most upstream) particle is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Column {
    pub gate: usize,
    pub velocity: V2,
    /// Mass of each of its particles, ρ₀ (w/n) dx (kg per metre of depth).
    pub mass: f64,
    /// The newest particle's position, advanced with the same arithmetic as the particles.
    pub newest: V2,
    /// The newest particle's distance past the gate at spawn (m), −(layers − ½) dx.
    pub spawn_at: f64,
}

/// An inlet particle: its column and its prescribed position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BufferParticle {
    pub column: u32,
    pub x: V2,
}

/// A new inlet particle for the simulation's arrays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewParticle {
    pub column: u32,
    pub x: V2,
    pub v: V2,
    pub mass: f64,
}

/// The inlets of a run and their particles.
#[derive(Clone, Debug, PartialEq)]
pub struct Inlets {
    pub gates: Vec<Gate>,
    pub columns: Vec<Column>,
    /// The inlet particles, in the order of the simulation's inlet block.
    pub buffer: Vec<BufferParticle>,
    pub dx: f64,
    pub rho0: f64,
    /// Particles that have crossed a gate and become fluid.
    pub injected: u64,
    /// Their mass (kg per metre of depth), summed as they cross.
    pub injected_mass: f64,
}

impl Inlets {
    /// Heap bytes of the per-particle arrays.
    pub fn heap_bytes(&self) -> usize {
        crate::simulation::memory::vec_bytes(&self.buffer)
            + crate::simulation::memory::vec_bytes(&self.columns)
    }
}

/// What one step of the inlets did to the particle arrays.
#[derive(Debug, Default, PartialEq)]
pub struct InletStep {
    /// Indices into the buffer (in increasing order) of the particles that crossed: the k-th
    /// is swapped with the buffer's k-th particle, so that they end up at its front.
    pub crossed: Vec<usize>,
    /// Their positions and velocities at the end of the step, in that order.
    pub crossed_state: Vec<(V2, V2)>,
    /// Particles to append at the end of the buffer.
    pub spawned: Vec<NewParticle>,
}

impl Inlets {
    /// The inlets of `gates` with `layers` layers of particles at spacing `dx`, density `rho0`.
    pub fn new(gates: Vec<Gate>, dx: f64, rho0: f64, layers: usize) -> Self {
        let mut columns = Vec::new();
        let mut buffer = Vec::new();
        for (g, gate) in gates.iter().enumerate() {
            let n = gate.columns(dx);
            let (t, nn) = (gate.tangent(), gate.normal());
            let lateral = gate.width() / n as f64;
            for k in 0..n {
                let velocity = gate.column_velocity(k, n);
                let on_gate = gate.a + t * ((k as f64 + 0.5) * lateral);
                let column = columns.len() as u32;
                // along the column's velocity, one dx of normal distance per particle
                let step = velocity / velocity.dot(&nn) * dx;
                let mut x = on_gate - step * 0.5;
                for l in 0..layers {
                    if l > 0 {
                        x -= step;
                    }
                    buffer.push(BufferParticle { column, x });
                }
                columns.push(Column {
                    gate: g,
                    velocity,
                    mass: rho0 * lateral * dx,
                    newest: x,
                    spawn_at: gate.past(&x),
                });
            }
        }
        Self {
            gates,
            columns,
            buffer,
            dx,
            rho0,
            injected: 0,
            injected_mass: 0.0,
        }
    }

    /// The initial inlet particles (positions, velocities at t = 0, masses), in buffer order.
    pub fn initial_particles(&self) -> Vec<NewParticle> {
        self.buffer
            .iter()
            .map(|b| {
                let c = &self.columns[b.column as usize];
                NewParticle {
                    column: b.column,
                    x: b.x,
                    v: self.velocity_of(c, 0.0),
                    mass: c.mass,
                }
            })
            .collect()
    }

    fn velocity_of(&self, c: &Column, t: f64) -> V2 {
        if self.gates[c.gate].is_open(t) {
            c.velocity
        } else {
            V2::zeros()
        }
    }

    /// The prescribed velocity of buffer particle `i` over a step that starts at `t`.
    pub fn velocity(&self, i: usize, t: f64) -> V2 {
        self.velocity_of(&self.columns[self.buffer[i].column as usize], t)
    }

    /// The prescribed mass inflow rate of all open gates (kg/s per metre of depth):
    /// ρ₀ (w/n) Σ_k U_k·n̂ over their columns.
    pub fn mass_rate(&self) -> f64 {
        self.columns
            .iter()
            .map(|c| c.mass / self.dx * c.velocity.dot(&self.gates[c.gate].normal()))
            .sum()
    }

    /// Moves the inlet particles over a step of `dt` from time `t`, takes out those that have
    /// crossed their gate (counted as injected) and spawns the new ones behind each column.
    pub fn advance(&mut self, t: f64, dt: f64) -> InletStep {
        let mut out = InletStep::default();
        for (i, b) in self.buffer.iter_mut().enumerate() {
            let c = &self.columns[b.column as usize];
            let gate = &self.gates[c.gate];
            if gate.is_open(t) {
                b.x += c.velocity * dt;
                if gate.past(&b.x) >= 0.0 {
                    out.crossed.push(i);
                    out.crossed_state.push((b.x, c.velocity));
                }
            }
        }
        for (k, c) in self.columns.iter_mut().enumerate() {
            let gate = &self.gates[c.gate];
            if !gate.is_open(t) {
                continue;
            }
            c.newest += c.velocity * dt;
            let step = c.velocity / c.velocity.dot(&gate.normal()) * self.dx;
            while gate.past(&c.newest) >= c.spawn_at + self.dx {
                c.newest -= step;
                out.spawned.push(NewParticle {
                    column: k as u32,
                    x: c.newest,
                    v: c.velocity,
                    mass: c.mass,
                });
            }
        }
        for (k, &i) in out.crossed.iter().enumerate() {
            self.injected += 1;
            self.injected_mass += self.columns[self.buffer[i].column as usize].mass;
            // the simulation swaps the crossing particle to the front of its block: keep the
            // records in the same order
            self.buffer.swap(k, i);
        }
        self.buffer.drain(..out.crossed.len());
        for p in &out.spawned {
            self.buffer.push(BufferParticle {
                column: p.column,
                x: p.x,
            });
        }
        out
    }
}
