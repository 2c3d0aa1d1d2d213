//! Small 2-D geometry helpers in f64, using `libm` so that results do not depend on the
//! platform's maths library.

use serde::{Deserialize, Serialize};

/// pi.
pub const PI: f64 = std::f64::consts::PI;

/// Wraps an angle to (-pi, pi] (REP 103 angles).
pub fn wrap_angle(a_rad: f64) -> f64 {
    if !a_rad.is_finite() {
        return a_rad;
    }
    let mut a = libm::remainder(a_rad, 2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    }
    if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// A planar pose: position and yaw (CCW from the world x axis).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose2D {
    /// x, metres.
    pub x_m: f64,
    /// y, metres.
    pub y_m: f64,
    /// Yaw, radians in (-pi, pi].
    pub yaw_rad: f64,
}

impl Pose2D {
    /// A pose.
    pub fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self { x_m, y_m, yaw_rad }
    }

    /// Distance from this pose's position to the point (x, y), metres.
    pub fn distance_to(&self, x_m: f64, y_m: f64) -> f64 {
        libm::hypot(x_m - self.x_m, y_m - self.y_m)
    }

    /// Bearing of the point (x, y) relative to this pose's heading, radians in (-pi, pi],
    /// counter-clockwise positive (REP 103): 0 straight ahead, +pi/2 to the left.
    pub fn bearing_to(&self, x_m: f64, y_m: f64) -> f64 {
        wrap_angle(libm::atan2(y_m - self.y_m, x_m - self.x_m) - self.yaw_rad)
    }
}

/// The angle at a puck `q` between the direction to the robot `r` and the direction away
/// from the goal `g` (the push line behind the puck), radians in (-pi, pi], counter-clockwise
/// positive: `wrap(atan2(r - q) - atan2(q - g))`. 0 when the robot stands behind the puck on
/// the goal-puck line (a forward push from there moves the puck toward the goal), +-pi when
/// the robot is between puck and goal. The points may be in any frame (the angle is a
/// difference of directions, so it does not depend on the frame's rotation); a coincident
/// pair gives the direction atan2(0, 0) = 0.
pub fn behind_angle(r: (f64, f64), q: (f64, f64), g: (f64, f64)) -> f64 {
    let to_robot = libm::atan2(r.1 - q.1, r.0 - q.0);
    let away_from_goal = libm::atan2(q.1 - g.1, q.0 - g.0);
    wrap_angle(to_robot - away_from_goal)
}

/// The approach point of a puck `q` for a goal `g`: the point `standoff_m` behind the puck
/// on the goal-puck line, `q + standoff_m * (q - g) / |q - g|` (where a robot facing the puck
/// pushes it toward the goal). Any frame; a puck at the goal centre gives the puck itself.
pub fn approach_point(q: (f64, f64), g: (f64, f64), standoff_m: f64) -> (f64, f64) {
    let (dx, dy) = (q.0 - g.0, q.1 - g.1);
    let n = libm::hypot(dx, dy);
    if n > 0.0 {
        (q.0 + standoff_m * dx / n, q.1 + standoff_m * dy / n)
    } else {
        q
    }
}

/// The way a robot at `r` takes to push a puck `q` toward a goal `g`, as one perceived
/// object (`puck<i>_approach`): where to aim now and how long the way still is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApproachPath {
    /// The point to drive at now (same frame as the inputs).
    pub aim: (f64, f64),
    /// Length of the way from the robot to the contact point, metres.
    pub length_m: f64,
}

/// Geometry of [`approach_path`], metres and radians.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApproachGeometry {
    /// Radius of the circle round the puck centre the way keeps to (the approach point
    /// lies on it, behind the puck on the goal-puck line), m.
    pub standoff_m: f64,
    /// Distance of the contact point (the way's end) behind the puck centre, m.
    pub contact_m: f64,
    /// Half-angle of the cone behind the contact point from which the robot drives
    /// straight at it (a push within this angle of the goal direction), rad.
    pub funnel_rad: f64,
    /// How far ahead round the circle the aim point leads a robot on it, rad.
    pub lead_rad: f64,
    /// Half-width of the funnel near C (where the cone is narrower), m.
    pub funnel_half_width_m: f64,
    /// In the funnel: how far ahead of the robot's foot on the push line the aim is, m.
    pub aim_ahead_m: f64,
}

/// The approach way of a puck `q` for a goal `g`, seen by a robot at `r` (any frame).
///
/// With e the unit vector from the goal through the puck, the way ends at the contact
/// point C = q + `contact_m` e, where a robot facing the goal pushes the puck toward it:
/// - from inside the funnel behind C (the cone of half-angle `funnel_rad`, widened to
///   `funnel_half_width_m` either side of the push line), straight to C, aiming at the
///   point of the push line `aim_ahead_m` ahead of the robot's foot on it (pure
///   pursuit: the robot closes in on the line, and at C a small `angle` means facing the
///   push direction, so the way continues as a push);
/// - else round the circle of radius `standoff_m` about the puck (never through it):
///   straight to the approach point B = q + `standoff_m` e if it is in sight past the
///   circle, else along the tangent to the circle, then the arc to B, then B to C.
///
/// `length_m` is that way's length, `aim` the point to drive at now: past the puck, B, or a
/// point on the circle `lead_rad` (or the tangent's angle, if larger) ahead of the robot.
/// Driving at `aim` shortens `length_m` at the robot's speed, as for a fixed point, so
/// skills learned on points (decrease angle, decrease distance) carry over, and
/// `length_m` below a reach threshold means "behind the puck, facing the goal". Hand
/// written: it is the perception side of the oracle's approach (eslas_ctf `push.rs`),
/// a few lines of plane geometry no crate provides. A puck at the goal centre gives the
/// puck itself as aim.
pub fn approach_path(
    r: (f64, f64),
    q: (f64, f64),
    g: (f64, f64),
    geo: &ApproachGeometry,
) -> ApproachPath {
    let (dx, dy) = (q.0 - g.0, q.1 - g.1);
    let n = libm::hypot(dx, dy);
    let dist = |a: (f64, f64), b: (f64, f64)| libm::hypot(a.0 - b.0, a.1 - b.1);
    if n == 0.0 {
        return ApproachPath {
            aim: q,
            length_m: dist(r, q),
        };
    }
    let e = (dx / n, dy / n);
    let at = |k: f64| (q.0 + k * e.0, q.1 + k * e.1);
    let (c, b) = (at(geo.contact_m), at(geo.standoff_m));
    let tail_m = (geo.standoff_m - geo.contact_m).max(0.0);
    // in the funnel: behind C and within funnel_rad of the push line seen from C
    let (sx, sy) = (r.0 - c.0, r.1 - c.1);
    let along = sx * e.0 + sy * e.1;
    let lateral = (sx * e.1 - sy * e.0).abs();
    if along > 0.0 && lateral <= (along * libm::tan(geo.funnel_rad)).max(geo.funnel_half_width_m) {
        return ApproachPath {
            aim: at(geo.contact_m + along - geo.aim_ahead_m),
            length_m: dist(r, c),
        };
    }
    let rho = dist(r, q);
    let phi = behind_angle(r, q, g);
    let radius = geo.standoff_m;
    let on_circle = |angle: f64| {
        let dir = libm::atan2(e.1, e.0) + angle;
        (q.0 + radius * libm::cos(dir), q.1 + radius * libm::sin(dir))
    };
    // tangent angle at the puck between the robot and its tangent point (0 on or inside)
    let theta_t = if rho > radius {
        libm::acos(radius / rho)
    } else {
        0.0
    };
    if rho > radius && phi.abs() <= theta_t {
        return ApproachPath {
            aim: b,
            length_m: dist(r, b) + tail_m,
        };
    }
    let straight_m = if rho > radius {
        libm::sqrt(rho * rho - radius * radius)
    } else {
        radius - rho
    };
    let arc_m = radius * (phi.abs() - theta_t).max(0.0);
    let lead = theta_t.max(geo.lead_rad).min(phi.abs());
    ApproachPath {
        aim: on_circle(phi - phi.signum() * lead),
        length_m: straight_m + arc_m + tail_m,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5 + 4.0 * PI) - 0.5).abs() < 1e-12);
        assert!((wrap_angle(-0.5 - 2.0 * PI) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn bearing_is_ccw_positive() {
        let p = Pose2D::new(0.0, 0.0, 0.0);
        assert!((p.bearing_to(0.0, 1.0) - PI / 2.0).abs() < 1e-12);
        assert!((p.bearing_to(0.0, -1.0) + PI / 2.0).abs() < 1e-12);
        let q = Pose2D::new(1.0, 1.0, PI / 2.0);
        assert!(q.bearing_to(1.0, 3.0).abs() < 1e-12);
        assert!((q.bearing_to(0.0, 1.0) - PI / 2.0).abs() < 1e-12);
        assert!((q.distance_to(4.0, 5.0) - 5.0).abs() < 1e-12);
    }
    #[test]
    fn behind_angle_geometry() {
        let g = (1.5, 1.5);
        let q = (0.0, 0.0);
        // robot on the far side of the puck from the goal: 0
        assert!(behind_angle((-1.0, -1.0), q, g).abs() < 1e-12);
        assert!(
            behind_angle((-0.3, -0.3), q, g).abs() < 1e-12,
            "any distance"
        );
        // robot between puck and goal: pi
        assert!((behind_angle((1.0, 1.0), q, g) - PI).abs() < 1e-12);
        // a quarter turn counter-clockwise around the puck from the push line: +pi/2
        assert!((behind_angle((1.0, -1.0), q, g) - PI / 2.0).abs() < 1e-12);
        assert!((behind_angle((-1.0, 1.0), q, g) + PI / 2.0).abs() < 1e-12);
        // frame independent: rotate and shift every point
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let tf = |p: (f64, f64)| (c * p.0 - s * p.1 + 2.0, s * p.0 + c * p.1 - 1.0);
        for r in [(-1.0, -0.2), (0.4, 2.0), (3.0, -2.5)] {
            let a = behind_angle(r, q, g);
            let b = behind_angle(tf(r), tf(q), tf(g));
            assert!(wrap_angle(a - b).abs() < 1e-12);
            assert!(a > -PI && a <= PI);
        }
        // degenerate points stay finite
        assert!(behind_angle(q, q, g).is_finite());
        assert!(behind_angle((1.0, 0.0), g, g).is_finite());
    }
    #[test]
    fn approach_point_is_behind_the_puck() {
        let b = approach_point((0.0, 0.0), (3.0, 4.0), 0.5);
        assert!((b.0 + 0.3).abs() < 1e-12 && (b.1 + 0.4).abs() < 1e-12);
        // seen from the approach point, puck and goal are in one direction
        assert!(behind_angle(b, (0.0, 0.0), (3.0, 4.0)).abs() < 1e-12);
        assert_eq!(approach_point((1.0, 1.0), (1.0, 1.0), 0.5), (1.0, 1.0));
    }

    #[test]
    fn approach_path_goes_round_the_puck_to_the_contact_point() {
        let geo = ApproachGeometry {
            standoff_m: 0.7,
            contact_m: 0.3,
            funnel_rad: 20f64.to_radians(),
            lead_rad: 30f64.to_radians(),
            funnel_half_width_m: 0.15,
            aim_ahead_m: 0.5,
        };
        let g = (3.0, 0.0);
        let q = (0.0, 0.0);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        // straight behind the puck: straight at the contact point
        let p = approach_path((-2.0, 0.1), q, g, &geo);
        assert!(close(p.aim.0, -1.5) && close(p.aim.1, 0.0));
        assert!(close(p.length_m, 1.7f64.hypot(0.1)));
        // behind but off the funnel, B in sight: to B, then B to C
        let p = approach_path((-2.0, 1.0), q, g, &geo);
        assert!(close(p.aim.0, -0.7) && close(p.aim.1, 0.0));
        assert!(close(p.length_m, 1.3f64.hypot(1.0) + 0.4));
        // on the goal side: tangent, arc, then B to C; the aim is on the robot's side
        let p = approach_path((2.0, 0.01), q, g, &geo);
        let theta_t = (0.7f64 / 2.0f64.hypot(0.01)).acos();
        let phi = behind_angle((2.0, 0.01), q, g).abs();
        let want = (4.0001f64 - 0.49).sqrt() + 0.7 * (phi - theta_t) + 0.4;
        assert!(close(p.length_m, want), "{} {want}", p.length_m);
        assert!(p.aim.1 > 0.0 && close(p.aim.0.hypot(p.aim.1), 0.7));
        assert!(approach_path((2.0, -0.01), q, g, &geo).aim.1 < 0.0);
        // driving at the aim shortens the way and never crosses the puck: follow it
        for start in [(2.0, 0.01), (0.0, -1.5), (0.2, 0.4), (1.0, 2.0)] {
            let mut r = start;
            let mut last = f64::INFINITY;
            for _ in 0..400 {
                let p = approach_path(r, q, g, &geo);
                assert!(
                    p.length_m <= last + 0.03,
                    "from {start:?} at {r:?}: {} > {last}",
                    p.length_m
                );
                last = p.length_m;
                if p.length_m < 0.1 {
                    break;
                }
                let (ax, ay) = (p.aim.0 - r.0, p.aim.1 - r.1);
                let step = 0.02f64.min(ax.hypot(ay));
                let n = ax.hypot(ay);
                r = (r.0 + step * ax / n, r.1 + step * ay / n);
                let rho = r.0.hypot(r.1);
                assert!(rho > 0.29, "from {start:?}: {r:?} inside the puck");
                if rho < 0.5 && start.0.hypot(start.1) > 0.7 {
                    assert!(
                        r.0 < 0.0,
                        "from {start:?}: close to the puck only behind it: {r:?}"
                    );
                }
            }
            assert!(last < 0.1, "from {start:?}: ended {last} m short");
        }
        // frame independent
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let tf = |p: (f64, f64)| (c * p.0 - s * p.1 + 2.0, s * p.0 + c * p.1 - 1.0);
        for r in [(-1.0, -0.2), (0.4, 2.0), (3.0, -2.5), (0.3, 0.3)] {
            let a = approach_path(r, q, g, &geo);
            let b = approach_path(tf(r), tf(q), tf(g), &geo);
            let ta = tf(a.aim);
            assert!((ta.0 - b.aim.0).abs() < 1e-9 && (ta.1 - b.aim.1).abs() < 1e-9);
            assert!((a.length_m - b.length_m).abs() < 1e-9);
        }
        let p = approach_path((1.0, 1.0), g, g, &geo);
        assert_eq!(p.aim, g);
    }
}
