//! The shared push controller reproduces AMAF's handcrafted `Controller` bit for bit:
//! both are fed the same noisy perception sequences of a CTF world (driven by the shared
//! controller, with commands of both skills, restarts mid-skill and ticks after an
//! outcome), and every tick's efforts, outcome and error must be identical. This is what
//! lets the AMAF copy go and keep the manual condition unchanged.

use eslas_amaf::handcrafted::{self, Controller};
use eslas_amaf::AmafConfig;
use eslas_ctf::push::{
    BlockedDetection, ControlOutput, Outcome, Polar, PushController, PushParams, PushPhase,
    PushTuning, RobotLimits, StallDetection,
};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{MotorEffort, Perception};
use eslas_sim::{World, WorldConfig};

/// AMAF's `handcrafted_*` settings as the shared controller's tuning.
fn params(cfg: &AmafConfig) -> PushParams {
    PushParams {
        reach_distance_m: cfg.handcrafted_reach_distance_m,
        goal_distance_m: cfg.handcrafted_goal_distance_m,
        contact_distance_m: cfg.handcrafted_contact_distance_m,
        clearance_m: cfg.handcrafted_clearance_m,
        tuning: PushTuning {
            behind_gap_m: cfg.handcrafted_behind_gap_m,
            orbit_radius_m: cfg.handcrafted_orbit_radius_m,
            orbit_step_rad: cfg.handcrafted_orbit_step_rad,
            arrive_tolerance_m: cfg.handcrafted_arrive_tolerance_m,
            align_tolerance_rad: cfg.handcrafted_align_tolerance_rad,
            push_speed_mps: cfg.handcrafted_push_speed_mps,
            push_depth_m: cfg.handcrafted_push_depth_m,
            push_max_lateral_m: cfg.handcrafted_push_max_lateral_m,
            push_max_bearing_rad: cfg.handcrafted_push_max_bearing_rad,
            turn_gain: cfg.handcrafted_turn_gain,
        },
        limits: RobotLimits {
            max_speed_mps: cfg.handcrafted_max_speed_mps,
            max_turn_rate_radps: cfg.handcrafted_max_turn_rate_radps,
            max_accel_mps2: cfg.handcrafted_max_accel_mps2,
            max_turn_accel_radps2: cfg.handcrafted_max_turn_accel_radps2,
        },
        blocked: Some(BlockedDetection {
            arrive_m: cfg.handcrafted_blocked_arrive_m,
            ticks: cfg.handcrafted_blocked_ticks,
        }),
        stall: Some(StallDetection {
            progress_m: cfg.handcrafted_progress_m,
            ticks: cfg.handcrafted_stall_ticks,
        }),
    }
}

fn polar(p: &Perception, object: &str) -> Polar {
    Polar {
        angle_rad: p.get(object, "angle").expect("perceived angle"),
        distance_m: p.get(object, "distance").expect("perceived distance"),
    }
}

fn outcome(o: handcrafted::Outcome) -> Outcome {
    match o {
        handcrafted::Outcome::Running => Outcome::Running,
        handcrafted::Outcome::Success => Outcome::Success,
        handcrafted::Outcome::Failure => Outcome::Failure,
    }
}

fn phase(p: handcrafted::PushPhase) -> PushPhase {
    match p {
        handcrafted::PushPhase::Approach => PushPhase::Approach,
        handcrafted::PushPhase::Align => PushPhase::Align,
        handcrafted::PushPhase::Push => PushPhase::Push,
    }
}

fn assert_same(old: &handcrafted::HcOutput, new: &ControlOutput, what: &str) {
    let bits = |e: [f64; 2]| [e[0].to_bits(), e[1].to_bits()];
    assert_eq!(bits(old.effort), bits(new.effort), "{what}: effort");
    assert_eq!(outcome(old.outcome), new.outcome, "{what}: outcome");
    assert_eq!(
        old.error_m.to_bits(),
        new.error_m.to_bits(),
        "{what}: error"
    );
}

/// What the run saw, so that the test can check it exercised every branch.
#[derive(Debug, Default)]
struct Coverage {
    ticks: u64,
    successes: u32,
    failures: u32,
    deliveries: u32,
    aligns: u64,
    pushes: u64,
}

/// Drives a world for `ticks` with the shared controller, alternating `approach_puck` and
/// `push_puck_to_goal` commands, and compares with the handcrafted controller every tick.
fn run(world_cfg: WorldConfig, amaf: &AmafConfig, ticks: u64) -> Coverage {
    let mut world = World::new(world_cfg).expect("world");
    let mut old = Controller::new();
    let mut new = PushController::new(params(amaf));
    let mut cov = Coverage::default();
    // a small deterministic generator for command lengths
    let mut lcg: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = |n: u64| {
        lcg = lcg
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (lcg >> 33) % n
    };
    let mut pushing = false;
    let mut left = 0u64; // ticks left in the command (restart mid-skill when it runs out)
    let mut after_end = None::<u64>; // ticks still run after an outcome
    for k in 0..ticks {
        if left == 0 || after_end == Some(0) {
            // a new command: mostly the push, sometimes the approach
            pushing = next(4) != 0;
            left = 50 + next(900);
            after_end = None;
            old.reset();
            new.reset();
        }
        left -= 1;
        let p = world.perception();
        let (puck, goal) = (polar(&p, "puck0"), polar(&p, "goal"));
        let what = format!("tick {k}, {}", if pushing { "push" } else { "approach" });
        let out = if pushing {
            let a = old.push(
                puck.angle_rad,
                puck.distance_m,
                goal.angle_rad,
                goal.distance_m,
                amaf,
            );
            let b = new.push(puck, goal, None);
            assert_same(&a, &b, &what);
            assert_eq!(phase(old.phase()), new.phase(), "{what}: phase");
            match new.phase() {
                PushPhase::Align => cov.aligns += 1,
                PushPhase::Push => cov.pushes += 1,
                PushPhase::Approach => {}
            }
            b
        } else {
            let a = old.approach(puck.angle_rad, puck.distance_m, amaf);
            let b = new.approach(puck);
            assert_same(&a, &b, &what);
            b
        };
        match (out.outcome, after_end) {
            (Outcome::Running, _) => {}
            (o, None) => {
                if o == Outcome::Success {
                    cov.successes += 1;
                } else {
                    cov.failures += 1;
                }
                after_end = Some(next(30));
            }
            (_, Some(n)) => after_end = Some(n.saturating_sub(1)),
        }
        let gt = world.ground_truth();
        let effort = MotorEffort {
            stamp: Time::from_secs_f64(gt.time_s),
            tick: gt.tick,
            effort: out.effort.to_vec(),
        };
        cov.deliveries += world
            .step(&effort)
            .iter()
            .filter(|e| e.outcome == eslas_msgs::EpisodeEvent::DELIVERED)
            .count() as u32;
        cov.ticks += 1;
    }
    cov
}

#[test]
fn same_efforts_outcomes_and_errors_as_the_handcrafted_controller() {
    let amaf = AmafConfig::default();
    for seed in [1, 2, 3] {
        let cov = run(
            WorldConfig {
                seed,
                ..WorldConfig::default()
            },
            &amaf,
            12_000,
        );
        println!("seed {seed}: {cov:?}");
        assert!(
            cov.successes > 5 && cov.deliveries > 3 && cov.aligns > 0 && cov.pushes > 1000,
            "seed {seed} did not exercise the skills: {cov:?}"
        );
    }
}

#[test]
fn same_outputs_with_other_tuning_and_more_noise() {
    // other values of every kind of setting, and a short stall bound so that failures and
    // blocked waypoints happen
    let amaf = AmafConfig {
        handcrafted_push_speed_mps: 0.35,
        handcrafted_orbit_radius_m: 0.8,
        handcrafted_turn_gain: 3.0,
        handcrafted_behind_gap_m: 0.25,
        handcrafted_stall_ticks: 40,
        handcrafted_blocked_ticks: 8,
        handcrafted_progress_m: 0.15,
        ..AmafConfig::default()
    };
    let mut failures = 0;
    for seed in [7, 8] {
        let cov = run(
            WorldConfig {
                seed,
                noise_angle_rad: 0.08,
                noise_distance_m: 0.06,
                ..WorldConfig::default()
            },
            &amaf,
            12_000,
        );
        println!("seed {seed}: {cov:?}");
        failures += cov.failures;
    }
    assert!(failures > 0, "no failure exercised");
}
