//! `run.periodic`: the periodic axes of a scene, their validation and what the build does with
//! them ([`crate::periodic`]).

use super::*;
use crate::periodic::Periodicity;

/// `[run] periodic = { x = [lo, hi], y = [lo, hi] }` (m), either axis or both: positions wrap
/// into [lo, hi) and pairs are taken across the seam.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodicSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[f64; 2]>,
}

impl PeriodicSpec {
    /// The axes as the solver takes them.
    pub fn periodicity(&self) -> Periodicity<2> {
        Periodicity::new([self.x, self.y].map(|a| a.map(|[lo, hi]| (lo, hi))))
    }
}

impl Scene {
    /// The run's periodic axes (none when `run.periodic` is absent).
    pub fn periodicity(&self) -> Periodicity<2> {
        self.run
            .periodic
            .map_or(Periodicity::none(), |p| p.periodicity())
    }

    /// `run.periodic`: each period finite and at least two support radii long (so that a pair
    /// has one image within the support), no inlet whose flow runs along a periodic axis, and
    /// no energy budget with a body force along one (its potential energy would jump at the
    /// seam).
    pub(super) fn validate_periodic(&self) -> Result<(), SceneError> {
        let Some(spec) = self.run.periodic else {
            return Ok(());
        };
        let radius = self.method.kernel.support() * self.method.h_over_dx * self.method.dx;
        for (a, (name, axis)) in [("x", spec.x), ("y", spec.y)].into_iter().enumerate() {
            let Some([lo, hi]) = axis else { continue };
            let key = format!("run.periodic.{name}");
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return err(
                    key,
                    format!("must be [lo, hi] with hi > lo, got [{lo}, {hi}]"),
                );
            }
            if hi - lo < 2.0 * radius {
                return err(
                    key,
                    format!(
                        "the period {:.4e} m is shorter than two support radii ({:.4e} m at dx = \
                         {} m)",
                        hi - lo,
                        2.0 * radius,
                        self.method.dx
                    ),
                );
            }
            if let Some(i) = self.inlets.iter().position(|inl| inl.velocity[a] != 0.0) {
                return err(
                    format!("inlet[{i}].velocity"),
                    format!("has a component along the periodic axis {name}: the inflow would fill the period"),
                );
            }
            if self.run.energy_budget && self.gravity[a] != 0.0 {
                return err(
                    "run.energy_budget",
                    format!(
                        "the body force has a component along the periodic axis {name}, whose \
                         potential energy is not periodic"
                    ),
                );
            }
        }
        if spec.x.is_none() && spec.y.is_none() {
            return err(
                "run.periodic",
                "names no axis: give x = [lo, hi], y = [lo, hi] or both",
            );
        }
        Ok(())
    }

    /// Refuses a fluid particle outside the period (the regions must lie inside it) and drops
    /// the wall nodes outside it: a wall along a periodic axis spans the whole period, and its
    /// nodes beyond the seam would repeat those at the other end.
    pub(super) fn fit_to_period(
        &self,
        fluid: &FluidInit,
        walls: &mut WallParticles,
    ) -> Result<(), SceneError> {
        let periodic = self.periodicity();
        let inside = |p: &V2| {
            (0..2).all(|a| {
                periodic
                    .axis(a)
                    .is_none_or(|(lo, hi)| p[a] >= lo && p[a] < hi)
            })
        };
        if let Some(p) = fluid.positions.iter().find(|p| !inside(p)) {
            return err(
                "run.periodic",
                format!(
                    "the fluid particle at ({:.4}, {:.4}) m lies outside the period: fluid \
                     regions must lie inside it",
                    p.x, p.y
                ),
            );
        }
        walls.retain(inside);
        Ok(())
    }
}
