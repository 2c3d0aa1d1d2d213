//! Interop with an independent DDS stack: Python `cyclonedds` (pinned 11.0.1) speaking raw
//! DDS with the ROS 2 names and types (`tests/python/cyclone_peer.py`), against the demo
//! node started with a namespace, a remap and a parameter file.
//!
//! Run through `launch_scripts/test.sh` (or `/work/shared/bin/isolated cargo test -p
//! eslas_runtime`): it fails, never skips, without isolation or without cyclonedds.

mod common;

use common::{repo_root, require_isolation, spawn_demo};
use eslas_runtime::test_support::{self, python};
use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn demo_node_interoperates_with_cyclonedds() {
    require_isolation();
    let py = python();
    let domain = 31;
    let mut params = tempfile::NamedTempFile::new().unwrap();
    write!(
        params,
        "/**:\n  ros__parameters:\n    use_sim_time: true\n\
         /robot1/eslas_demo_node:\n  ros__parameters:\n    object_id: puck7\n    properties: [angle, distance]\n    values: [0.25, 1.5]\n    period_s: 0.05\n\
         eslas_demo_node:\n  ros__parameters:\n    object_id: wrong_section\n"
    )
    .unwrap();
    let path = params.path().display().to_string();
    let mut demo = spawn_demo(
        domain,
        &[
            "-r",
            "__ns:=/robot1",
            "-r",
            "perception:=percept_remapped",
            "--params-file",
            &path,
        ],
    );

    let peer = Command::new(&py)
        .arg(repo_root().join("nodes/runtime/tests/python/cyclone_peer.py"))
        .args([
            "demo",
            "--domain",
            &domain.to_string(),
            "--ns",
            "/robot1",
            "--perception",
            "percept_remapped",
        ])
        .args([
            "--clock-sec",
            "1000",
            "--clock-nanosec",
            "250000000",
            "--linear-x",
            "0.7",
            "--angular-z",
            "-0.3",
        ])
        .args(["--timeout", "40"])
        .stdin(Stdio::null())
        .stderr(Stdio::inherit())
        .output()
        .expect("run cyclone_peer.py");
    assert!(
        peer.status.success(),
        "cyclone peer failed: {:?}",
        peer.status
    );
    let out = String::from_utf8_lossy(&peer.stdout);
    let line = out.lines().last().unwrap_or("");
    let v: serde_json::Value =
        serde_json::from_str(line).unwrap_or_else(|e| panic!("bad peer output {out:?}: {e}"));

    // 1. the Perception on rt/robot1/percept_remapped carries the values of the params file
    let tuples = &v["perception"]["tuples"];
    assert_eq!(tuples.as_array().map(Vec::len), Some(2), "{v}");
    assert_eq!(tuples[0]["object_id"], "puck7");
    assert_eq!(tuples[0]["property_id"], "angle");
    assert_eq!(tuples[0]["value"], 0.25);
    assert_eq!(tuples[1]["property_id"], "distance");
    assert_eq!(tuples[1]["value"], 1.5);

    // 2. the Twist from cyclonedds reached the node, and its time followed /clock
    let echo: Vec<(String, f64)> = v["echo"]["tuples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            (
                format!(
                    "{}/{}",
                    t["object_id"].as_str().unwrap(),
                    t["property_id"].as_str().unwrap()
                ),
                t["value"].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(echo.contains(&("cmd_vel/linear.x".into(), 0.7)), "{echo:?}");
    assert!(
        echo.contains(&("cmd_vel/angular.z".into(), -0.3)),
        "{echo:?}"
    );
    assert!(echo.contains(&("clock/now_s".into(), 1000.25)), "{echo:?}");
    assert_eq!(v["echo"]["stamp"]["sec"], 1000);
    assert_eq!(v["echo"]["stamp"]["nanosec"], 250_000_000);
    assert_eq!(v["stamped_perception"]["stamp"]["sec"], 1000);

    // the node logged the Twist on /rosout, as logger robot1.eslas_demo_node, in sim time
    assert_eq!(v["rosout"]["name"], "robot1.eslas_demo_node", "{v}");
    assert_eq!(v["rosout"]["level"], 20, "info level");
    assert!(
        v["rosout"]["msg"]
            .as_str()
            .unwrap()
            .contains("linear.x=0.7"),
        "{v}"
    );
    assert_eq!(v["rosout"]["stamp"]["sec"], 1000);

    // 3. ros_discovery_info lists the node under its namespace and name
    assert_eq!(v["node"]["namespace"], "/robot1");
    assert_eq!(v["node"]["name"], "eslas_demo_node");
    assert!(v["node"]["writers"].as_u64().unwrap() >= 3, "{v}");

    // 4. SIGTERM stops the node cleanly
    demo.terminate();
    let status = demo
        .wait_timeout(Duration::from_secs(10))
        .expect("demo node did not stop on SIGTERM");
    assert!(status.success(), "demo node exit status {status:?}");
}

/// Runs `tests/python/service_peer.py` with `args` and returns its JSON report.
fn service_peer(args: &[&str]) -> serde_json::Value {
    let out = test_support::service_peer()
        .args(args)
        .stdin(Stdio::null())
        .stderr(Stdio::inherit())
        .output()
        .expect("run service_peer.py");
    assert!(
        out.status.success(),
        "service peer {args:?} failed: {:?}",
        out.status
    );
    test_support::peer_report(&out.stdout)
}

/// Issue #32, items 1 and 2: the parameter services answer a Cyclone DDS client in both
/// request layouts, rmw_cyclonedds_cpp's 16-byte header and the header-less one, each reply
/// in the layout of its request (the peer decodes the reply with the request's layout and
/// checks the echoed header); and they show the parameters as rclcpp would: effective values
/// (a default included), descriptions, `read_only`, a settable `log_level`, sets answered
/// with success or a reason, unused parameters not declared, and `/parameter_events`.
#[test]
fn parameter_services_answer_both_request_layouts() {
    require_isolation();
    let domain = 32;
    let mut demo = spawn_demo(
        domain,
        &[
            "-r",
            "__ns:=/robot1",
            "-p",
            "object_id:=puck3",
            "-p",
            "period_s:=0.2",
            "-p",
            "not_a_parameter:=1",
        ],
    );
    let d = domain.to_string();
    for layout in ["cyclone", "plain"] {
        let v = service_peer(&[
            "--domain",
            &d,
            "--node",
            "/robot1/eslas_demo_node",
            "--layout",
            layout,
            "--get",
            "object_id",
            "--get",
            "period_s",
            "--get",
            "properties",
            "--get",
            "log_level",
            "--set",
            "object_id=other",
            "--set",
            "log_level=loud",
            "--set",
            "log_level=debug",
            "--set",
            "nope=1",
            "--events",
            "--timeout",
            "20",
        ]);
        assert_eq!(v["layout"], layout);
        let names = test_support::listed_names(&v);
        for n in [
            "object_id",
            "period_s",
            "properties",
            "values",
            "use_sim_time",
            "log_level",
        ] {
            assert!(names.contains(&n), "{layout}: {n} not declared: {v}");
        }
        assert!(
            !names.contains(&"not_a_parameter"),
            "{layout}: unused parameter declared: {v}"
        );
        assert_eq!(v["get"]["object_id"], "puck3", "{layout}: {v}");
        assert_eq!(v["get"]["period_s"], 0.2, "{layout}: {v}");
        // a default the node uses is its value, typed (string[] = 9)
        assert_eq!(
            v["get"]["properties"],
            serde_json::json!([]),
            "{layout}: {v}"
        );
        assert_eq!(v["types"]["properties"], 9, "{layout}: {v}");
        let od = &v["describe"]["object_id"];
        assert_eq!(od["read_only"], true, "{layout}: {v}");
        assert!(
            od["description"].as_str().unwrap().starts_with("Object id"),
            "{layout}: {v}"
        );
        assert_eq!(
            v["describe"]["log_level"]["read_only"], false,
            "{layout}: {v}"
        );
        let set = v["set"].as_array().unwrap();
        assert_eq!(set[0]["successful"], false);
        assert!(
            set[0]["reason"].as_str().unwrap().contains("read-only"),
            "{v}"
        );
        assert_eq!(set[1]["successful"], false);
        assert!(set[1]["reason"].as_str().unwrap().contains("one of"), "{v}");
        assert_eq!(set[2]["successful"], true, "{v}");
        assert_eq!(set[3]["successful"], false);
        assert!(
            set[3]["reason"].as_str().unwrap().contains("not declared"),
            "{v}"
        );
        assert_eq!(v["get_after_set"]["log_level"], "debug", "{layout}: {v}");
        assert_eq!(v["get_after_set"]["object_id"], "puck3", "{layout}: {v}");
        // /parameter_events: the start-up declarations (new) and the accepted set (changed)
        let events = v["events"].as_array().unwrap();
        assert!(
            events.iter().any(|e| e["new"]["object_id"] == "puck3"),
            "{layout}: no start-up event: {v}"
        );
        assert!(
            events.iter().any(|e| e["changed"]["log_level"] == "debug"),
            "{layout}: no event of the set: {v}"
        );
    }
    demo.terminate();
    assert!(demo
        .wait_timeout(Duration::from_secs(10))
        .is_some_and(|s| s.success()));
}

/// Issue #32, item 4: rclcpp's `qos_overrides.<topic>.<publisher|subscription>.<policy>`
/// parameters change the QoS a writer and a reader announce (seen by Cyclone DDS's discovery,
/// `tests/python/graph_peer.py`), and `--log-level <ROS 2 logger name>:=level` (namespace
/// with dots) sets the node's level, and a `log_level` set at run time changes it. Item 3 for a runtime node with `use_sim_time:=true`:
/// its `/clock` reader has the ROS 2 type `rosgraph_msgs/msg/Clock`, no other type is on
/// `/clock` (ros2-client's spinner used to add a `builtin_interfaces/msg/Time` reader), and
/// no ERROR line is logged.
#[test]
fn qos_overrides_and_ros2_logger_names() {
    require_isolation();
    let domain = 33;
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_eslas_demo_node"))
        .args(["--ros-args", "-r", "__ns:=/robot1"])
        .args([
            "-p",
            "qos_overrides./robot1/perception.publisher.reliability:=best_effort",
        ])
        .args([
            "-p",
            "qos_overrides./robot1/perception.publisher.durability:=transient_local",
        ])
        .args([
            "-p",
            "qos_overrides./robot1/cmd_vel.subscription.reliability:=best_effort",
        ])
        .args(["-p", "not_a_parameter:=1", "-p", "use_sim_time:=true"])
        .args(["--log-level", "robot1.eslas_demo_node:=warn"])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start eslas_demo_node");
    let mut demo = common::Proc(child);
    let out = Command::new(python())
        .arg(repo_root().join("nodes/runtime/tests/python/graph_peer.py"))
        .args(["--domain", &domain.to_string(), "--seconds", "2"])
        .stderr(Stdio::inherit())
        .output()
        .expect("graph_peer.py");
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // the endpoint of `kind` on `topic` that the peer discovered
    let endpoint = |kind: &str, topic: &str| {
        v.as_array()
            .unwrap()
            .iter()
            .find(|e| e["kind"] == kind && e["topic"] == topic)
            .unwrap_or_else(|| panic!("no {topic} {kind}: {v}"))
    };
    let writer = endpoint("writer", "rt/robot1/perception");
    assert_eq!(writer["reliability"], "best_effort", "{writer}");
    assert!(
        writer["durability"]
            .as_str()
            .unwrap()
            .contains("TransientLocal"),
        "{writer}"
    );
    let echo = endpoint("writer", "rt/robot1/eslas_demo_node/echo");
    assert_eq!(echo["reliability"], "reliable", "not overridden: {echo}");
    let cmd_vel = endpoint("reader", "rt/robot1/cmd_vel");
    assert_eq!(cmd_vel["reliability"], "best_effort", "{cmd_vel}");
    // `log_level` set at run time takes effect: the node started at warn, set to info, logs
    // its shutdown at info
    let set = service_peer(&[
        "--domain",
        &domain.to_string(),
        "--node",
        "/robot1/eslas_demo_node",
        "--layout",
        "plain",
        "--set",
        "log_level=info",
    ]);
    assert_eq!(set["set"][0]["successful"], true, "{set}");
    let clock: Vec<&serde_json::Value> = v
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["topic"] == "rt/clock")
        .collect();
    assert!(
        clock.iter().any(|e| e["kind"] == "reader"),
        "no /clock reader with use_sim_time: {v}"
    );
    for e in &clock {
        assert_eq!(e["type"], "rosgraph_msgs::msg::dds_::Clock_", "{e}");
    }
    demo.terminate();
    assert!(demo
        .wait_timeout(Duration::from_secs(10))
        .is_some_and(|s| s.success()));
    let mut stderr = String::new();
    use std::io::Read;
    demo.0
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert!(
        stderr.contains("WARN") && stderr.contains("not_a_parameter"),
        "{stderr}"
    );
    assert!(
        !stderr
            .lines()
            .any(|l| l.contains("INFO") && l.contains("publishing")),
        "the start-up info line logged at level warn: {stderr}"
    );
    assert!(
        stderr.contains("INFO") && stderr.contains("shutting down"),
        "no info line after log_level:=info: {stderr}"
    );
    assert!(!stderr.contains("ERROR"), "an ERROR line: {stderr}");
    assert!(
        !stderr.contains("qos_overrides"),
        "an override reported unused: {stderr}"
    );
}
