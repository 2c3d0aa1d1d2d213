//! Integration tests of the oracle (the shared push controller on ground truth) in the CTF
//! world: several pucks, the delivery rate over seeds, a rendered run.

use eslas_ctf::oracle::{self, Oracle};
use eslas_msgs::EpisodeEvent;
use eslas_sim::render::{render_png, EpisodeTrace};
use eslas_sim::{World, WorldConfig};

#[test]
fn several_pucks_stay_in_the_arena() {
    let config = WorldConfig {
        puck_count: 3,
        seed: 9,
        ..WorldConfig::default()
    };
    let mut w = World::new(config.clone()).unwrap();
    assert_eq!(w.puck_ids(), vec!["puck0", "puck1", "puck2"]);
    let mut o = Oracle::new(&config);
    let mut delivered = 0;
    let lim = config.arena_width_m / 2.0;
    for _ in 0..3000 {
        let e = o.effort(&w.ground_truth());
        delivered += w
            .step(&e)
            .iter()
            .filter(|e| e.outcome == EpisodeEvent::DELIVERED)
            .count();
        for p in w.puck_poses() {
            assert!(p.x_m.abs() < lim && p.y_m.abs() < lim, "{p:?}");
        }
        let r = w.robot_pose();
        assert!(r.x_m.abs() < lim && r.y_m.abs() < lim, "{r:?}");
    }
    assert!(
        delivered >= 5,
        "oracle delivered only {delivered} of 3 pucks in 300 s"
    );
    assert_eq!(w.perception().tuples.len(), 2 + 6 * 3 + 5);
}

#[test]
fn oracle_delivers_at_least_99_percent_over_50_seeds() {
    let config = WorldConfig::default();
    let report = oracle::evaluate(&config, 0..50, 4).unwrap();
    println!(
        "oracle over 50 seeds x 4 pushes: {}/{} delivered = {:.1} % within the {} s timeout; mean push {:.1} s, max {:.1} s",
        report.delivered,
        report.pushes,
        100.0 * report.delivery_rate(),
        config.episode_timeout_s,
        report.mean_delivery_time_s(),
        report.max_delivery_time_s()
    );
    assert_eq!(report.pushes, 200);
    assert!(
        report.delivery_rate() >= 0.99,
        "failed seeds {:?}",
        report.failed_seeds
    );
}

#[test]
fn renders_an_oracle_run_with_its_deliveries() {
    let mut world = World::new(WorldConfig::default()).unwrap();
    let mut oracle = Oracle::new(world.config());
    let mut trace = EpisodeTrace::default();
    trace.record(&world, &[]);
    for _ in 0..600 {
        let e = oracle.effort(&world.ground_truth());
        let events = world.step(&e);
        trace.record(&world, &events);
    }
    assert!(!trace.deliveries.is_empty());
    let dir = std::env::temp_dir().join(format!("eslas_ctf_render_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("episode.png");
    render_png(&world, &trace, &path, 300).unwrap();
    assert_eq!(&std::fs::read(&path).unwrap()[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).unwrap();
}
