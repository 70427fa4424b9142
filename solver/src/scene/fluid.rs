//! `[[fluid]]` regions: their validation and their lattices.

use super::*;

impl FluidRegion {
    pub(super) fn contains(&self, p: &V2) -> bool {
        match self.shape {
            RegionShape::Rectangle => {
                let (lo, hi) = (self.min.unwrap(), self.max.unwrap());
                p.x > lo[0] && p.x < hi[0] && p.y > lo[1] && p.y < hi[1]
            }
            RegionShape::Circle => (p - v2(self.centre.unwrap())).norm() < self.radius.unwrap(),
            RegionShape::Ellipse => {
                let r = p - v2(self.centre.unwrap());
                let a = self.semi_axes.unwrap();
                (r.x / a[0]).powi(2) + (r.y / a[1]).powi(2) < 1.0
            }
            RegionShape::Polygon => {
                // even-odd rule
                let pts = self.points.as_ref().unwrap();
                let mut inside = false;
                let mut j = pts.len() - 1;
                for i in 0..pts.len() {
                    let (a, b) = (pts[i], pts[j]);
                    if (a[1] > p.y) != (b[1] > p.y)
                        && p.x < (b[0] - a[0]) * (p.y - a[1]) / (b[1] - a[1]) + a[0]
                    {
                        inside = !inside;
                    }
                    j = i;
                }
                inside
            }
        }
    }

    pub(super) fn bounding_box(&self) -> (V2, V2) {
        match self.shape {
            RegionShape::Rectangle => (v2(self.min.unwrap()), v2(self.max.unwrap())),
            RegionShape::Circle => {
                let c = v2(self.centre.unwrap());
                let r = self.radius.unwrap();
                (c.add_scalar(-r), c.add_scalar(r))
            }
            RegionShape::Ellipse => {
                let c = v2(self.centre.unwrap());
                let a = v2(self.semi_axes.unwrap());
                (c - a, c + a)
            }
            RegionShape::Polygon => {
                let pts = self.points.as_ref().unwrap();
                pts.iter().fold((v2(pts[0]), v2(pts[0])), |(lo, hi), p| {
                    (lo.inf(&v2(*p)), hi.sup(&v2(*p)))
                })
            }
        }
    }

    pub(super) fn validate(&self, key: &str) -> Result<(), SceneError> {
        self.validate_keys(key)?;
        self.validate_finite(key)?;
        self.validate_values(key)
    }

    /// The shape's own keys are given, and no other shape's.
    fn validate_keys(&self, key: &str) -> Result<(), SceneError> {
        let need = |present: bool, name: &str| {
            if present {
                Ok(())
            } else {
                err(
                    format!("{key}.{name}"),
                    format!("required for shape = \"{}\"", shape_name(self.shape)),
                )
            }
        };
        let forbid = |present: bool, name: &str| {
            if present {
                err(
                    format!("{key}.{name}"),
                    format!("not used by shape = \"{}\"", shape_name(self.shape)),
                )
            } else {
                Ok(())
            }
        };
        let s = self.shape;
        let uses = |name: &str| match s {
            RegionShape::Rectangle => name == "min" || name == "max",
            RegionShape::Circle => name == "centre" || name == "radius",
            RegionShape::Ellipse => name == "centre" || name == "semi_axes",
            RegionShape::Polygon => name == "points",
        };
        for (name, present) in [
            ("min", self.min.is_some()),
            ("max", self.max.is_some()),
            ("centre", self.centre.is_some()),
            ("radius", self.radius.is_some()),
            ("semi_axes", self.semi_axes.is_some()),
            ("points", self.points.is_some()),
        ] {
            if uses(name) {
                need(present, name)?;
            } else {
                forbid(present, name)?;
            }
        }
        Ok(())
    }

    /// Every number given is finite.
    fn validate_finite(&self, key: &str) -> Result<(), SceneError> {
        let finite = |name: &str, values: &[f64]| {
            if values.iter().all(|v| v.is_finite()) {
                Ok(())
            } else {
                err(format!("{key}.{name}"), "must be finite numbers")
            }
        };
        finite("velocity", &self.velocity)?;
        finite("velocity_gradient", self.velocity_gradient.as_flattened())?;
        for (name, v) in [
            ("min", self.min),
            ("max", self.max),
            ("centre", self.centre),
        ] {
            if let Some(v) = v {
                finite(name, &v)?;
            }
        }
        if let Some(p) = &self.points {
            finite("points", p.as_flattened())?;
        }
        if let Some(z) = self.surface_level {
            finite("surface_level", &[z])?;
        }
        for (m, mode) in self.modes.iter().enumerate() {
            let numbers = [mode.wavevector, mode.velocity, [mode.phase, mode.pressure]];
            finite(&format!("modes[{m}]"), numbers.as_flattened())?;
        }
        Ok(())
    }

    /// The jitter, the sizes, the box and the polygon are valid.
    fn validate_values(&self, key: &str) -> Result<(), SceneError> {
        if !(0.0..0.5).contains(&self.jitter) {
            return err(
                format!("{key}.jitter"),
                format!(
                    "must lie in [0, 0.5) (a fraction of dx), got {}",
                    self.jitter
                ),
            );
        }
        if let Some(r) = self.radius {
            positive(&format!("{key}.radius"), r)?;
        }
        if let Some(a) = self.semi_axes {
            positive(&format!("{key}.semi_axes"), a[0].min(a[1]))?;
        }
        if let (Some(lo), Some(hi)) = (self.min, self.max) {
            if !(lo[0] < hi[0] && lo[1] < hi[1]) {
                return err(format!("{key}.max"), "must exceed min in both coordinates");
            }
        }
        if let Some(p) = &self.points {
            if p.len() < 3 {
                return err(format!("{key}.points"), "a polygon needs at least 3 points");
            }
            if let Some((a, b)) = self_intersection(p) {
                return err(
                    format!("{key}.points"),
                    format!(
                        "the polygon intersects itself (edges {a} and {b}); give its outline in \
                         order, without crossings"
                    ),
                );
            }
        }
        Ok(())
    }
}

/// The first pair of edges (by index; edge k runs from point k to point k + 1, the last back to
/// the first) of a closed polygon that touch or cross without being neighbours, if any; also
/// a zero-length edge (repeated point) meets its neighbours.
pub(super) fn self_intersection(points: &[[f64; 2]]) -> Option<(usize, usize)> {
    let n = points.len();
    let p = |i: usize| V2::new(points[i % n][0], points[i % n][1]);
    let cross = |o: V2, a: V2, b: V2| (a - o).perp(&(b - o));
    let on_segment = |a: V2, b: V2, q: V2| {
        q.x >= a.x.min(b.x) && q.x <= a.x.max(b.x) && q.y >= a.y.min(b.y) && q.y <= a.y.max(b.y)
    };
    let meet = |a: V2, b: V2, c: V2, d: V2| {
        let (d1, d2) = (cross(c, d, a), cross(c, d, b));
        let (d3, d4) = (cross(a, b, c), cross(a, b, d));
        if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
            && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
        {
            return true;
        }
        (d1 == 0.0 && on_segment(c, d, a))
            || (d2 == 0.0 && on_segment(c, d, b))
            || (d3 == 0.0 && on_segment(a, b, c))
            || (d4 == 0.0 && on_segment(a, b, d))
    };
    for i in 0..n {
        if p(i) == p(i + 1) {
            return Some((i, (i + 1) % n));
        }
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue; // the first and last edges share the first point
            }
            if meet(p(i), p(i + 1), p(j), p(j + 1)) {
                return Some((i, j));
            }
        }
    }
    None
}

fn shape_name(s: RegionShape) -> &'static str {
    match s {
        RegionShape::Rectangle => "rectangle",
        RegionShape::Circle => "circle",
        RegionShape::Ellipse => "ellipse",
        RegionShape::Polygon => "polygon",
    }
}
