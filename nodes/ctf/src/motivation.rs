//! The motivation layer's CTF drive (paper Sec. V).

use eslas_motivation::{DriveConfig, MotivationConfig};

/// The drive's name.
pub const DRIVE: &str = "capture_flag";

/// The properties the drive (and the strategy's state) read.
pub const PROPERTIES: [&str; 6] = [
    "goal.angle",
    "goal.distance",
    "puck0.angle",
    "puck0.distance",
    "puck0.goal_distance",
    "robot.deliveries",
];

/// The CTF drive's excitation (Sec. V, our reading: docs/ARCHITECTURE.md, Deviations 6), as
/// d(mu)/dt in 1/s:
/// * -100 on a delivery (the `robot.deliveries` counter went up): a lump sum of +100;
/// * else, while the puck is in front of the robot (|alpha_q| < 20 deg), the rate of
///   change of the puck's distance to the goal, m/s (pushing it toward the goal is a
///   positive reward rate); a change faster than 3 m/s is a respawn (teleport), not a
///   push, and counts 0;
/// * else +0.01: a reward rate of -0.01 per second.
pub const EXCITATION: &str = "if(robot.deliveries.delta > 0, -100, \
if(math::abs(puck0.angle) < 20 * deg, \
if(math::abs(puck0.goal_distance.rate) < 3, puck0.goal_distance.rate, 0), \
0.01))";

/// The paper's CTF configuration (Sec. V): one rate drive, [`DRIVE`], threshold 0,
/// initially 0, moved by [`EXCITATION`].
pub fn config() -> MotivationConfig {
    MotivationConfig {
        properties: PROPERTIES.iter().map(|s| s.to_string()).collect(),
        drives: vec![DriveConfig::rate(DRIVE, EXCITATION, 0.0, 0.0)],
    }
}
