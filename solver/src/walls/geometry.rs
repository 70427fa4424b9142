//! Wall shapes in 2D: polylines, circular arcs and full circles, with the signed distance that
//! tells the fluid side from the wall side, and sampling at a spacing.

use crate::math::Vector;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// Which side of a wall the fluid is on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Polylines: left of the direction of travel from the first point to the last.
    Left,
    /// Polylines: right of the direction of travel.
    Right,
    /// Arcs and circles: the fluid is inside (a cavity).
    Inside,
    /// Arcs and circles: the fluid is outside (a core).
    Outside,
}

/// The geometry of one wall.
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape {
    /// Straight segments through `points` (at least two).
    Polyline { points: Vec<Vector<2>>, fluid: Side },
    /// The arc of radius `radius` about `centre` from `start` to `end` (radians, counter-
    /// clockwise, end > start).
    Arc {
        centre: Vector<2>,
        radius: f64,
        start: f64,
        end: f64,
        fluid: Side,
    },
    /// A full circle.
    Circle {
        centre: Vector<2>,
        radius: f64,
        fluid: Side,
    },
}

fn left_normal(d: &Vector<2>) -> Vector<2> {
    Vector::<2>::new(-d.y, d.x)
}

impl WallShape {
    /// Signed distance of `q` from the wall (m): positive on the fluid side. Also returns the
    /// unit normal at the nearest wall point, pointing into the fluid. At a polyline vertex the
    /// normal is the mean of the two adjacent segment normals (the pseudo-normal).
    pub fn signed_distance(&self, q: &Vector<2>) -> (f64, Vector<2>) {
        let (d, n, _) = self.nearest(q);
        (d, n)
    }

    /// [`WallShape::signed_distance`] with the nearest wall point itself (m).
    pub fn nearest(&self, q: &Vector<2>) -> (f64, Vector<2>, Vector<2>) {
        match self {
            WallShape::Polyline { points, fluid } => {
                let sign = if *fluid == Side::Right { -1.0 } else { 1.0 };
                let normal =
                    |s: usize| left_normal(&(points[s + 1] - points[s]).normalize()) * sign;
                let mut best = (f64::INFINITY, Vector::<2>::zeros(), points[0]);
                for s in 0..points.len() - 1 {
                    let (a, b) = (points[s], points[s + 1]);
                    let ab = b - a;
                    let t = ((q - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    let near = a + ab * t;
                    let dist = (q - near).norm();
                    if dist < best.0.abs() - 1e-14 * dist.max(1.0) {
                        // at a vertex use the pseudo-normal of the segments that meet there
                        let n = if t == 0.0 && s > 0 {
                            (normal(s - 1) + normal(s)).normalize()
                        } else if t == 1.0 && s + 2 < points.len() {
                            (normal(s) + normal(s + 1)).normalize()
                        } else {
                            normal(s)
                        };
                        let side = if (q - near).dot(&n) >= 0.0 { 1.0 } else { -1.0 };
                        best = (side * dist, n, near);
                    }
                }
                best
            }
            WallShape::Circle {
                centre,
                radius,
                fluid,
            } => {
                let (d, n) = circle_distance(q, centre, *radius, *fluid);
                (d, n, q - n * d)
            }
            WallShape::Arc {
                centre,
                radius,
                start,
                end,
                fluid,
            } => {
                let r = q - centre;
                let mut ang = r.y.atan2(r.x);
                while ang < *start {
                    ang += TAU;
                }
                if ang <= *end {
                    let (d, n) = circle_distance(q, centre, *radius, *fluid);
                    (d, n, q - n * d)
                } else {
                    // beyond an end: the nearer end point, with the radial normal there
                    let ends = [*start, *end].map(|a| {
                        let p = centre + Vector::<2>::new(a.cos(), a.sin()) * *radius;
                        let (_, n) = circle_distance(&p, centre, *radius, *fluid);
                        (p, n)
                    });
                    let (p, n) = if (q - ends[0].0).norm() <= (q - ends[1].0).norm() {
                        ends[0]
                    } else {
                        ends[1]
                    };
                    let dist = (q - p).norm();
                    let side = if (q - p).dot(&n) >= 0.0 { 1.0 } else { -1.0 };
                    (side * dist, n, p)
                }
            }
        }
    }

    /// Axis-aligned bounding box of the wall line.
    pub fn bounding_box(&self) -> (Vector<2>, Vector<2>) {
        match self {
            WallShape::Polyline { points, .. } => points
                .iter()
                .fold((points[0], points[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p))),
            WallShape::Circle { centre, radius, .. } | WallShape::Arc { centre, radius, .. } => {
                (centre.add_scalar(-radius), centre.add_scalar(*radius))
            }
        }
    }

    /// Points along the wall line at spacing ≈ `dx` (segment midpoints of an even subdivision),
    /// each with its fluid-side unit normal and the length it represents (m).
    pub fn sample(&self, dx: f64) -> Vec<(Vector<2>, Vector<2>, f64)> {
        let mut out = Vec::new();
        match self {
            WallShape::Polyline { points, fluid } => {
                let sign = if *fluid == Side::Right { -1.0 } else { 1.0 };
                for s in 0..points.len() - 1 {
                    let (a, b) = (points[s], points[s + 1]);
                    let len = (b - a).norm();
                    let n = (len / dx).round().max(1.0) as usize;
                    let normal = left_normal(&((b - a) / len)) * sign;
                    for i in 0..n {
                        let t = (i as f64 + 0.5) / n as f64;
                        out.push((a + (b - a) * t, normal, len / n as f64));
                    }
                }
            }
            WallShape::Circle {
                centre,
                radius,
                fluid,
            } => out.extend(arc_points(centre, *radius, 0.0, TAU, *fluid, dx)),
            WallShape::Arc {
                centre,
                radius,
                start,
                end,
                fluid,
            } => out.extend(arc_points(centre, *radius, *start, *end, *fluid, dx)),
        }
        out
    }
}

impl WallShape {
    /// The signed curvature of the wall line (1/m): 1/R where the centre of curvature is on the
    /// fluid's side (a cavity, concave as the fluid sees it), −1/R where it is behind the wall
    /// (a core), 0 along a polyline's segments (a polyline's vertices are left out).
    pub fn curvature(&self) -> f64 {
        match self {
            WallShape::Polyline { .. } => 0.0,
            WallShape::Circle { radius, fluid, .. } | WallShape::Arc { radius, fluid, .. } => {
                match fluid {
                    Side::Inside | Side::Right => 1.0 / radius,
                    Side::Outside | Side::Left => -1.0 / radius,
                }
            }
        }
    }

    /// Dummy particles that follow a curved wall: rings at (k + ½)dx behind the arc or circle,
    /// k = 0, 1, … while within `thickness`, each at spacing ≈ dx along its own radius, with
    /// the wall's normal (into the fluid). None for polylines, whose dummies are lattice sites
    /// (their walls in the studies lie on lattice lines, where the two agree). A lattice
    /// staircase behind a curved wall would leave the wall line up to dx/2 in front of the
    /// first layer in places, and the fluid would touch the line there.
    /// Each comes with its normal and its depth behind the wall line.
    pub fn dummy_rings(&self, dx: f64, thickness: f64) -> Option<Vec<(Vector<2>, Vector<2>, f64)>> {
        let (centre, radius, start, end, fluid) = match self {
            WallShape::Polyline { .. } => return None,
            WallShape::Circle {
                centre,
                radius,
                fluid,
            } => (centre, *radius, 0.0, TAU, *fluid),
            WallShape::Arc {
                centre,
                radius,
                start,
                end,
                fluid,
            } => (centre, *radius, *start, *end, *fluid),
        };
        let behind = match fluid {
            Side::Outside | Side::Left => -1.0,
            Side::Inside | Side::Right => 1.0,
        };
        let mut out = Vec::new();
        let mut k = 0;
        while (k as f64 + 0.5) * dx < thickness {
            let r = radius + behind * (k as f64 + 0.5) * dx;
            if r <= 0.0 {
                break;
            }
            let depth = (k as f64 + 0.5) * dx;
            out.extend(
                arc_points(centre, r, start, end, fluid, dx)
                    .into_iter()
                    .map(|(p, n, _)| (p, n, depth)),
            );
            k += 1;
        }
        Some(out)
    }
}

fn circle_distance(
    q: &Vector<2>,
    centre: &Vector<2>,
    radius: f64,
    fluid: Side,
) -> (f64, Vector<2>) {
    let r = q - centre;
    let dist = r.norm();
    let radial = if dist > 0.0 {
        r / dist
    } else {
        Vector::<2>::new(1.0, 0.0)
    };
    match fluid {
        Side::Outside | Side::Left => (dist - radius, radial),
        Side::Inside | Side::Right => (radius - dist, -radial),
    }
}

fn arc_points(
    centre: &Vector<2>,
    radius: f64,
    start: f64,
    end: f64,
    fluid: Side,
    dx: f64,
) -> Vec<(Vector<2>, Vector<2>, f64)> {
    let len = radius * (end - start);
    let n = (len / dx).round().max(1.0) as usize;
    (0..n)
        .map(|i| {
            let a = start + (end - start) * (i as f64 + 0.5) / n as f64;
            let p = centre + Vector::<2>::new(a.cos(), a.sin()) * radius;
            let (_, normal) = circle_distance(&p, centre, radius, fluid);
            (p, normal, len / n as f64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tank() -> WallShape {
        WallShape::Polyline {
            points: vec![
                Vector::<2>::new(0.0, 1.0),
                Vector::<2>::new(0.0, 0.0),
                Vector::<2>::new(2.0, 0.0),
                Vector::<2>::new(2.0, 1.0),
            ],
            fluid: Side::Left,
        }
    }

    #[test]
    fn tank_sides() {
        let t = tank();
        assert!((t.signed_distance(&Vector::<2>::new(0.5, 0.25)).0 - 0.25).abs() < 1e-15);
        assert!(t.signed_distance(&Vector::<2>::new(-0.1, 0.5)).0 < 0.0);
        assert!(t.signed_distance(&Vector::<2>::new(1.0, -0.1)).0 < 0.0);
        // behind the corner
        let (d, n) = t.signed_distance(&Vector::<2>::new(-0.05, -0.05));
        assert!(d < 0.0 && (n - Vector::<2>::new(1.0, 1.0).normalize()).norm() < 1e-12);
    }

    #[test]
    fn circle_inside_and_outside() {
        let c = Vector::<2>::new(1.0, 1.0);
        let cavity = WallShape::Circle {
            centre: c,
            radius: 1.0,
            fluid: Side::Inside,
        };
        let core = WallShape::Circle {
            centre: c,
            radius: 0.2,
            fluid: Side::Outside,
        };
        let q = Vector::<2>::new(1.5, 1.0);
        assert!((cavity.signed_distance(&q).0 - 0.5).abs() < 1e-15);
        assert!((core.signed_distance(&q).0 - 0.3).abs() < 1e-15);
        let total: f64 = cavity.sample(0.01).iter().map(|s| s.2).sum();
        assert!((total - TAU).abs() < 1e-12);
    }

    /// The nearest wall point lies on the line at the signed distance along the normal inside
    /// a segment or a circle, and is the end point beyond an open end.
    #[test]
    fn nearest_points() {
        let t = tank();
        let (d, n, p) = t.nearest(&Vector::<2>::new(0.5, 0.25));
        assert!((p - Vector::<2>::new(0.5, 0.0)).norm() < 1e-15 && (d - 0.25).abs() < 1e-15);
        assert_eq!(n, Vector::<2>::new(0.0, 1.0));
        let (_, _, p) = t.nearest(&Vector::<2>::new(-0.1, 1.2));
        assert_eq!(p, Vector::<2>::new(0.0, 1.0));
        let core = WallShape::Circle {
            centre: Vector::<2>::new(1.0, 1.0),
            radius: 0.2,
            fluid: Side::Outside,
        };
        let (d, _, p) = core.nearest(&Vector::<2>::new(1.5, 1.0));
        assert!((p - Vector::<2>::new(1.2, 1.0)).norm() < 1e-15 && (d - 0.3).abs() < 1e-15);
    }

    #[test]
    fn arc_ends() {
        let arc = WallShape::Arc {
            centre: Vector::<2>::zeros(),
            radius: 1.0,
            start: 0.0,
            end: std::f64::consts::PI,
            fluid: Side::Inside,
        };
        assert!((arc.signed_distance(&Vector::<2>::new(0.0, 0.5)).0 - 0.5).abs() < 1e-15);
        // below the arc's chord, nearest to an end point
        let (d, _) = arc.signed_distance(&Vector::<2>::new(1.0, -0.5));
        assert!((d.abs() - 0.5).abs() < 1e-12);
    }
}
