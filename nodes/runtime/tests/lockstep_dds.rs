//! Lockstep over DDS, Rust to Rust: a driver (this test) and the demo node in lockstep mode
//! (`TickJoin` + `Qos::Lockstep`). Checks that the first tick, published before the demo node
//! exists, is not lost (transient-local), that every tick is answered exactly once and in
//! order, and that duplicates and stale ticks are not answered.

mod common;

use common::{require_isolation, spawn_demo};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{MotorEffort, Perception, PerceptionTuple};
use eslas_runtime::{DdsEnv, DiscoveryRange, Node, Qos, RosArgs};
use std::time::Duration;

const TICKS: u64 = 40;

fn perception(tick: u64) -> Perception {
    Perception {
        stamp: Time::from_nanos(tick * 50_000_000),
        tick,
        tuples: (0..(tick % 3))
            .map(|i| PerceptionTuple::new("puck0", format!("p{i}"), i as f64))
            .collect(),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lockstep_chain_loses_nothing_and_answers_once() {
    require_isolation();
    let domain = 32;
    let env = DdsEnv::from_env().unwrap();
    let env = DdsEnv {
        domain_id: domain,
        range: if env.range == DiscoveryRange::Subnet {
            DiscoveryRange::Subnet
        } else {
            DiscoveryRange::Localhost
        },
    };
    let args = RosArgs::parse(["--ros-args", "-r", "__ns:=/lockstep_test"]).unwrap();
    let driver = Node::with_env("lockstep_driver", &args, env).unwrap();
    let out = driver
        .publisher::<Perception>("lockstep_in", Qos::Lockstep)
        .unwrap();
    let back = driver
        .subscription::<MotorEffort>("lockstep_out", Qos::Lockstep)
        .unwrap();

    // tick 0 (and a duplicate) before the demo node even exists
    out.publish(perception(0)).unwrap();
    out.publish(perception(0)).unwrap();
    let mut demo = spawn_demo(
        domain,
        &["-r", "__ns:=/lockstep_test", "-p", "lockstep:=true"],
    );

    for k in 0..TICKS {
        let e = tokio::time::timeout(Duration::from_secs(30), back.recv())
            .await
            .unwrap_or_else(|_| panic!("no answer to tick {k}"));
        assert_eq!(e.tick, k, "answers must come once per tick, in order");
        assert_eq!(e.effort, vec![(k % 3) as f64]);
        assert_eq!(e.stamp, perception(k).stamp);
        // a stale repeat of tick k, then tick k+1
        out.publish(perception(k)).unwrap();
        if k + 1 < TICKS {
            out.publish(perception(k + 1)).unwrap();
        }
    }
    // nothing more may come: the duplicate of the last tick is stale
    let extra = tokio::time::timeout(Duration::from_millis(500), back.recv()).await;
    assert!(extra.is_err(), "unexpected extra answer {extra:?}");

    // the demo node's parameters are declared: list / get work, set is refused
    use eslas_runtime::ros2_client::rcl_interfaces as rcl;
    let list = driver
        .service_client::<rcl::ListParametersRequest, rcl::ListParametersResponse>(
            "/lockstep_test/eslas_demo_node/list_parameters",
            "rcl_interfaces",
            "ListParameters",
        )
        .unwrap();
    let mut names = None;
    for _ in 0..30 {
        let req = rcl::ListParametersRequest {
            prefixes: vec![],
            depth: 0,
        };
        if let Ok(r) = list.call(req, Duration::from_secs(1)).await {
            names = Some(r.result.names);
            break;
        }
    }
    let names = names.expect("list_parameters answered");
    assert!(
        names.contains(&"lockstep".to_string()) && names.contains(&"use_sim_time".to_string()),
        "{names:?}"
    );
    let get = driver
        .service_client::<rcl::GetParametersRequest, rcl::GetParametersResponse>(
            "/lockstep_test/eslas_demo_node/get_parameters",
            "rcl_interfaces",
            "GetParameters",
        )
        .unwrap();
    let mut values = None;
    for _ in 0..30 {
        if let Ok(r) = get
            .call(
                rcl::GetParametersRequest {
                    names: vec!["lockstep".into()],
                },
                Duration::from_secs(1),
            )
            .await
        {
            values = Some(r.values);
            break;
        }
    }
    let values = values.expect("get_parameters answered");
    assert_eq!(values.len(), 1);
    assert!(
        values[0].boolean_value && values[0].ptype == 1,
        "{values:?}"
    );

    demo.terminate();
    let status = demo
        .wait_timeout(Duration::from_secs(10))
        .expect("demo node did not stop");
    assert!(status.success(), "{status:?}");
    driver.shutdown().await;
}

/// docs/interfaces.md, late joiners: a tick topic's writer (`Qos::Lockstep`, keep-last
/// `LOCKSTEP_DEPTH` = 16) keeps at most its depth in its transient-local history (the
/// patched RustDDS, vendor/rustdds/ESLAS-PATCH.md), so a reader that joins late gets the
/// newest 16 samples, in order, whatever its own depth: a RustDDS reader (a restarted
/// ESLAS node, reader depth 16384) after 100 samples written with no reader matched, and a
/// Cyclone DDS reader of depth 1000 (`tests/python/late_reader.py`, the independent peer)
/// after 40 more written while the RustDDS reader was matched and acknowledging.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn late_joiners_get_the_transient_local_history_as_documented() {
    require_isolation();
    let depth = eslas_runtime::qos::LOCKSTEP_DEPTH as u64;
    let domain = 34;
    let env = DdsEnv::from_vars(|k| (k == "ROS_DOMAIN_ID").then(|| domain.to_string())).unwrap();
    let args = RosArgs::parse(["--ros-args", "-r", "__ns:=/late_test"]).unwrap();
    let writer = Node::with_env("late_writer", &args, env).unwrap();
    let out = writer
        .publisher::<Perception>("perception", Qos::Lockstep)
        .unwrap();
    for k in 0..100 {
        out.publish(perception(k)).unwrap();
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let reader = Node::with_env("late_reader", &args, env).unwrap();
    let sub = reader
        .subscription::<Perception>("perception", Qos::Lockstep)
        .unwrap();
    let mut ticks = Vec::new();
    let until = tokio::time::Instant::now() + Duration::from_secs(20);
    while ticks.last() != Some(&99) && tokio::time::Instant::now() < until {
        match tokio::time::timeout(Duration::from_millis(200), sub.recv()).await {
            Ok(p) => ticks.push(p.tick),
            Err(_) => continue,
        }
    }
    // anything further the writer still sent
    tokio::time::sleep(Duration::from_millis(300)).await;
    while let Some(p) = sub.try_recv() {
        ticks.push(p.tick);
    }
    assert_eq!(
        ticks,
        (100 - depth..100).collect::<Vec<u64>>(),
        "RustDDS late joiner: the newest {depth} of 100"
    );
    // 40 more while the RustDDS reader is matched (it acknowledges them)
    for k in 100..140 {
        out.publish(perception(k)).unwrap();
    }
    let mut live = Vec::new();
    while live.last() != Some(&139) {
        let p = tokio::time::timeout(Duration::from_secs(10), sub.recv())
            .await
            .unwrap_or_else(|_| panic!("matched reader got only {live:?}"));
        live.push(p.tick);
    }
    assert_eq!(live, (100..140).collect::<Vec<u64>>(), "matched reader");
    // its acknowledgements (on the heartbeat after each sample) let the writer trim
    tokio::time::sleep(Duration::from_millis(500)).await;
    let out = std::process::Command::new(eslas_runtime::test_support::python())
        .arg(common::repo_root().join("nodes/runtime/tests/python/late_reader.py"))
        .args([
            "--domain",
            &domain.to_string(),
            "--topic",
            "rt/late_test/perception",
            "--depth",
            "1000",
        ])
        .output()
        .expect("late_reader.py");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cyclone: Vec<u64> = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        cyclone,
        (140 - depth..140).collect::<Vec<u64>>(),
        "Cyclone late joiner (keep-last 1000): the newest {depth}"
    );
    reader.shutdown().await;
    writer.shutdown().await;
}
