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
}
