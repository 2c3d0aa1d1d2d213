//! Interop tests of the `eslas_sim` node with an independent DDS stack (Eclipse Cyclone DDS
//! from Python, pinned by launch_scripts/setup_venv.sh): free-running (/clock, perception,
//! odom, cmd_vel, watchdog), lockstep (the DDS trajectory equals the in-process one) and the
//! bridge nodes (`eslas_input_abstractor`, `eslas_effort_to_twist`).
//!
//! The Python interpreter is `eslas_runtime::test_support::python` (`$ESLAS_PYTHON`, else
//! `.venv/bin/python`, else the one `launch_scripts/setup_venv.sh` prints). Every DDS
//! process runs inside a private network namespace: if this test is not already in one (run
//! it as `/work/shared/bin/isolated cargo test -p eslas_sim`), it wraps the peers with the
//! `isolated` script (`$ESLAS_ISOLATED`, or `shared/bin/isolated` next to the repository)
//! and fails rather than open DDS on a real network. The one exception is
//! launch_scripts/test.sh's loopback-only fallback (ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
//! and a CYCLONEDDS_URI restricted to `lo`), used where namespaces are not permitted.

use eslas_msgs::MotorEffort;
use eslas_runtime::test_support::python;
use eslas_sim::{World, WorldConfig};
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The command prefix that puts a process into a private network namespace.
fn isolation() -> Vec<String> {
    if eslas_runtime::isolation::in_private_netns() {
        return vec![];
    }
    // launch_scripts/test.sh's fallback where namespaces are not permitted: loopback-only
    // discovery for both stacks.
    let localhost = std::env::var("ROS_AUTOMATIC_DISCOVERY_RANGE").is_ok_and(|v| v == "LOCALHOST");
    if localhost && std::env::var("CYCLONEDDS_URI").is_ok_and(|v| v.contains("\"lo\"")) {
        return vec![];
    }
    let candidates = [
        std::env::var("ESLAS_ISOLATED").ok().map(PathBuf::from),
        Some(repo().join("../shared/bin/isolated")),
        Some(PathBuf::from(eslas_runtime::isolation::ISOLATED)),
    ];
    for c in candidates.into_iter().flatten() {
        if c.exists() {
            return vec![c.display().to_string()];
        }
    }
    panic!("not in a private network namespace and no `isolated` script found: run under /work/shared/bin/isolated");
}

/// The parameter file config/ctf.yaml.
fn ctf_yaml() -> PathBuf {
    repo().join("config/ctf.yaml")
}

/// [`run_peer`] of a peer that starts `eslas_sim` itself: its arguments are the sim's
/// binary, config/ctf.yaml and `more`.
fn run_sim_peer(script: &str, domain: u32, more: &[&str]) -> String {
    let params = ctf_yaml().display().to_string();
    let mut args = vec![env!("CARGO_BIN_EXE_eslas_sim"), params.as_str()];
    args.extend_from_slice(more);
    run_peer(script, domain, &args)
}

/// Runs a Python peer on DDS domain `domain` (each test has its own, so that tests running
/// in parallel in one namespace do not hear each other).
fn run_peer(script: &str, domain: u32, args: &[&str]) -> String {
    let mut cmd = isolation();
    cmd.push(python().display().to_string());
    cmd.push(
        repo()
            .join("sim_bridge/tests")
            .join(script)
            .display()
            .to_string(),
    );
    cmd.extend(args.iter().map(|s| s.to_string()));
    let out = Command::new(&cmd[0])
        .args(&cmd[1..])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .output()
        .expect("run the peer");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{script} failed:\n{stdout}\n--- stderr ---\n{}",
        &stderr[stderr.len().saturating_sub(4000)..]
    );
    stdout
}

#[test]
fn free_running_sim_talks_to_cyclonedds() {
    let out = run_sim_peer("interop_sim.py", 41, &[]);
    assert!(out.contains("INTEROP OK"), "{out}");
}

#[test]
fn bridge_nodes_talk_to_cyclonedds() {
    let out = run_peer(
        "interop_bridge.py",
        43,
        &[
            env!("CARGO_BIN_EXE_eslas_input_abstractor"),
            env!("CARGO_BIN_EXE_eslas_effort_to_twist"),
        ],
    );
    assert!(out.contains("INTEROP OK"), "{out}");
}

#[test]
fn sim_ground_truth_through_the_input_abstractor() {
    let out = run_peer(
        "interop_chain.py",
        44,
        &[
            env!("CARGO_BIN_EXE_eslas_sim"),
            env!("CARGO_BIN_EXE_eslas_input_abstractor"),
            &ctf_yaml().display().to_string(),
        ],
    );
    assert!(out.contains("INTEROP OK"), "{out}");
}

/// The reset service over DDS (server: eslas_sim, client: eslas_sim_reset, both on
/// ros2-client): the call is answered and the RESET EpisodeEvent arrives.
#[test]
fn reset_service_ends_the_episode() {
    let params = ctf_yaml();
    let script = format!(
        "{sim} --ros-args --params-file {p} & sim=$!; sleep 1; {reset} --ros-args -p timeout_s:=20.0; rc=$?; kill $sim; wait $sim; exit $rc",
        sim = env!("CARGO_BIN_EXE_eslas_sim"),
        reset = env!("CARGO_BIN_EXE_eslas_sim_reset"),
        p = params.display()
    );
    let mut cmd = isolation();
    cmd.extend(["bash".to_string(), "-c".to_string(), script]);
    let out = Command::new(&cmd[0])
        .args(&cmd[1..])
        .env("ROS_DOMAIN_ID", "45")
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        &stderr[stderr.len().saturating_sub(3000)..]
    );
    assert!(
        stdout.contains("reset: episode 0 ended at tick"),
        "{stdout}"
    );
}

/// The effort the lockstep peer sends for tick k (the Python script computes the same).
fn scripted_effort(k: u64) -> Vec<f64> {
    vec![
        ((k * 37) % 201) as f64 - 100.0,
        ((k * 91) % 201) as f64 - 100.0,
    ]
}

#[test]
fn lockstep_sim_over_dds_equals_in_process() {
    let ticks = 60u64;
    let out = run_sim_peer("interop_lockstep.py", 42, &[&ticks.to_string()]);
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("FINAL "))
        .unwrap_or_else(|| panic!("no FINAL line in {out}"));
    let v: Vec<f64> = line
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(v.len(), 4, "{line}");
    // The same world (ctf.yaml) stepped in-process with the same efforts.
    let mut world = World::new(WorldConfig::from_params_file(&ctf_yaml()).unwrap()).unwrap();
    let mut perceptions = Vec::new();
    for k in 0..ticks {
        perceptions.push(world.perception());
        world.step(&MotorEffort {
            tick: k,
            effort: scripted_effort(k),
            ..Default::default()
        });
    }
    let p = world.perception();
    let r = world.robot_pose();
    assert_eq!(v[0] as u64, ticks);
    assert_eq!(v[1], r.x_m, "x over DDS {} vs in-process {}", v[1], r.x_m);
    assert_eq!(v[2], r.y_m);
    assert_eq!(
        v[3],
        p.get("goal", "distance").unwrap(),
        "perception of tick {ticks} differs"
    );
}

/// Issue #32, items 1-3, against Cyclone DDS (`interop_habits.py`): `/reset` and the
/// parameter services answer both request layouts; the parameters show effective values
/// (the default `aux_period_ticks` = 1), descriptions and `read_only`; `real_time_factor` is
/// settable (the sim then runs at the new factor) and a bad value is refused with a reason;
/// `/clock` has one type on the whole graph and the sim logs no ERROR line.
#[test]
fn sim_services_parameters_and_clock_as_ros2_expects() {
    let out = run_sim_peer("interop_habits.py", 46, &[]);
    let v: serde_json::Value = serde_json::from_str(out.lines().last().unwrap_or("")).unwrap();
    for layout in ["cyclone", "plain"] {
        assert_eq!(v[layout]["reset"], true, "{layout}: {v}");
        assert!(v[layout]["list"]
            .as_array()
            .unwrap()
            .iter()
            .any(|n| n == "real_time_factor"));
    }
    let c = &v["cyclone"];
    assert_eq!(
        c["get"]["aux_period_ticks"], 1,
        "default shown as its value: {v}"
    );
    assert_eq!(c["types"]["aux_period_ticks"], 2, "integer: {v}");
    let aux = &c["describe"]["aux_period_ticks"];
    assert_eq!(aux["read_only"], true, "{v}");
    assert!(
        aux["description"].as_str().unwrap().contains("ticks"),
        "{v}"
    );
    assert_eq!(c["describe"]["real_time_factor"]["read_only"], false, "{v}");
    let set = c["set"].as_array().unwrap();
    assert_eq!(set[0]["successful"], true, "{v}");
    assert_eq!(set[1]["successful"], false, "{v}");
    assert!(
        set[1]["reason"].as_str().unwrap().contains("read-only"),
        "{v}"
    );
    assert_eq!(set[2]["successful"], false, "{v}");
    assert_eq!(c["get_after_set"]["real_time_factor"], 4.0, "{v}");
    let fast = v["rtf_after_set"].as_f64().unwrap();
    assert!(
        (3.0..5.0).contains(&fast),
        "sim at {fast}x after real_time_factor:=4: {v}"
    );
    assert_eq!(v["plain"]["set"][0]["successful"], true, "{v}");
    let slow = v["rtf_after_reset_to_1"].as_f64().unwrap();
    assert!(
        (0.7..1.3).contains(&slow),
        "sim at {slow}x after real_time_factor:=1: {v}"
    );
    // at least one reset per layout: the client resends a request it got no reply to
    // within 0.5 s (requests are volatile), so a loaded machine may see more
    assert!(
        v["reset_logged"].as_u64().is_some_and(|n| n >= 2),
        "a reset per layout: {v}"
    );
    // item 3: one /clock type, no ERROR line at start-up (or later)
    let endpoints = v["clock_endpoints"].as_array().unwrap();
    assert!(endpoints.iter().any(|e| e[0] == "writer"), "{v}");
    for e in endpoints {
        assert_eq!(
            e[1], "rosgraph_msgs::msg::dds_::Clock_",
            "a second /clock type: {v}"
        );
    }
    assert_eq!(v["error_lines"], serde_json::json!([]), "{v}");
    // item 5 over DDS: markers of the world, the robot's at its ground-truth pose
    assert!(v["markers_matched"].as_u64().unwrap() >= 1, "{v}");
    assert_eq!(
        v["marker_namespaces"],
        serde_json::json!(["goal", "pucks", "robot", "skill", "walls"]),
        "{v}"
    );
    assert_eq!(v["sim_exit"], 0, "{v}");
}
