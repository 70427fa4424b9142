//! `[[wall]]` tables: their validation and their geometry.

use super::*;

impl WallSpec {
    /// The wall geometry, or the key that is wrong.
    pub fn to_wall(&self, key: &str) -> Result<Wall, SceneError> {
        let need = |name: &str| SceneError {
            key: format!("{key}.{name}"),
            reason: "required for this wall shape".into(),
        };
        let round = |side: Side, ok: bool| {
            if ok {
                Ok(side)
            } else {
                err(
                    format!("{key}.fluid"),
                    "must be \"inside\" or \"outside\" for arcs and circles",
                )
            }
        };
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
            WallKind::Polyline => {
                let pts = self.points.as_ref().ok_or_else(|| need("points"))?;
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
                WallShape::Polyline {
                    points: pts.iter().map(|p| v2(*p)).collect(),
                    fluid: self.fluid,
                }
            }
            WallKind::Circle => {
                let radius = self.radius.ok_or_else(|| need("radius"))?;
                positive(&format!("{key}.radius"), radius)?;
                WallShape::Circle {
                    centre: v2(self.centre.ok_or_else(|| need("centre"))?),
                    radius,
                    fluid: round(
                        self.fluid,
                        matches!(self.fluid, Side::Inside | Side::Outside),
                    )?,
                }
            }
            WallKind::Arc => {
                let radius = self.radius.ok_or_else(|| need("radius"))?;
                positive(&format!("{key}.radius"), radius)?;
                let start = self.start_deg.ok_or_else(|| need("start_deg"))?;
                let end = self.end_deg.ok_or_else(|| need("end_deg"))?;
                if !(end > start && end - start <= 360.0) {
                    return err(
                        format!("{key}.end_deg"),
                        "must exceed start_deg by at most 360",
                    );
                }
                WallShape::Arc {
                    centre: v2(self.centre.ok_or_else(|| need("centre"))?),
                    radius,
                    start: start.to_radians(),
                    end: end.to_radians(),
                    fluid: round(
                        self.fluid,
                        matches!(self.fluid, Side::Inside | Side::Outside),
                    )?,
                }
            }
        };
        Ok(Wall {
            shape,
            slip: self.slip,
        })
    }
}
