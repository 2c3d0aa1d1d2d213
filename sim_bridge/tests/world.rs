//! Integration tests of the CTF world core: kinematic limits, pushing, episodes,
//! perception, bad input, determinism (also across processes; driven by `chase_effort`).
//! The oracle's tests are eslas_ctf's (nodes/ctf/tests/oracle.rs).

use eslas_msgs::{EpisodeEvent, MotorEffort};
use eslas_sim::{
    chase_effort, trajectory_hash, wrap_angle, Pose2D, World, WorldConfig, WorldError,
};
use std::f64::consts::PI;

fn effort(t: f64, r: f64) -> MotorEffort {
    MotorEffort {
        effort: vec![t, r],
        ..Default::default()
    }
}

/// A big empty world (robot in the centre, puck and goal far away) for free driving.
fn free_world() -> World {
    let config = WorldConfig {
        arena_width_m: 40.0,
        arena_height_m: 40.0,
        goal_x_m: 15.0,
        goal_y_m: 15.0,
        robot_start_x_m: 0.0,
        robot_start_y_m: 0.0,
        ..WorldConfig::default()
    };
    let mut w = World::new(config).unwrap();
    w.set_puck_pose(0, Pose2D::new(-15.0, -15.0, 0.0)).unwrap();
    w
}

#[test]
fn kinematic_limits_hold() {
    let mut w = free_world();
    let c = w.config().clone();
    let (vmax, wmax) = (c.max_speed_mps, c.max_turn_rate_radps);
    let (dv, dw) = (c.max_accel_mps2 * c.dt_s, c.max_turn_accel_radps2 * c.dt_s);
    // Full forward, full reverse, full turns both ways, and a pseudo-random sequence.
    let mut plan: Vec<(f64, f64)> = Vec::new();
    plan.extend(std::iter::repeat_n((100.0, 0.0), 30));
    plan.extend(std::iter::repeat_n((-100.0, 0.0), 30));
    plan.extend(std::iter::repeat_n((0.0, 100.0), 30));
    plan.extend(std::iter::repeat_n((0.0, -100.0), 30));
    plan.extend(std::iter::repeat_n((100.0, 100.0), 30));
    let mut x: u64 = 12345;
    for _ in 0..200 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let a = ((x >> 33) % 201) as f64 - 100.0;
        let b = ((x >> 13) % 201) as f64 - 100.0;
        plan.push((a, b));
    }
    let (mut pv, mut pw) = (0.0, 0.0);
    let (mut max_v, mut max_w) = (0.0f64, 0.0f64);
    for (i, &(a, b)) in plan.iter().enumerate() {
        let report = w.step_with_status(&effort(a, b));
        assert!(report.input_error.is_none());
        let gt = w.ground_truth();
        let (v, om) = w.robot_velocity();
        // Commanded speeds obey the bounds exactly, measured ones up to f32 rounding.
        assert!(gt.commanded_speed_mps.abs() <= vmax + 1e-12, "tick {i}");
        assert!(
            gt.commanded_turn_rate_radps.abs() <= wmax + 1e-12,
            "tick {i}"
        );
        assert!(v.abs() <= vmax + 1e-4, "tick {i}: speed {v}");
        assert!(om.abs() <= wmax + 1e-4, "tick {i}: turn rate {om}");
        assert!(
            (v - pv).abs() <= dv + 1e-3,
            "tick {i}: accel {} > {}",
            (v - pv) / c.dt_s,
            c.max_accel_mps2
        );
        assert!(
            (om - pw).abs() <= dw + 1e-3,
            "tick {i}: turn accel {}",
            (om - pw) / c.dt_s
        );
        max_v = max_v.max(v.abs());
        max_w = max_w.max(om.abs());
        (pv, pw) = (v, om);
    }
    // The maxima are reached.
    assert!(max_v > vmax - 1e-3, "{max_v}");
    assert!(max_w > wmax - 1e-3, "{max_w}");
}

#[test]
fn acceleration_takes_the_expected_time() {
    let mut w = free_world();
    // 0 -> 0.5 m/s at 0.5 m/s^2 takes 1 s = 10 ticks.
    for _ in 0..9 {
        w.step(&effort(100.0, 0.0));
    }
    assert!(w.ground_truth().commanded_speed_mps < 0.5 - 1e-9);
    w.step(&effort(100.0, 0.0));
    assert!((w.ground_truth().commanded_speed_mps - 0.5).abs() < 1e-9);
    // Straight line: the robot moved along +x only (yaw 0).
    let p = w.robot_pose();
    assert!(
        p.x_m > 0.2 && p.y_m.abs() < 1e-4 && p.yaw_rad.abs() < 1e-5,
        "{p:?}"
    );
}

#[test]
fn twist_is_clamped_and_bad_twist_brakes() {
    let mut w = free_world();
    for _ in 0..30 {
        w.step_twist(5.0, -10.0);
    }
    let gt = w.ground_truth();
    assert!((gt.commanded_speed_mps - 0.5).abs() < 1e-9);
    assert!((gt.commanded_turn_rate_radps + PI / 2.0).abs() < 1e-9);
    let r = w.step_twist_with_status(f64::NAN, 0.0);
    assert!(matches!(
        r.input_error,
        Some(WorldError::TwistNotFinite { .. })
    ));
    assert!(w.ground_truth().commanded_speed_mps < 0.5);
}

#[test]
fn bad_efforts_are_reported_and_the_robot_stops() {
    let mut w = free_world();
    for _ in 0..20 {
        w.step(&effort(100.0, 50.0));
    }
    let cases: Vec<(Vec<f64>, &str)> = vec![
        (vec![f64::NAN, 0.0], "not finite"),
        (vec![0.0, f64::INFINITY], "not finite"),
        (vec![100.0], "1 elements"),
        (vec![1.0, 2.0, 3.0], "3 elements"),
        (vec![150.0, 0.0], "outside"),
        (vec![0.0, -100.5], "outside"),
    ];
    for (e, msg) in cases {
        let r = w.step_with_status(&MotorEffort {
            effort: e.clone(),
            ..Default::default()
        });
        let err = r.input_error.unwrap_or_else(|| panic!("{e:?} accepted"));
        assert!(err.to_string().contains(msg), "{e:?}: {err}");
        assert_eq!(
            w.last_input_error().map(|e| e.to_string()),
            Some(err.to_string())
        );
    }
    // Six rejected steps braked from 0.5 m/s by 6 * 0.05 m/s.
    assert!((w.ground_truth().commanded_speed_mps - 0.2).abs() < 1e-9);
    for _ in 0..10 {
        w.step(&effort(f64::NAN, 0.0));
    }
    let gt = w.ground_truth();
    assert_eq!(gt.commanded_speed_mps, 0.0);
    assert_eq!(gt.commanded_turn_rate_radps, 0.0);
    // A good effort clears the error; +-100 (with rounding) is accepted.
    let r = w.step_with_status(&effort(100.000_000_000_1, -100.0));
    assert!(r.input_error.is_none());
    assert!(w.last_input_error().is_none());
}

#[test]
fn pushed_puck_moves_and_comes_to_rest() {
    let mut w = World::new(WorldConfig {
        noise_angle_rad: 0.0,
        ..WorldConfig::default()
    })
    .unwrap();
    w.set_robot_pose(Pose2D::new(-2.0, -1.0, 0.0)).unwrap();
    w.set_puck_pose(0, Pose2D::new(-1.4, -1.0, 0.0)).unwrap();
    let start = w.puck_poses()[0];
    for _ in 0..40 {
        assert!(w.step(&effort(100.0, 0.0)).is_empty());
    }
    let pushed = w.puck_poses()[0];
    assert!(
        pushed.x_m - start.x_m > 1.0,
        "puck moved only {:?} -> {:?}",
        start,
        pushed
    );
    assert!((pushed.y_m - start.y_m).abs() < 0.3, "{pushed:?}");
    // Back off and wait: damping stops the puck.
    for _ in 0..10 {
        w.step(&effort(-100.0, 0.0));
    }
    for _ in 0..60 {
        w.step(&effort(0.0, 0.0));
    }
    let (vx, vy) = w.puck_velocities()[0];
    assert!(libm::hypot(vx, vy) < 1e-3, "puck still moving: {vx}, {vy}");
    let rest = w.puck_poses()[0];
    for _ in 0..20 {
        w.step(&effort(0.0, 0.0));
    }
    let later = w.puck_poses()[0];
    assert!(later.distance_to(rest.x_m, rest.y_m) < 1e-3);
    assert!(
        rest.x_m > pushed.x_m - 1e-3,
        "the puck slid on after the push"
    );
}

#[test]
fn walls_stop_robot_and_pucks() {
    let mut w = World::new(WorldConfig {
        puck_fence_inset_m: None,
        ..WorldConfig::default()
    })
    .unwrap();
    let half = w.config().arena_width_m / 2.0;
    w.set_robot_pose(Pose2D::new(1.0, -2.0, 0.0)).unwrap();
    w.set_puck_pose(0, Pose2D::new(1.6, -2.0, 0.0)).unwrap();
    for _ in 0..200 {
        w.step(&effort(100.0, 0.0));
    }
    let r = w.robot_pose();
    let p = w.puck_poses()[0];
    assert!(
        p.x_m + w.config().puck_radius_m <= half + 0.02,
        "puck through the wall: {p:?}"
    );
    assert!(r.x_m < p.x_m, "robot passed the puck: {r:?} {p:?}");
    assert!(
        w.robot_velocity().0.abs() < 0.05,
        "robot not stalled: {:?}",
        w.robot_velocity()
    );
}

/// The puck fence stops a pushed puck `puck_fence_inset_m` inside the wall; the robot
/// drives on over it to the wall, and gets behind a puck resting at the fence.
#[test]
fn the_fence_stops_pucks_not_the_robot() {
    let mut w = World::new(WorldConfig {
        puck_fence_inset_m: Some(0.75),
        ..WorldConfig::default()
    })
    .unwrap();
    let c = w.config().clone();
    let half = c.arena_width_m / 2.0;
    let fence = half - c.puck_fence_inset_m.unwrap();
    // push the puck right, into the fence
    w.set_robot_pose(Pose2D::new(1.0, -1.0, 0.0)).unwrap();
    w.set_puck_pose(0, Pose2D::new(1.5, -1.0, 0.0)).unwrap();
    for _ in 0..100 {
        w.step(&effort(100.0, 0.0));
    }
    let p = w.puck_poses()[0];
    assert!(
        (p.x_m + c.puck_radius_m - fence).abs() < 0.03,
        "puck not at the fence ({fence} m): {p:?}"
    );
    // without a puck in the way the robot crosses the fence and is stopped by the wall
    w.set_robot_pose(Pose2D::new(1.0, 0.5, 0.0)).unwrap();
    for _ in 0..100 {
        w.step(&effort(100.0, 0.0));
    }
    let r = w.robot_pose();
    assert!(
        r.x_m + c.robot_length_m / 2.0 > half - 0.03 && r.x_m < half,
        "robot not at the wall ({half} m): {r:?}"
    );
    // from between fence and wall the robot pushes the resting puck back into the field
    w.set_robot_pose(Pose2D::new(half - 0.25, p.y_m, PI))
        .unwrap();
    for _ in 0..30 {
        w.step(&effort(100.0, 0.0));
    }
    let q = w.puck_poses()[0];
    assert!(
        q.x_m < p.x_m - 0.5,
        "puck not pushed off the fence: {p:?} -> {q:?}"
    );
}

#[test]
fn a_puck_fence_must_leave_room() {
    let bad = WorldConfig {
        spawn_wall_margin_m: 0.5,
        puck_fence_inset_m: Some(0.75),
        ..WorldConfig::default()
    };
    let err = World::new(bad).unwrap_err().to_string();
    assert!(
        err.contains("spawn_wall_margin_m") && err.contains("fence"),
        "{err}"
    );
    let bad = WorldConfig {
        puck_fence_inset_m: Some(1.2),
        spawn_wall_margin_m: 1.35,
        ..WorldConfig::default()
    };
    let err = World::new(bad).unwrap_err().to_string();
    assert!(err.contains("puck_fence_inset_m"), "{err}");
    let bad = WorldConfig {
        puck_fence_inset_m: Some(f64::NAN),
        ..WorldConfig::default()
    };
    assert!(World::new(bad).is_err());
}

#[test]
fn delivery_event_and_respawn() {
    let config = WorldConfig::default();
    let mut w = World::new(config.clone()).unwrap();
    let (gx, gy) = (config.goal_x_m, config.goal_y_m);
    // Puck just below the goal, robot behind it facing +y.
    w.set_puck_pose(0, Pose2D::new(gx, gy - 0.7, 0.0)).unwrap();
    w.set_robot_pose(Pose2D::new(gx, gy - 0.7 - 0.4, PI / 2.0))
        .unwrap();
    let mut delivered = None;
    for _ in 0..100 {
        let events = w.step(&effort(100.0, 0.0));
        if let Some(ev) = events.into_iter().next() {
            delivered = Some(ev);
            break;
        }
    }
    let ev = delivered.expect("no delivery");
    assert_eq!(ev.outcome, EpisodeEvent::DELIVERED);
    assert_eq!(ev.object_id, "puck0");
    assert_eq!(ev.episode, 0);
    assert_eq!(ev.tick, w.tick());
    assert_eq!(ev.stamp, w.stamp());
    assert!((ev.duration_s - w.tick() as f64 * config.dt_s).abs() < 1e-9);
    assert_eq!(w.episode(), 1);
    assert_eq!(w.deliveries(), 1);
    // Respawned at a free place; the robot stayed.
    let p = w.puck_poses()[0];
    let r = w.robot_pose();
    assert!(
        p.distance_to(gx, gy) >= config.spawn_goal_clearance_m,
        "{p:?}"
    );
    assert!(
        p.distance_to(r.x_m, r.y_m) >= config.spawn_robot_clearance_m,
        "{p:?} {r:?}"
    );
    let lim = config.arena_width_m / 2.0 - config.spawn_wall_margin_m + 1e-6;
    assert!(p.x_m.abs() <= lim && p.y_m.abs() <= lim, "{p:?}");
    assert!(r.distance_to(gx, gy) < 1.0, "robot moved away: {r:?}");
    let per = w.perception();
    assert_eq!(per.get("robot", "deliveries"), Some(1.0));
    assert_eq!(per.get("robot", "time_since_delivery_s"), Some(0.0));
    assert_eq!(per.get("robot", "episode_time_s"), Some(0.0));
}

#[test]
fn timeout_event_and_respawn() {
    let config = WorldConfig {
        episode_timeout_s: 5.0,
        ..WorldConfig::default()
    };
    let mut w = World::new(config).unwrap();
    let mut events = Vec::new();
    let mut positions = vec![w.puck_poses()[0]];
    for _ in 0..100 {
        let evs = w.step(&effort(0.0, 0.0));
        if !evs.is_empty() {
            positions.push(w.puck_poses()[0]);
        }
        events.extend(evs);
    }
    assert_eq!(events.len(), 2);
    for (i, ev) in events.iter().enumerate() {
        assert_eq!(ev.outcome, EpisodeEvent::TIMEOUT);
        assert_eq!(ev.episode, i as u32);
        assert_eq!(ev.tick, 50 * (i as u64 + 1));
        assert!((ev.duration_s - 5.0).abs() < 1e-9);
        assert_ne!(positions[i], positions[i + 1], "puck did not respawn");
    }
    assert_eq!(w.deliveries(), 0);
    assert_eq!(w.episode(), 2);
}

#[test]
fn reset_returns_robot_to_start_and_keeps_time() {
    let mut w = World::new(WorldConfig::default()).unwrap();
    for _ in 0..30 {
        w.step(&effort(100.0, 30.0));
    }
    let tick = w.tick();
    let ev = w.reset();
    assert_eq!(ev.outcome, EpisodeEvent::RESET);
    assert_eq!(ev.tick, tick);
    assert!((ev.duration_s - 3.0).abs() < 1e-9);
    assert_eq!(w.tick(), tick);
    assert_eq!(w.episode(), 1);
    let c = w.config().clone();
    let r = w.robot_pose();
    assert!((r.x_m - c.robot_start_x_m).abs() < 1e-6 && (r.y_m - c.robot_start_y_m).abs() < 1e-6);
    assert_eq!(w.ground_truth().commanded_speed_mps, 0.0);
}

#[test]
fn perception_matches_ground_truth_without_noise() {
    let config = WorldConfig {
        noise_angle_rad: 0.0,
        noise_distance_m: 0.0,
        ..WorldConfig::default()
    };
    let mut w = World::new(config).unwrap();
    w.set_robot_pose(Pose2D::new(0.0, 0.0, PI / 2.0)).unwrap();
    w.set_puck_pose(0, Pose2D::new(-1.0, 0.0, 0.0)).unwrap();
    let p = w.perception();
    assert_eq!(p.tick, 0);
    assert!(
        (p.stamp.as_secs_f64() - 1.0).abs() < 1e-9,
        "sim time starts at start_time_s"
    );
    let near = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-6;
    // Goal at (1.5, 1.5): 45 deg right of a robot facing +y.
    assert!(near(p.get("goal", "angle"), -PI / 4.0));
    assert!(near(p.get("goal", "distance"), 1.5 * 2f64.sqrt()));
    // Puck at (-1, 0): 90 deg to the left (CCW positive).
    assert!(near(p.get("puck0", "angle"), PI / 2.0));
    assert!(near(p.get("puck0", "distance"), 1.0));
    assert!(near(p.get("puck0", "goal_distance"), libm::hypot(2.5, 1.5)));
    // The robot at (0, 0) is off the goal-puck line: the direction away from the goal
    // at the puck is atan2(-1.5, -2.5), the direction to the robot 0 (+x).
    assert!(near(
        p.get("puck0", "behind_angle"),
        wrap_angle(0.0 - libm::atan2(-1.5, -2.5))
    ));
    for prop in [
        "speed",
        "turn_rate",
        "deliveries",
        "time_since_delivery_s",
        "episode_time_s",
    ] {
        assert!(p.get("robot", prop).is_some(), "{prop}");
    }
    assert_eq!(p.tuples.len(), 2 + 4 + 2 + 5);
    w.step(&effort(0.0, 0.0));
    let p1 = w.perception();
    assert_eq!(p1.tick, 1);
    assert!((p1.stamp.as_secs_f64() - 1.1).abs() < 1e-9);
    // Puck behind the robot: angle near +-pi stays in (-pi, pi].
    w.set_puck_pose(0, Pose2D::new(0.0, -1.0, 0.0)).unwrap();
    let a = w.perception().get("puck0", "angle").unwrap();
    assert!(a > -PI && a <= PI && (a.abs() - PI).abs() < 1e-6, "{a}");
    // Robot behind the puck on the goal-puck line: behind_angle 0; between them: pi.
    w.set_robot_pose(Pose2D::new(-1.0, -1.0, 1.0)).unwrap();
    w.set_puck_pose(0, Pose2D::new(0.0, 0.0, 0.0)).unwrap();
    let per = w.perception();
    let b = per.get("puck0", "behind_angle").unwrap();
    assert!(b.abs() < 1e-6, "{b}");
    // on the push line behind the puck: the approach way goes straight to the contact
    // point 0.3 m behind the puck, aiming along the line the robot looks along
    // (robot yaw 1 rad, direction to the puck pi/4)
    let (ad, aa) = (
        per.get("puck0_approach", "distance").unwrap(),
        per.get("puck0_approach", "angle").unwrap(),
    );
    assert!((ad - (2f64.sqrt() - 0.3)).abs() < 1e-6, "{ad}");
    assert!((aa - (PI / 4.0 - 1.0)).abs() < 1e-6, "{aa}");
    w.set_robot_pose(Pose2D::new(0.8, 0.8, -2.0)).unwrap();
    let b = w.perception().get("puck0", "behind_angle").unwrap();
    assert!((b - PI).abs() < 1e-6, "{b}");
}

#[test]
fn perception_noise_has_the_configured_spread() {
    let mut w = World::new(WorldConfig {
        noise_angle_rad: 0.05,
        noise_distance_m: 0.1,
        ..WorldConfig::default()
    })
    .unwrap();
    let gt = w.ground_truth();
    let true_a = gt.robot.bearing_to(gt.goal.x_m, gt.goal.y_m);
    let true_d = gt.robot.distance_to(gt.goal.x_m, gt.goal.y_m);
    let n = 4000;
    let (mut sa, mut sa2, mut sd, mut sd2) = (0.0, 0.0, 0.0, 0.0);
    for _ in 0..n {
        let p = w.perception();
        let ea = wrap_angle(p.get("goal", "angle").unwrap() - true_a);
        let ed = p.get("goal", "distance").unwrap() - true_d;
        sa += ea;
        sa2 += ea * ea;
        sd += ed;
        sd2 += ed * ed;
    }
    let n = n as f64;
    let std_a = (sa2 / n - (sa / n).powi(2)).sqrt();
    let std_d = (sd2 / n - (sd / n).powi(2)).sqrt();
    assert!(
        (sa / n).abs() < 0.005 && (std_a - 0.05).abs() < 0.005,
        "angle noise {} {}",
        sa / n,
        std_a
    );
    assert!(
        (sd / n).abs() < 0.01 && (std_d - 0.1).abs() < 0.01,
        "distance noise {} {}",
        sd / n,
        std_d
    );
    // Perception does not touch the world's own random stream: same trajectory either way.
    let mut a = World::new(WorldConfig {
        seed: 3,
        ..WorldConfig::default()
    })
    .unwrap();
    let mut b = World::new(WorldConfig {
        seed: 3,
        ..WorldConfig::default()
    })
    .unwrap();
    for i in 0..1500 {
        if i % 3 == 0 {
            a.perception();
        }
        let ea = chase_effort(&a.ground_truth());
        a.step(&ea);
        let eb = chase_effort(&b.ground_truth());
        b.step(&eb);
    }
    assert_eq!(a.ground_truth(), b.ground_truth());
}

#[test]
fn invalid_config_is_rejected() {
    let err = World::new(WorldConfig {
        puck_radius_m: -1.0,
        ..WorldConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("puck_radius_m"), "{err}");
    let mut w = World::new(WorldConfig::default()).unwrap();
    assert!(matches!(
        w.set_puck_pose(3, Pose2D::default()),
        Err(WorldError::UnknownPuck { .. })
    ));
    assert!(w.set_robot_pose(Pose2D::new(f64::NAN, 0.0, 0.0)).is_err());
}

#[test]
fn same_seed_same_trajectory_in_process() {
    let run = |seed| {
        let mut w = World::new(WorldConfig {
            seed,
            ..WorldConfig::default()
        })
        .unwrap();
        trajectory_hash(&mut w, chase_effort, 2000)
    };
    assert_eq!(run(4), run(4));
    assert_ne!(run(4), run(5));
}

const CHILD_ENV: &str = "ESLAS_SIM_HASH_CHILD";

/// Helper run in a child process by `same_seed_same_trajectory_across_processes`.
#[test]
fn child_print_hash() {
    if std::env::var(CHILD_ENV).is_err() {
        return;
    }
    let mut w = World::new(WorldConfig {
        seed: 11,
        ..WorldConfig::default()
    })
    .unwrap();
    println!("HASH={:016x}", trajectory_hash(&mut w, chase_effort, 3000));
}

#[test]
fn same_seed_same_trajectory_across_processes() {
    let exe = std::env::current_exe().unwrap();
    let child = || {
        let out = std::process::Command::new(&exe)
            .args([
                "--exact",
                "child_print_hash",
                "--nocapture",
                "--test-threads",
                "1",
            ])
            .env(CHILD_ENV, "1")
            .output()
            .unwrap();
        assert!(out.status.success());
        let text = String::from_utf8_lossy(&out.stdout).to_string();
        text.lines()
            .find_map(|l| l.split_once("HASH=").map(|(_, h)| h.trim().to_string()))
            .unwrap_or_else(|| panic!("no hash in {text}"))
    };
    let (a, b) = (child(), child());
    assert_eq!(a, b);
    let mut w = World::new(WorldConfig {
        seed: 11,
        ..WorldConfig::default()
    })
    .unwrap();
    assert_eq!(
        a,
        format!("{:016x}", trajectory_hash(&mut w, chase_effort, 3000))
    );
}

#[test]
fn a_weak_right_wheel_turns_the_robot_right_and_can_be_changed_mid_run() {
    assert_eq!(
        eslas_sim::world::wheel_gains(0.3, 0.7, 1.0, 1.0, 0.38),
        (0.3, 0.7)
    );
    let (v, w) = eslas_sim::world::wheel_gains(0.5, 0.0, 1.0, 0.6, 0.38);
    assert!(
        (v - 0.4).abs() < 1e-12 && (w - -0.2 / 0.38).abs() < 1e-12,
        "{v} {w}"
    );
    let mut nominal = free_world();
    let mut faulty = free_world();
    faulty.change("wheel_gain_right", 0.6).unwrap();
    for _ in 0..30 {
        nominal.step(&effort(100.0, 0.0));
        faulty.step(&effort(100.0, 0.0));
    }
    let (a, b) = (nominal.robot_pose(), faulty.robot_pose());
    assert!(a.yaw_rad.abs() < 1e-6, "nominal drives straight: {a:?}");
    assert!(
        b.yaw_rad < -0.5,
        "a weak right wheel turns right (clockwise): {b:?}"
    );
    assert!(b.x_m < a.x_m);
    for (name, value) in [("wheel_gain_right", 2.5), ("wheel_gain_left", f64::NAN)] {
        let e = faulty.change(name, value).unwrap_err().to_string();
        assert!(e.contains(name) && e.contains("[0, 2]"), "{e}");
    }
    let e = faulty.change("dt_s", 0.2).unwrap_err().to_string();
    assert!(e.contains("cannot change during a run"), "{e}");
    assert_eq!(faulty.config().wheel_gain_right, 0.6);
}
