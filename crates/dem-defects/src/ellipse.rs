//! Elliptical pores (paper eqs 11-12): point membership in the rotated frame, area, extents,
//! containment in a rectangle, and a conservative ellipse-ellipse proximity test certified by
//! separating axes.

use crate::error::{finite, positive, DefectError, Result};
use dem_core::Rect;
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Number of evenly spaced trial axes of the coarse scan in [`Ellipse::overlaps`] and
/// [`Ellipse::separation`].
pub const SEPARATION_DIRECTIONS: usize = 128;

/// Golden-section iterations refining the best coarse axis (the bracket shrinks by
/// `0.618^n`).
const REFINE_ITERATIONS: usize = 60;

/// An ellipse with centre `(x0, y0)`, semi-major axis `a`, semi-minor axis `b` (`a >= b > 0`)
/// and inclination `theta` (rad) of the major axis to the +x axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "EllipseData")]
pub struct Ellipse {
    centre: DVec2,
    a: f64,
    b: f64,
    theta: f64,
}

/// Unvalidated serde form of [`Ellipse`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EllipseData {
    centre: DVec2,
    a: f64,
    b: f64,
    theta: f64,
}

impl TryFrom<EllipseData> for Ellipse {
    type Error = DefectError;
    fn try_from(d: EllipseData) -> Result<Ellipse> {
        Ellipse::new(d.centre, d.a, d.b, d.theta)
    }
}

impl Ellipse {
    /// A validated ellipse: finite centre and `theta`, `a >= b > 0`, both finite.
    pub fn new(centre: DVec2, a: f64, b: f64, theta: f64) -> Result<Ellipse> {
        finite("ellipse.centre.x", centre.x)?;
        finite("ellipse.centre.y", centre.y)?;
        positive("ellipse.b", b)?;
        positive("ellipse.a", a)?;
        if a < b {
            return Err(DefectError::InvalidParameter {
                field: "ellipse.a",
                value: a,
                allowed: ">= ellipse.b (a is the semi-major axis)",
            });
        }
        finite("ellipse.theta", theta)?;
        Ok(Ellipse { centre, a, b, theta })
    }

    /// A circle of radius `r` (`a = b = r`, `theta = 0`).
    pub fn circle(centre: DVec2, r: f64) -> Result<Ellipse> {
        Ellipse::new(centre, r, r, 0.0)
    }

    /// Centre `(x0, y0)` (m).
    pub fn centre(&self) -> DVec2 {
        self.centre
    }

    /// Semi-major axis `a` (m).
    pub fn a(&self) -> f64 {
        self.a
    }

    /// Semi-minor axis `b` (m).
    pub fn b(&self) -> f64 {
        self.b
    }

    /// Inclination `theta` (rad) of the major axis to the +x axis, as given.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// Aspect ratio `Ar = b / a`, in `(0, 1]`.
    pub fn aspect_ratio(&self) -> f64 {
        self.b / self.a
    }

    /// Area `pi a b`.
    pub fn area(&self) -> f64 {
        PI * self.a * self.b
    }

    /// Perimeter by Ramanujan's second approximation (relative error below `4e-5` for any
    /// aspect ratio and below `1e-9` for `Ar >= 0.2`).
    pub fn perimeter(&self) -> f64 {
        let (a, b) = (self.a, self.b);
        let h = ((a - b) / (a + b)).powi(2);
        PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()))
    }

    /// Unit vector of the major axis, `(cos theta, sin theta)`.
    pub fn major_axis(&self) -> DVec2 {
        DVec2::new(self.theta.cos(), self.theta.sin())
    }

    /// Coordinates of `point` in the ellipse's frame: eq 12 applied to `point - centre`,
    /// `x' = cos(theta) x + sin(theta) y`, `y' = -sin(theta) x + cos(theta) y`.
    pub fn to_local(&self, point: DVec2) -> DVec2 {
        let d = point - self.centre;
        let (s, c) = self.theta.sin_cos();
        DVec2::new(c * d.x + s * d.y, -s * d.x + c * d.y)
    }

    /// The left side of eq 11 in the rotated frame, `(x'/a)^2 + (y'/b)^2`: `< 1` inside,
    /// `1` on the boundary, `> 1` outside.
    pub fn level(&self, point: DVec2) -> f64 {
        let l = self.to_local(point);
        (l.x / self.a).powi(2) + (l.y / self.b).powi(2)
    }

    /// True if `point` lies in the closed ellipse (`level <= 1`).
    pub fn contains(&self, point: DVec2) -> bool {
        self.level(point) <= 1.0
    }

    /// The boundary point at parameter `t`: `centre + a cos(t) u + b sin(t) v` with `u` the
    /// major and `v` the minor axis direction.
    pub fn boundary_point(&self, t: f64) -> DVec2 {
        let u = self.major_axis();
        let v = u.perp();
        self.centre + self.a * t.cos() * u + self.b * t.sin() * v
    }

    /// Exact axis-aligned half-extents `(sqrt(a^2 cos^2 + b^2 sin^2), sqrt(a^2 sin^2 + b^2
    /// cos^2))` of the rotated ellipse.
    pub fn half_extents(&self) -> DVec2 {
        let (s, c) = self.theta.sin_cos();
        let (a2, b2) = (self.a * self.a, self.b * self.b);
        DVec2::new((a2 * c * c + b2 * s * s).sqrt(), (a2 * s * s + b2 * c * c).sqrt())
    }

    /// Tight axis-aligned bounding box `(min, max)`.
    pub fn bounding_box(&self) -> (DVec2, DVec2) {
        let h = self.half_extents();
        (self.centre - h, self.centre + h)
    }

    /// True if the whole ellipse lies inside the closed rectangle `rect` (exact, from the
    /// half-extents).
    pub fn inside_rect(&self, rect: &Rect) -> bool {
        let (lo, hi) = self.bounding_box();
        lo.x >= rect.min.x && lo.y >= rect.min.y && hi.x <= rect.max.x && hi.y <= rect.max.y
    }

    /// Support radius `max_{x in E} n.(x - centre) = sqrt(a^2 (n.u)^2 + b^2 (n.v)^2)` along the
    /// unit vector `n`.
    fn support_radius(&self, n: DVec2) -> f64 {
        let u = self.major_axis();
        let (nu, nv) = (n.dot(u), n.perp_dot(u));
        (self.a * self.a * nu * nu + self.b * self.b * nv * nv).sqrt()
    }

    /// The point of the ellipse furthest along the direction `n` (non-zero, any length):
    /// `centre + (a^2 (n.u) u + b^2 (n.v) v) / sqrt(a^2 (n.u)^2 + b^2 (n.v)^2)`.
    pub fn support_point(&self, n: DVec2) -> DVec2 {
        let u = self.major_axis();
        let v = u.perp();
        let (nu, nv) = (n.dot(u), n.dot(v));
        self.centre + (self.a * self.a * nu * u + self.b * self.b * nv * v) / self.support_radius(n)
    }

    /// Gap between the two ellipses' projections on the axis at angle `phi`:
    /// `n.(c2 - c1) - h1(n) - h2(n)`. For every `phi` this is a lower bound of the distance
    /// between the ellipses (the separating-axis inequality).
    fn axis_gap(&self, other: &Ellipse, phi: f64) -> f64 {
        let n = DVec2::new(phi.cos(), phi.sin());
        n.dot(other.centre - self.centre) - self.support_radius(n) - other.support_radius(n)
    }

    /// Largest axis gap found and its axis angle, stopping early once the gap reaches
    /// `stop_at`. A coarse scan of [`SEPARATION_DIRECTIONS`] axes starting at the centre
    /// line, then a golden-section search between the neighbours of the best one.
    fn best_axis_gap(&self, other: &Ellipse, stop_at: f64) -> (f64, f64) {
        let dc = other.centre - self.centre;
        let phi0 = dc.y.atan2(dc.x);
        let step = 2.0 * PI / SEPARATION_DIRECTIONS as f64;
        let (mut best, mut best_phi) = (f64::NEG_INFINITY, phi0);
        for k in 0..SEPARATION_DIRECTIONS {
            let phi = phi0 + step * k as f64;
            let g = self.axis_gap(other, phi);
            if g >= stop_at {
                return (g, phi);
            }
            if g > best {
                best = g;
                best_phi = phi;
            }
        }
        // The gap is quasi-concave on the arc of separating axes (its superlevel sets are
        // arcs), so the maximum lies between the neighbours of the best coarse axis.
        let ratio = 0.5 * (5f64.sqrt() - 1.0);
        let (mut lo, mut hi) = (best_phi - step, best_phi + step);
        let mut x1 = hi - ratio * (hi - lo);
        let mut x2 = lo + ratio * (hi - lo);
        let (mut f1, mut f2) = (self.axis_gap(other, x1), self.axis_gap(other, x2));
        for _ in 0..REFINE_ITERATIONS {
            for (f, x) in [(f1, x1), (f2, x2)] {
                if f > best {
                    best = f;
                    best_phi = x;
                }
            }
            if best >= stop_at {
                return (best, best_phi);
            }
            if f1 < f2 {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + ratio * (hi - lo);
                f2 = self.axis_gap(other, x2);
            } else {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - ratio * (hi - lo);
                f1 = self.axis_gap(other, x1);
            }
        }
        for (f, x) in [(f1, x1), (f2, x2)] {
            if f > best {
                best = f;
                best_phi = x;
            }
        }
        (best, best_phi)
    }

    /// A certified lower bound of the distance between the two ellipses (m): the largest
    /// projection gap over the trial axes. Negative when they overlap; then `-separation` is
    /// at least the penetration depth (the shortest translation that separates them).
    ///
    /// Never above the true distance. For separated pairs it falls short of it by at most
    /// `L pi / SEPARATION_DIRECTIONS` with `L = |c2 - c1| + a1 + a2` (the gap's Lipschitz
    /// constant in the axis angle); in practice by rounding only (tested: the support points
    /// on the best axis are within `1e-9 (1 + gap)` of it, about `1e-12` relative to the pore
    /// size), because the gap is unimodal on the arc of separating axes, where the
    /// golden-section refinement converges to its maximum, the distance. The bound can be
    /// reached only when the gap is below `L pi / SEPARATION_DIRECTIONS` and the separating
    /// arc is narrower than the coarse step.
    pub fn separation(&self, other: &Ellipse) -> f64 {
        self.best_axis_gap(other, f64::INFINITY).0
    }

    /// Conservative proximity test: `true` if the ellipses may be closer than `min_gap`
    /// (intersecting, touching within `min_gap`, or one inside the other).
    ///
    /// A `false` answer is a proof: an axis was found on which the two projections are at
    /// least `min_gap` apart, so the ellipses are at least `min_gap` apart. So the test never
    /// misses an overlap (tolerance zero). It may answer `true` for a pair whose distance is
    /// slightly above `min_gap`: guaranteed at most `L pi / SEPARATION_DIRECTIONS` above
    /// (`L = |c2 - c1| + a1 + a2`, under `0.05 (a1 + a2)` for pores that are not far apart),
    /// in practice only within rounding (see [`Ellipse::separation`]).
    ///
    /// Shortcuts: centres further apart than `a1 + a2 + min_gap` are separated (the centre
    /// line is a separating axis), and closer than `b1 + b2 + min_gap` are too close (the
    /// inscribed circles are). `min_gap` should be finite and `>= 0`; NaN is taken as 0.
    pub fn overlaps(&self, other: &Ellipse, min_gap: f64) -> bool {
        let g = if min_gap.is_nan() { 0.0 } else { min_gap };
        let dist = (other.centre - self.centre).length();
        if dist >= self.a + other.a + g {
            return false;
        }
        if dist < self.b + other.b + g {
            return true;
        }
        self.best_axis_gap(other, g).0 < g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn ellipse() -> impl Strategy<Value = Ellipse> {
        (-2.0..2.0f64, -2.0..2.0f64, 0.05..1.0f64, 0.1..=1.0f64, -PI..PI)
            .prop_map(|(x, y, a, ar, t)| Ellipse::new(DVec2::new(x, y), a, a * ar, t).unwrap())
    }

    /// Brute-force distance between two ellipses (0 when they intersect or nest), from `k`
    /// boundary samples each: never below the true distance, above it by at most
    /// `pi (a1 + a2) / k`.
    fn brute_distance(e1: &Ellipse, e2: &Ellipse, k: usize) -> f64 {
        let p1: Vec<DVec2> = (0..k).map(|i| e1.boundary_point(2.0 * PI * i as f64 / k as f64)).collect();
        let p2: Vec<DVec2> = (0..k).map(|i| e2.boundary_point(2.0 * PI * i as f64 / k as f64)).collect();
        if e2.contains(e1.centre) || e1.contains(e2.centre) {
            return 0.0;
        }
        if p1.iter().any(|&p| e2.contains(p)) || p2.iter().any(|&p| e1.contains(p)) {
            return 0.0;
        }
        let mut d = f64::INFINITY;
        for &x in &p1 {
            for &y in &p2 {
                d = d.min((x - y).length());
            }
        }
        d
    }

    #[test]
    fn validation_names_the_field() {
        let c = DVec2::ZERO;
        let cases = [
            (Ellipse::new(c, 1.0, 0.0, 0.0), "ellipse.b"),
            (Ellipse::new(c, 1.0, -1.0, 0.0), "ellipse.b"),
            (Ellipse::new(c, 0.5, 1.0, 0.0), "ellipse.a"),
            (Ellipse::new(c, f64::INFINITY, 1.0, 0.0), "ellipse.a"),
            (Ellipse::new(c, 1.0, 1.0, f64::NAN), "ellipse.theta"),
            (Ellipse::new(DVec2::new(f64::NAN, 0.0), 1.0, 1.0, 0.0), "ellipse.centre.x"),
        ];
        for (r, name) in cases {
            match r {
                Err(DefectError::InvalidParameter { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: {other:?}"),
            }
        }
        // The serde form is validated too.
        let json = r#"{"centre":[0.0,0.0],"a":0.5,"b":1.0,"theta":0.0}"#;
        assert!(serde_json::from_str::<Ellipse>(json).is_err());
    }

    #[test]
    fn serde_round_trip() {
        let e = Ellipse::new(DVec2::new(1.0, 2.0), 3.0, 1.5, 0.25).unwrap();
        let back: Ellipse = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
        assert_eq!(back, e);
    }

    #[test]
    fn axes_and_rotation_follow_eq_12() {
        let e = Ellipse::new(DVec2::new(1.0, 1.0), 2.0, 1.0, PI / 2.0).unwrap();
        // Major axis along +y after a 90 deg rotation.
        assert!(e.contains(DVec2::new(1.0, 2.9)) && !e.contains(DVec2::new(2.9, 1.0)));
        assert!(e.contains(DVec2::new(1.9, 1.0)));
        let h = e.half_extents();
        assert_relative_eq!(h.x, 1.0, max_relative = 1e-12);
        assert_relative_eq!(h.y, 2.0, max_relative = 1e-12);
        assert_relative_eq!(e.area(), 2.0 * PI, max_relative = 1e-15);
        assert_relative_eq!(
            Ellipse::circle(DVec2::ZERO, 1.0).unwrap().perimeter(),
            2.0 * PI,
            max_relative = 1e-15
        );
        // Perimeter of a 2:1 ellipse: 9.688448220547675 (complete elliptic integral).
        let p = Ellipse::new(DVec2::ZERO, 2.0, 1.0, 0.3).unwrap().perimeter();
        assert_relative_eq!(p, 9.688448220547675, max_relative = 1e-9);
    }

    #[test]
    fn inside_rect_uses_exact_extents() {
        let r = Rect::from_size(10.0, 10.0).unwrap();
        let t = PI / 4.0;
        // At 45 deg the half-extent is sqrt((a^2 + b^2)/2) = sqrt(2.5) = 1.5811.
        let e = Ellipse::new(DVec2::new(1.59, 5.0), 2.0, 1.0, t).unwrap();
        assert!(e.inside_rect(&r));
        let e = Ellipse::new(DVec2::new(1.57, 5.0), 2.0, 1.0, t).unwrap();
        assert!(!e.inside_rect(&r));
    }

    #[test]
    fn overlap_examples() {
        let c1 = Ellipse::circle(DVec2::ZERO, 1.0).unwrap();
        let c2 = Ellipse::circle(DVec2::new(2.5, 0.0), 1.0).unwrap();
        assert!(!c1.overlaps(&c2, 0.0));
        assert!(!c1.overlaps(&c2, 0.49));
        assert!(c1.overlaps(&c2, 0.51));
        assert_relative_eq!(c1.separation(&c2), 0.5, max_relative = 1e-12);
        // Two long ellipses one above the other, parallel: gap 2 - 2 * 0.2 = 1.6 along y.
        let e1 = Ellipse::new(DVec2::ZERO, 3.0, 0.2, 0.0).unwrap();
        let e2 = Ellipse::new(DVec2::new(0.0, 2.0), 3.0, 0.2, 0.0).unwrap();
        assert_relative_eq!(e1.separation(&e2), 1.6, max_relative = 1e-12);
        // Shifted by 0.5 along x: slightly further, below the vertical gap at x = 0.25,
        // 2 - 0.4 sqrt(1 - 0.25^2 / 9).
        let e2 = Ellipse::new(DVec2::new(0.5, 2.0), 3.0, 0.2, 0.0).unwrap();
        let s = e1.separation(&e2);
        assert!(s > 1.6 && s < 2.0 - 0.4 * (1.0f64 - 0.0625 / 9.0).sqrt(), "{s}");
        // Crossed ellipses overlap although neither centre is inside the other.
        let e3 = Ellipse::new(DVec2::new(0.0, 1.0), 3.0, 0.2, PI / 2.0).unwrap();
        assert!(e1.overlaps(&e3, 0.0) && e1.separation(&e3) < 0.0);
        // Nested.
        let small = Ellipse::new(DVec2::new(0.5, 0.0), 0.3, 0.1, 1.0).unwrap();
        assert!(Ellipse::new(DVec2::ZERO, 3.0, 1.0, 0.0).unwrap().overlaps(&small, 0.0));
    }

    proptest! {
        /// For separated pairs the best axis is optimal: the support points of the two
        /// ellipses on it are actual points whose distance matches the certified lower bound,
        /// so `separation` is the exact distance up to rounding.
        #[test]
        fn separation_is_exact_for_separated_pairs(e1 in ellipse(), e2 in ellipse()) {
            let (s, phi) = e1.best_axis_gap(&e2, f64::INFINITY);
            if s > 0.0 {
                let n = DVec2::new(phi.cos(), phi.sin());
                let upper = (e2.support_point(-n) - e1.support_point(n)).length();
                prop_assert!(upper >= s - 1e-12);
                prop_assert!(upper - s <= 1e-9 * (1.0 + s), "lower {} upper {}", s, upper);
            }
        }

        /// Membership agrees with the unrotated eq 11 after rotating the point by -theta with
        /// complex arithmetic (an independent formula).
        #[test]
        fn contains_matches_rotation_by_complex_numbers(e in ellipse(), px in -3.0..3.0f64, py in -3.0..3.0f64) {
            let p = DVec2::new(px, py);
            // (p - c) * exp(-i theta)
            let (dx, dy) = (px - e.centre().x, py - e.centre().y);
            let (re, im) = (e.theta().cos(), -e.theta().sin());
            let (x, y) = (dx * re - dy * im, dx * im + dy * re);
            let level = (x / e.a()).powi(2) + (y / e.b()).powi(2);
            prop_assert!((level - e.level(p)).abs() <= 1e-9 * level.max(1.0));
            if (level - 1.0).abs() > 1e-9 {
                prop_assert_eq!(level < 1.0, e.contains(p));
            }
        }

        /// Boundary points are on the boundary and inside the bounding box, which they touch.
        #[test]
        fn boundary_and_bounding_box(e in ellipse()) {
            let (lo, hi) = e.bounding_box();
            let (mut minx, mut maxx) = (f64::INFINITY, f64::NEG_INFINITY);
            for i in 0..2000 {
                let p = e.boundary_point(2.0 * PI * i as f64 / 2000.0);
                prop_assert!((e.level(p) - 1.0).abs() < 1e-9);
                prop_assert!(p.x >= lo.x - 1e-12 && p.x <= hi.x + 1e-12 && p.y >= lo.y - 1e-12 && p.y <= hi.y + 1e-12);
                minx = minx.min(p.x);
                maxx = maxx.max(p.x);
            }
            // Sampled extremes within the sampling error of the exact extents.
            let tol = e.a() * (PI / 2000.0).powi(2);
            prop_assert!(minx - lo.x <= tol && hi.x - maxx <= tol);
        }

        /// The overlap test never misses: if brute force finds the pair closer than the gap,
        /// the test says overlap; and it is tight: a pair clearly further apart is separated.
        #[test]
        fn overlap_is_conservative_and_tight(e1 in ellipse(), e2 in ellipse(), gap in 0.0..0.5f64) {
            let k = 600;
            let d = brute_distance(&e1, &e2, k);
            let sampling = PI * (e1.a() + e2.a()) / k as f64;
            let o12 = e1.overlaps(&e2, gap);
            prop_assert_eq!(o12, e2.overlaps(&e1, gap), "asymmetric");
            if d < gap || d == 0.0 {
                prop_assert!(o12, "missed: brute distance {} < gap {}", d, gap);
            }
            if d - sampling > gap + 1e-9 {
                prop_assert!(!o12, "false overlap: distance >= {} > gap {}", d - sampling, gap);
            }
            // The certified separation never exceeds the true distance, and is close to it.
            let s = e1.separation(&e2);
            prop_assert!(s <= d + 1e-12, "separation {} above brute distance {}", s, d);
            if d > 0.0 {
                prop_assert!(s >= d - sampling - 1e-9, "separation {} far below distance {}", s, d);
            } else {
                prop_assert!(s <= 1e-12);
            }
        }
    }
}
