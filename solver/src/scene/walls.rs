//! `[[wall]]` tables: their validation and their geometry.

use super::*;

impl WallSpec {
    /// The wall geometry, or the key that is wrong.
    pub fn to_wall(&self, key: &str) -> Result<Wall, SceneError> {
        let numbers = self
            .points
            .iter()
            .flatten()
            .flatten()
            .chain(self.centre.iter().flatten());
        let angles = [self.radius, self.start_deg, self.end_deg];
        if !numbers
            .chain(angles.iter().flatten())
            .all(|v| v.is_finite())
        {
            return err(
                key.to_string(),
                "every coordinate, radius and angle must be finite",
            );
        }
        let shape = match self.shape {
            WallKind::Polyline => self.polyline_shape(key)?,
            WallKind::Circle => {
                let radius = self.radius.ok_or_else(|| need(key, "radius"))?;
                positive(&format!("{key}.radius"), radius)?;
                WallShape::Circle {
                    centre: v2(self.centre.ok_or_else(|| need(key, "centre"))?),
                    radius,
                    fluid: self.round_side(key)?,
                }
            }
            WallKind::Arc => self.arc_shape(key)?,
        };
        if !self.velocity.iter().all(|v| v.is_finite()) {
            return err(format!("{key}.velocity"), "must be finite");
        }
        if self.velocity != [0.0, 0.0] && self.slip != Slip::NoSlip {
            return err(
                format!("{key}.velocity"),
                "a sliding wall drags the fluid through the no-slip condition: give slip = \"no_slip\"",
            );
        }
        Ok(Wall {
            shape,
            slip: self.slip,
            velocity: v2(self.velocity),
        })
    }

    /// A polyline's points and side.
    fn polyline_shape(&self, key: &str) -> Result<WallShape, SceneError> {
        let pts = self.points.as_ref().ok_or_else(|| need(key, "points"))?;
        if pts.len() < 2 {
            return err(
                format!("{key}.points"),
                "a polyline needs at least 2 points",
            );
        }
        if pts.windows(2).any(|w| w[0] == w[1]) {
            return err(format!("{key}.points"), "two consecutive points coincide");
        }
        if !matches!(self.fluid, Side::Left | Side::Right) {
            return err(
                format!("{key}.fluid"),
                "must be \"left\" or \"right\" for polylines",
            );
        }
        Ok(WallShape::Polyline {
            points: pts.iter().map(|p| v2(*p)).collect(),
            fluid: self.fluid,
        })
    }

    /// An arc's centre, radius, angles and side.
    fn arc_shape(&self, key: &str) -> Result<WallShape, SceneError> {
        let radius = self.radius.ok_or_else(|| need(key, "radius"))?;
        positive(&format!("{key}.radius"), radius)?;
        let start = self.start_deg.ok_or_else(|| need(key, "start_deg"))?;
        let end = self.end_deg.ok_or_else(|| need(key, "end_deg"))?;
        if !(end > start && end - start <= 360.0) {
            return err(
                format!("{key}.end_deg"),
                "must exceed start_deg by at most 360",
            );
        }
        Ok(WallShape::Arc {
            centre: v2(self.centre.ok_or_else(|| need(key, "centre"))?),
            radius,
            start: start.to_radians(),
            end: end.to_radians(),
            fluid: self.round_side(key)?,
        })
    }

    /// The side of an arc or a circle the fluid is on: inside or outside.
    fn round_side(&self, key: &str) -> Result<Side, SceneError> {
        if matches!(self.fluid, Side::Inside | Side::Outside) {
            Ok(self.fluid)
        } else {
            err(
                format!("{key}.fluid"),
                "must be \"inside\" or \"outside\" for arcs and circles",
            )
        }
    }
}

/// The error of a key this wall shape requires.
fn need(key: &str, name: &str) -> SceneError {
    SceneError {
        key: format!("{key}.{name}"),
        reason: "required for this wall shape".into(),
    }
}
