//! The paper's CTF drive (Sec. V) on scripted perception sequences: the default
//! configuration must give the lump sum on a delivery, a positive reward rate while the
//! puck is pushed toward the goal and a small negative rate while idling.

use eslas_motivation::MotivationCore;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{Motivation, Perception, PerceptionTuple};

const DT_S: f64 = 0.1;

/// What the simulator reports at one tick (names as in sim_bridge's perception table).
#[derive(Clone, Copy)]
struct Scene {
    puck_angle_rad: f64,
    puck_distance_m: f64,
    puck_goal_distance_m: f64,
    deliveries: f64,
}

fn perception(tick: u64, s: Scene) -> Perception {
    Perception {
        stamp: Time::from_secs_f64(100.0 + tick as f64 * DT_S),
        tick,
        tuples: vec![
            PerceptionTuple::new("goal", "angle", 0.3),
            PerceptionTuple::new("goal", "distance", 3.0),
            PerceptionTuple::new("puck0", "angle", s.puck_angle_rad),
            PerceptionTuple::new("puck0", "distance", s.puck_distance_m),
            PerceptionTuple::new("puck0", "goal_distance", s.puck_goal_distance_m),
            PerceptionTuple::new("robot", "speed", 0.0),
            PerceptionTuple::new("robot", "deliveries", s.deliveries),
        ],
    }
}

fn run(scenes: &[Scene]) -> Vec<Motivation> {
    let mut core = MotivationCore::new(eslas_ctf::motivation::config()).unwrap();
    let out: Vec<Motivation> = scenes
        .iter()
        .enumerate()
        .map(|(k, &s)| core.process(&perception(k as u64, s)))
        .collect();
    assert!(core.warnings().is_empty(), "{:?}", core.warnings());
    out
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// Whether every one of `out` has the reward rate `rate` ([`close`]).
fn all_at_rate(out: &[Motivation], rate: f64) -> bool {
    out.iter().all(|m| close(m.drives[0].reward_rate, rate))
}

/// `scenes` with the puck at the angle `puck_angle_rad`.
fn at_angle(scenes: &[Scene], puck_angle_rad: f64) -> Vec<Scene> {
    scenes
        .iter()
        .map(|s| Scene {
            puck_angle_rad,
            ..*s
        })
        .collect()
}

#[test]
fn idling_gives_a_small_negative_rate() {
    // Puck behind the robot (120 degrees), nothing moves.
    let s = Scene {
        puck_angle_rad: 120f64.to_radians(),
        puck_distance_m: 1.0,
        puck_goal_distance_m: 2.5,
        deliveries: 0.0,
    };
    let out = run(&vec![s; 51]);
    assert_eq!(out[0].drives[0].reward_rate, 0.0); // baseline tick
    for m in &out[1..] {
        let d = &m.drives[0];
        assert_eq!(d.name, "capture_flag");
        assert_eq!((d.dmu_dt, d.reward_rate, d.reward_lump), (0.01, -0.01, 0.0));
        assert_eq!((m.selected, m.selected_name.as_str()), (0, "capture_flag"));
    }
    // mu rose by 0.01/s for 5 s; the well-being is its norm.
    assert!(
        close(out[50].drives[0].mu, 0.05),
        "{}",
        out[50].drives[0].mu
    );
    assert!(close(out[50].wellbeing, 0.05));
}

#[test]
fn pushing_the_puck_toward_the_goal_gives_a_positive_rate() {
    // Puck straight ahead, moving to the goal at 0.3 m/s.
    let scenes: Vec<Scene> = (0..30)
        .map(|k| Scene {
            puck_angle_rad: 0.05,
            puck_distance_m: 0.35,
            puck_goal_distance_m: 3.0 - 0.3 * k as f64 * DT_S,
            deliveries: 0.0,
        })
        .collect();
    let out = run(&scenes);
    for m in &out[1..] {
        let d = &m.drives[0];
        assert!(close(d.reward_rate, 0.3), "{d:?}");
        assert!(close(d.dmu_dt, -0.3));
        assert_eq!(d.reward_lump, 0.0);
    }
}

#[test]
fn pushing_it_away_or_with_the_puck_aside_is_not_rewarded() {
    // In front but moving away from the goal: a negative rate of the same size.
    let away: Vec<Scene> = (0..5)
        .map(|k| Scene {
            puck_angle_rad: -0.2,
            puck_distance_m: 0.35,
            puck_goal_distance_m: 2.0 + 0.2 * k as f64 * DT_S,
            deliveries: 0.0,
        })
        .collect();
    assert!(all_at_rate(&run(&away)[1..], -0.2));
    // Beside the robot (30 degrees > 20): the puck's motion does not count, idling does.
    let aside = at_angle(&away, 30f64.to_radians());
    assert!(all_at_rate(&run(&aside)[1..], -0.01));
    // Just inside 20 degrees, either side, it counts.
    let inside = at_angle(&away, -19.9f64.to_radians());
    assert!(all_at_rate(&run(&inside)[1..], -0.2));
}

#[test]
fn a_delivery_gives_the_lump_sum_of_100_once() {
    // Push for 10 ticks, deliver at tick 10 (the counter goes up and the puck respawns far
    // from the goal, as sim_bridge does), then the robot idles.
    let mut scenes = Vec::new();
    for k in 0..10 {
        scenes.push(Scene {
            puck_angle_rad: 0.0,
            puck_distance_m: 0.35,
            puck_goal_distance_m: 0.8 - 0.05 * k as f64,
            deliveries: 0.0,
        });
    }
    let respawned = Scene {
        puck_angle_rad: 2.0,
        puck_distance_m: 2.5,
        puck_goal_distance_m: 3.5,
        deliveries: 1.0,
    };
    scenes.extend(std::iter::repeat_n(respawned, 5));
    let out = run(&scenes);
    let lumps: Vec<f64> = out.iter().map(|m| m.drives[0].reward_lump).collect();
    assert_eq!(lumps[10], 100.0);
    assert_eq!(out[10].drives[0].reward_rate, 0.0);
    assert_eq!(out[10].drives[0].dmu_dt, -100.0);
    assert_eq!(lumps.iter().filter(|&&r| r != 0.0).count(), 1, "{lumps:?}");
    assert!(close(out[9].drives[0].reward_rate, 0.5));
    assert!(all_at_rate(&out[11..], -0.01));
}

#[test]
fn a_respawn_in_front_is_not_a_push() {
    // Timeout: the puck teleports 2 m further from the goal while in front of the robot.
    let mut scenes = vec![
        Scene {
            puck_angle_rad: 0.0,
            puck_distance_m: 0.4,
            puck_goal_distance_m: 1.0,
            deliveries: 0.0
        };
        3
    ];
    scenes.push(Scene {
        puck_angle_rad: 0.1,
        puck_distance_m: 2.0,
        puck_goal_distance_m: 3.0,
        deliveries: 0.0,
    });
    let out = run(&scenes);
    assert_eq!(out[3].drives[0].reward_rate, 0.0);
    assert_eq!(out[3].drives[0].reward_lump, 0.0);
}

#[test]
fn puck_out_of_sight_holds_its_last_value() {
    let mut core = MotivationCore::new(eslas_ctf::motivation::config()).unwrap();
    let s = Scene {
        puck_angle_rad: 0.0,
        puck_distance_m: 0.4,
        puck_goal_distance_m: 1.0,
        deliveries: 0.0,
    };
    core.process(&perception(0, s));
    core.process(&perception(
        1,
        Scene {
            puck_goal_distance_m: 0.97,
            ..s
        },
    ));
    // Tick 2: no puck tuples at all. Its last angle (0, in front) and distance are held, the
    // rate is 0: no reward, no penalty.
    let mut p = perception(2, s);
    p.tuples.retain(|t| t.object_id != "puck0");
    let m = core.process(&p);
    assert_eq!(
        (m.drives[0].reward_rate, m.drives[0].reward_lump),
        (0.0, 0.0)
    );
    assert!(core.warnings().is_empty());
    // Back in sight, having moved: the change over the gap is not a rate spike.
    let m = core.process(&perception(
        3,
        Scene {
            puck_goal_distance_m: 0.5,
            ..s
        },
    ));
    assert_eq!(m.drives[0].reward_rate, 0.0);
}

#[test]
fn a_full_episode_sums_to_the_expected_return() {
    // 20 s idle, 10 s push of 3 m toward the goal, delivery: the summed rewards are
    // -0.01 * 20 + 3 m + 100, as the paper's drive intends.
    let mut scenes = Vec::new();
    let idle = Scene {
        puck_angle_rad: 1.5,
        puck_distance_m: 1.0,
        puck_goal_distance_m: 3.3,
        deliveries: 0.0,
    };
    scenes.extend(std::iter::repeat_n(idle, 201));
    for k in 1..=100 {
        scenes.push(Scene {
            puck_angle_rad: 0.0,
            puck_distance_m: 0.35,
            puck_goal_distance_m: 3.3 - 0.03 * k as f64,
            deliveries: 0.0,
        });
    }
    scenes.push(Scene {
        puck_angle_rad: 2.0,
        puck_distance_m: 2.0,
        puck_goal_distance_m: 3.0,
        deliveries: 1.0,
    });
    let out = run(&scenes);
    let lump: f64 = out.iter().map(|m| m.drives[0].reward_lump).sum();
    let rate_integral: f64 = out.iter().map(|m| m.drives[0].reward_rate * DT_S).sum();
    assert_eq!(lump, 100.0);
    // ticks 1..=200 idle (20 s), ticks 201..=300 each push 0.03 m, tick 301 delivers
    assert!(
        (rate_integral - (-0.01 * 20.0 + 3.0)).abs() < 1e-6,
        "{rate_integral}"
    );
}
