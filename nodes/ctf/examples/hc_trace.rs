//! Traces `push_puck_to_goal` (the handcrafted controller alone, no AmafCore) in the CTF
//! simulator core from a placed puck and robot: every 5 ticks the phase, outcome and the
//! ground-truth poses. For diagnosing the wall and corner cases of handcrafted_eval.
//!
//! `cargo run --release -p eslas_ctf --example hc_trace -- PUCK_X PUCK_Y ROBOT_X ROBOT_Y ROBOT_YAW [TICKS]`

use eslas_ctf::handcrafted::HandcraftedConfig;
use eslas_ctf::push::{Outcome, Polar, PushController};
use eslas_msgs::MotorEffort;
use eslas_sim::geom::Pose2D;
use eslas_sim::{World, WorldConfig};

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|s| s.parse().ok())
        .collect();
    if a.len() < 5 {
        eprintln!("usage: hc_trace PUCK_X PUCK_Y ROBOT_X ROBOT_Y ROBOT_YAW [TICKS]");
        return;
    }
    let ticks = a.get(5).map_or(1500, |t| *t as u64);
    // the plain arena (no puck fence): the wall and corner cases
    let mut world = World::new(WorldConfig {
        puck_fence_inset_m: None,
        ..WorldConfig::default()
    })
    .expect("world");
    world
        .set_puck_pose(
            0,
            Pose2D {
                x_m: a[0],
                y_m: a[1],
                yaw_rad: 0.0,
            },
        )
        .expect("puck");
    world
        .set_robot_pose(Pose2D {
            x_m: a[2],
            y_m: a[3],
            yaw_rad: a[4],
        })
        .expect("robot");
    let mut c = PushController::new(HandcraftedConfig::default());
    for k in 0..ticks {
        let p = world.perception();
        let polar = |o: &str| Polar {
            angle_rad: p.get(o, "angle").unwrap_or(f64::NAN),
            distance_m: p.get(o, "distance").unwrap_or(f64::NAN),
        };
        let o = c.push(polar("puck0"), polar("goal"), None);
        if k % 5 == 0 || o.outcome != Outcome::Running {
            let gt = world.ground_truth();
            println!(
                "{k:5} {:?} {:?} eff ({:5.0} {:5.0}) robot ({:.2}, {:.2}, {:.2}) puck ({:.2}, {:.2}) pg {:.2}",
                c.phase(), o.outcome, o.effort[0], o.effort[1], gt.robot.x_m, gt.robot.y_m,
                gt.robot.yaw_rad, gt.pucks[0].x_m, gt.pucks[0].y_m, o.error_m
            );
        }
        if o.outcome != Outcome::Running {
            c.reset();
        }
        let ev = world.step(&MotorEffort {
            effort: o.effort.to_vec(),
            ..Default::default()
        });
        if !ev.is_empty() {
            println!("{k:5} event {:?}", ev[0].outcome);
            break;
        }
    }
}
