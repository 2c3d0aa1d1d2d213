//! The `eslas_motivation` node binary over DDS, in lockstep and free-running mode, and its
//! start-up error on a bad drive.
//!
//! These tests open DDS participants, so they must run in a private network namespace.
//! Outside one, each test re-runs itself under `/work/shared/bin/isolated` (and is skipped,
//! saying so, when that tool is absent).

use std::process::{Child, Stdio};
use std::time::Duration;

use eslas_motivation::MotivationCore;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{Motivation, Perception, PerceptionTuple};
use eslas_runtime::test_support::{
    self, answer_timeout, assert_exit, assert_no_more, ctf_yaml, isolated_here, next, stop_node,
};
use eslas_runtime::{Node, Publisher, Qos, Subscription};

fn start_node(domain: u16, extra: &[&str]) -> Child {
    let exe = env!("CARGO_BIN_EXE_eslas_motivation");
    test_support::start_node(exe, &ctf_yaml(), domain, extra, Stdio::piped())
}

/// The test's peer node in `domain`, publishing perception and subscribed to motivation,
/// both with `qos`.
fn peer(domain: u16, qos: Qos) -> (Node, Publisher<Perception>, Subscription<Motivation>) {
    let node = test_support::peer("motivation_test_peer", domain);
    let publ = node
        .publisher::<Perception>("perception", qos.clone())
        .unwrap();
    let sub = node.subscription::<Motivation>("motivation", qos).unwrap();
    (node, publ, sub)
}

/// Puck pushed toward the goal at 0.3 m/s for 10 ticks, delivered at tick 10, then idle.
fn scripted(tick: u64) -> Perception {
    let (angle, goal_distance, deliveries) = if tick < 10 {
        (0.0, 2.0 - 0.03 * tick as f64, 0.0)
    } else {
        (2.0, 3.5, 1.0)
    };
    Perception {
        stamp: Time::from_secs_f64(50.0 + 0.1 * tick as f64),
        tick,
        tuples: vec![
            PerceptionTuple::new("goal", "angle", 0.1),
            PerceptionTuple::new("goal", "distance", 2.5),
            PerceptionTuple::new("puck0", "angle", angle),
            PerceptionTuple::new("puck0", "distance", 0.4),
            PerceptionTuple::new("puck0", "goal_distance", goal_distance),
            PerceptionTuple::new("robot", "deliveries", deliveries),
        ],
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lockstep_answers_every_tick_once_like_the_core() {
    if !isolated_here("lockstep_answers_every_tick_once_like_the_core") {
        return;
    }
    let domain = 61;
    let child = start_node(domain, &["-p", "lockstep:=true"]);
    let (node, publ, sub) = peer(domain, Qos::Lockstep);
    let mut core = MotivationCore::new(eslas_ctf::motivation::config()).unwrap();
    let mut lumps = Vec::new();
    for tick in 0..15u64 {
        publ.publish(scripted(tick)).unwrap();
        if tick == 6 {
            // A repeated tick must not be answered again.
            publ.publish(scripted(5)).unwrap();
        }
        let m = next(&sub, answer_timeout(tick))
            .await
            .unwrap_or_else(|| panic!("no motivation for tick {tick}"));
        // Lockstep over DDS reproduces the in-process core exactly.
        assert_eq!(m, core.process(&scripted(tick)), "tick {tick}");
        lumps.push(m.drives[0].reward_lump);
        if (1..10).contains(&tick) {
            assert!(
                (m.drives[0].reward_rate - 0.3).abs() < 1e-9,
                "tick {tick}: {:?}",
                m.drives[0]
            );
        }
    }
    assert_eq!(lumps[10], 100.0);
    assert_no_more(&sub, "motivation").await;
    node.shutdown().await;
    stop_node(child);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn free_running_processes_perceptions_as_they_arrive() {
    if !isolated_here("free_running_processes_perceptions_as_they_arrive") {
        return;
    }
    let domain = 62;
    let child = start_node(domain, &["-p", "lockstep:=false"]);
    let (node, publ, sub) = peer(domain, Qos::Default);
    // Volatile QoS: publish at 20 Hz until answers come; some early ones may be lost
    // before discovery, which the stamps make harmless.
    let mut answers: Vec<Motivation> = Vec::new();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    let mut tick = 0u64;
    while answers.len() < 8 && tokio::time::Instant::now() < deadline {
        // Keep pushing (ticks < 10 of the script), wrapping the distance back each 9 ticks.
        let mut p = scripted(tick % 9);
        p.tick = tick;
        p.stamp = Time::from_secs_f64(50.0 + 0.1 * tick as f64);
        let gd = 2.0 - 0.03 * tick as f64;
        for t in &mut p.tuples {
            if t.property_id == "goal_distance" {
                t.value = gd;
            }
        }
        publ.publish(p).unwrap();
        tick += 1;
        while let Some(m) = next(&sub, Duration::from_millis(50)).await {
            answers.push(m);
        }
    }
    assert!(answers.len() >= 8, "only {} answers", answers.len());
    // Answers come in publication order; after the first (the core's baseline) every one
    // is the push rate 0.3.
    for w in answers.windows(2) {
        assert!(w[1].tick > w[0].tick);
    }
    assert_eq!(answers[0].drives[0].reward_rate, 0.0);
    for m in &answers[1..] {
        assert!(
            (m.drives[0].reward_rate - 0.3).abs() < 1e-6,
            "{:?}",
            m.drives[0]
        );
        assert_eq!(m.selected_name, "capture_flag");
    }
    node.shutdown().await;
    stop_node(child);
}

#[test]
fn bad_drive_stops_the_node_naming_drive_and_expression() {
    if !isolated_here("bad_drive_stops_the_node_naming_drive_and_expression") {
        return;
    }
    let child = start_node(63, &["-p", "drive.capture_flag.excitation:=puck9.angle*2"]);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_exit(
        (out.status.code(), stderr),
        1,
        &[
            "'drive.capture_flag.excitation' (command line)",
            "puck9.angle*2",
            "puck9.angle",
        ],
    );
}

/// The node's exit code and stderr, started with `extra` and stopped (SIGINT) after 1.5 s
/// when it did not exit by itself.
fn run_briefly(domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    test_support::stop_briefly(start_node(domain, extra))
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !isolated_here("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    assert_exit(
        run_briefly(64, &["-p", "drive.capture_flag.threshold:=high"]),
        1,
        &["parameter 'drive.capture_flag.threshold' (command line): found string \"high\"; allowed: a double"],
    );
    // out of range: the parameter, its file and line and the range
    assert_exit(
        run_briefly(64, &["-p", "rho_theta:=-1.0"]),
        1,
        &["'rho_theta' (command line)", "> 0"],
    );
    // an unknown name is a warning: the node runs and stops cleanly
    assert_exit(
        run_briefly(64, &["-p", "rho_thetta:=1.0"]),
        0,
        &["'rho_thetta'", "not used"],
    );
}

/// Issue #32, item 2: a drive threshold is settable at run time by a ROS 2 client on
/// Cyclone DDS (`nodes/runtime/tests/python/service_peer.py`): a good value is accepted and
/// the next motivations carry it (lockstep, so the same ticks before and after); an
/// out-of-range value and a read-only parameter are refused with a reason.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn drive_threshold_is_settable_at_run_time() {
    if !isolated_here("drive_threshold_is_settable_at_run_time") {
        return;
    }
    let domain = 64;
    let child = start_node(domain, &["-p", "lockstep:=true"]);
    let (node, publ, sub) = peer(domain, Qos::Lockstep);
    publ.publish(scripted(0)).unwrap();
    let m0 = next(&sub, Duration::from_secs(30)).await.expect("tick 0");
    assert_eq!(m0.drives[0].threshold, 0.0);
    let out = test_support::service_peer()
        .args([
            "--domain",
            &domain.to_string(),
            "--node",
            "/eslas_motivation",
        ])
        .args([
            "--layout",
            "cyclone",
            "--get",
            "drive.capture_flag.threshold",
        ])
        .args(["--set", "drive.capture_flag.threshold=0.5"])
        .args(["--set", "drive.capture_flag.threshold=-1.0"])
        .args(["--set", "rho_theta=1.0"])
        .stderr(Stdio::inherit())
        .output()
        .expect("service_peer.py");
    assert!(out.status.success());
    let v = test_support::peer_report(&out.stdout);
    assert_eq!(
        v["describe"]["drive.capture_flag.threshold"]["read_only"], false,
        "{v}"
    );
    let set = v["set"].as_array().unwrap();
    assert_eq!(set[0]["successful"], true, "{v}");
    assert!(set[1]["reason"].as_str().unwrap().contains("range"), "{v}");
    assert!(
        set[2]["reason"].as_str().unwrap().contains("read-only"),
        "{v}"
    );
    assert_eq!(
        v["get_after_set"]["drive.capture_flag.threshold"], 0.5,
        "{v}"
    );
    // the node applies it between ticks: a later tick carries the new threshold
    let mut seen = false;
    for tick in 1..20u64 {
        publ.publish(scripted(tick)).unwrap();
        let m = next(&sub, Duration::from_secs(5))
            .await
            .expect("motivation");
        if m.drives[0].threshold == 0.5 {
            seen = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(seen, "the new threshold never reached the motivations");
    node.shutdown().await;
    stop_node(child);
}
