//! Capture-The-Flag simulator on rapier2d (paper Sec. V), and the bridge to other ROS 2
//! robots.
//!
//! The library core has no DDS, no wall clock and no threads, and is deterministic for a
//! seed:
//!
//! ```
//! use eslas_sim::{chase_effort, World, WorldConfig};
//! let mut world = World::new(WorldConfig::default()).unwrap();
//! for _ in 0..100 {
//!     let perception = world.perception();            // tick k, Input Abstractor tuples
//!     assert!(perception.get("puck0", "distance").is_some());
//!     let effort = chase_effort(&world.ground_truth()); // any driver; the CTF oracle is eslas_ctf's
//!     let _events = world.step(&effort);              // -> tick k + 1
//! }
//! ```
//!
//! - [`config`]: [`WorldConfig`], every world parameter (defaults = the CTF world), and
//!   [`SimNodeConfig`], the node's own settings, both read by `eslas_runtime::config`.
//! - [`world`]: [`World`] (step, perception, episodes, ground truth), [`WorldError`].
//! - [`render`]: PNG pictures of episodes.
//! - [`ros_out`]: the node's ROS 2 messages (clock, odom, tf, ground truth) and command watchdog.
//! - [`bridge`]: Odometry + object poses -> Perception, MotorEffort -> Twist, for other robots.
//! - [`geom`]: angle wrapping and [`Pose2D`].

#![warn(missing_docs)]

pub mod bridge;
pub mod config;
pub mod geom;
#[cfg(feature = "node")]
pub mod node_main;
pub mod render;
pub mod ros_out;
pub mod world;

use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::MotorEffort;

pub use config::{SimNodeConfig, WorldConfig};
pub use geom::{approach_path, wrap_angle, ApproachGeometry, ApproachPath, Pose2D};
pub use world::{
    approach_id, approach_tuples, effort_to_speeds, puck_id, Goal, GroundTruth, StepReport, World,
    WorldError,
};

/// A minimal deterministic driver for the world's own tests, examples and benchmarks: it
/// turns toward the first puck and drives into it (so that the puck is pushed and
/// contacts are solved), wherever that sends the puck. No puck: it stands still. The
/// Capture-The-Flag push controller (the oracle) is `eslas_ctf::oracle`.
pub fn chase_effort(gt: &GroundTruth) -> MotorEffort {
    let effort = match gt.pucks.first() {
        Some(p) => {
            let e = gt.robot.bearing_to(p.x_m, p.y_m);
            vec![
                60.0 * libm::cos(e).max(0.0),
                (150.0 * e).clamp(-100.0, 100.0),
            ]
        }
        None => vec![0.0, 0.0],
    };
    MotorEffort {
        stamp: Time::from_secs_f64(gt.time_s),
        tick: gt.tick,
        effort,
    }
}

/// FNV-1a hash over the bits of every robot and puck pose, perception value and episode
/// event of `ticks` steps driven by `drive` (an effort per tick from ground truth, e.g.
/// [`chase_effort`]), for determinism checks across processes.
pub fn trajectory_hash(
    world: &mut World,
    mut drive: impl FnMut(&GroundTruth) -> MotorEffort,
    ticks: u64,
) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    for _ in 0..ticks {
        for t in world.perception().tuples {
            eat(t.value.to_bits());
        }
        let gt = world.ground_truth();
        for p in std::iter::once(gt.robot).chain(gt.pucks.iter().copied()) {
            eat(p.x_m.to_bits());
            eat(p.y_m.to_bits());
            eat(p.yaw_rad.to_bits());
        }
        let effort = drive(&gt);
        for ev in world.step(&effort) {
            eat(ev.tick);
            eat(ev.outcome as u64);
        }
    }
    eat(world.deliveries() as u64);
    h
}
