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
}
