//! `[[inlet]]`: a gate through which fluid enters ([`crate::inlet`]).
//!
//! ```toml
//! [[inlet]]
//! from = [-0.005, -0.0497]   # m, one end of the gate segment
//! to = [0.005, -0.0497]      # m, the other
//! velocity = [0.0, 18.0]     # m/s, the (mean) inflow velocity, across the gate
//! profile = "uniform"        # or "parabolic"; default uniform
//! start_time = 0.0           # s, default 0
//! end_time = 0.01            # s, default: never shut
//! ```

use super::{err, exact, v2, SceneError, V2};
use crate::inlet::{Gate, Profile};
use crate::walls::Wall;
use serde::{Deserialize, Serialize};

/// An `[[inlet]]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InletSpec {
    /// One end of the gate segment (m).
    #[serde(deserialize_with = "exact::pair")]
    pub from: [f64; 2],
    /// The other end (m).
    #[serde(deserialize_with = "exact::pair")]
    pub to: [f64; 2],
    /// The inflow velocity (m/s), the mean over the gate for a parabolic profile; it must cross
    /// the gate.
    #[serde(deserialize_with = "exact::pair")]
    pub velocity: [f64; 2],
    #[serde(default)]
    pub profile: Profile,
    /// The gate opens at this time (s).
    #[serde(default)]
    pub start_time: f64,
    /// The gate shuts at this time (s); open to the end of the run when absent.
    #[serde(default)]
    pub end_time: Option<f64>,
}

impl InletSpec {
    /// A gate from `from` to `to` with a uniform inflow `velocity`, open from t = 0 on.
    pub fn new(from: [f64; 2], to: [f64; 2], velocity: [f64; 2]) -> Self {
        Self {
            from,
            to,
            velocity,
            profile: Profile::Uniform,
            start_time: 0.0,
            end_time: None,
        }
    }

    /// The gate, or the key that is wrong; `dx` is the particle spacing (m).
    pub fn to_gate(&self, key: &str, dx: f64) -> Result<Gate, SceneError> {
        if !self.from.iter().chain(&self.to).all(|v| v.is_finite()) {
            return err(format!("{key}.from"), "the gate's ends must be finite");
        }
        if !self.velocity.iter().all(|v| v.is_finite()) {
            return err(format!("{key}.velocity"), "must be finite");
        }
        let gate = Gate {
            a: v2(self.from),
            b: v2(self.to),
            velocity: v2(self.velocity),
            profile: self.profile,
            start: self.start_time,
            end: self.end_time.unwrap_or(f64::INFINITY),
        };
        let width = gate.width();
        if width == 0.0 {
            return err(format!("{key}.to"), "the gate has zero width (to = from)");
        }
        if width < dx {
            return err(
                format!("{key}.to"),
                format!("the gate is {width:e} m wide, narrower than one particle (dx = {dx} m)"),
            );
        }
        if width / dx > super::MAX_SITES {
            return err(
                format!("{key}.to"),
                format!(
                    "the gate is {width:e} m wide, {:.3e} particles across at dx = {dx} m \
                     (coordinates in metres?)",
                    width / dx
                ),
            );
        }
        let un = gate.velocity.dot(&gate.normal());
        if un.is_nan() || un <= 1e-12 * gate.velocity.norm() {
            return err(
                format!("{key}.velocity"),
                "must cross the gate (it is zero or along the gate segment)",
            );
        }
        if !(self.start_time.is_finite() && self.start_time >= 0.0) {
            return err(format!("{key}.start_time"), "must be ≥ 0");
        }
        if let Some(end) = self.end_time {
            if !(end.is_finite() && end > self.start_time) {
                return err(
                    format!("{key}.end_time"),
                    "must be finite and after start_time",
                );
            }
        }
        Ok(gate)
    }
}

/// Refuses a gate whose downstream side lies behind a wall (within `band` m of its line):
/// fluid would enter behind that wall.
pub fn check_gate_against_walls(
    key: &str,
    gate: &Gate,
    walls: &[Wall],
    dx: f64,
    band: f64,
) -> Result<(), SceneError> {
    let n = gate.columns(dx);
    let (t, normal) = (gate.tangent(), gate.normal());
    for k in 0..n {
        let p: V2 = gate.a + t * ((k as f64 + 0.5) * gate.width() / n as f64) + normal * (0.5 * dx);
        for (w, wall) in walls.iter().enumerate() {
            let (d, _) = wall.shape.signed_distance(&p);
            if d < 0.0 && d > -band {
                return err(
                    key.to_string(),
                    format!(
                        "the gate lies behind wall[{w}]: the fluid would enter at ({:.4}, {:.4}) \
                         m, on the wall's far side",
                        p.x, p.y
                    ),
                );
            }
        }
    }
    Ok(())
}
