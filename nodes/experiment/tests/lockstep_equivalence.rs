//! The main job's equivalence guarantee: for one seed, the four-process lockstep run over
//! DDS (launch_scripts/ctf.sh: eslas_sim, eslas_motivation, eslas_strategy, eslas_amaf as
//! eslas_ctf's binary eslas_amaf_ctf, and eslas_monitor recording the pushes) and the in-process composition of the same cores
//! (eslas_experiment) give the same push times, to the bit.
//!
//! The same holds with a hostile peer: an independent Cyclone DDS participant
//! (`tests/python/chaos_peer.py`) publishing malformed, future-tick, forged current-tick
//! and flood messages on every tick topic during the run changes no push time and no
//! effort; every node counts what it dropped (`logs/*.drops.json`, summary.json).
//!
//! The DDS processes run in a private network namespace (ctf.sh --isolated, or the test
//! runner's own namespace).

use eslas_experiment::config::load_layer_configs;
use eslas_experiment::pipeline::{run_experiment, Condition, EslasCores, ExperimentParams};
use eslas_experiment::summary::EffortDigest;
use eslas_msgs::EpisodeEvent;
use eslas_runtime::test_support;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const PUSHES: u32 = 3;
const SEED: u64 = 3;
/// A short episode timeout bounds the test's run time: a push that times out is a push too.
const TIMEOUT_S: f64 = 40.0;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// target/<profile>, where cargo put this test and the workspace's node binaries.
fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps")
        .to_path_buf()
}

fn push_times_from_csv(path: &Path) -> Vec<f64> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let headers = r.headers().expect("csv header").clone();
    let col = headers
        .iter()
        .position(|h| h == "push_time_s")
        .expect("push_time_s column");
    r.records()
        .map(|rec| {
            rec.expect("csv row")[col]
                .parse::<f64>()
                .expect("push time")
        })
        .collect()
}

#[test]
fn four_process_lockstep_run_equals_in_process_run_learning() {
    equivalence(Condition::Learning, None);
}

#[test]
fn four_process_lockstep_run_equals_in_process_run_manual() {
    equivalence(Condition::Manual, None);
}

#[test]
fn a_hostile_peer_neither_stalls_nor_steers_the_lockstep_run() {
    equivalence(Condition::Learning, Some(13));
}

/// Every node's drop counts of the run: node -> topic (without a leading '/') -> reason -> count.
type Drops = std::collections::BTreeMap<
    String,
    std::collections::BTreeMap<String, std::collections::BTreeMap<String, u64>>,
>;

fn read_drops(logs: &Path) -> Drops {
    let mut all = Drops::new();
    for entry in std::fs::read_dir(logs).expect("logs/") {
        let path = entry.expect("dir entry").path();
        if !path.to_string_lossy().ends_with(".drops.json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("drops file");
        let v: serde_json::Value = serde_json::from_str(&text).expect("drops json");
        let node = v["node"].as_str().expect("node").to_string();
        let topics = all.entry(node).or_default();
        for (t, reasons) in v["topics"].as_object().expect("topics") {
            let r = topics
                .entry(t.trim_start_matches('/').to_string())
                .or_default();
            for (reason, n) in reasons.as_object().expect("reasons") {
                *r.entry(reason.clone()).or_default() += n.as_u64().expect("count");
            }
        }
    }
    all
}

fn equivalence(condition: Condition, hostile_domain: Option<u16>) {
    let record = hostile_domain.is_none();
    let bins = bin_dir();
    for b in [
        "eslas_sim",
        "eslas_motivation",
        "eslas_strategy",
        "eslas_amaf_ctf",
        "eslas_monitor",
    ] {
        assert!(
            bins.join(b).exists(),
            "{} missing: build the workspace's binaries first (cargo test --workspace builds them)",
            bins.join(b).display()
        );
    }
    let out = std::env::temp_dir().join(format!(
        "eslas_equivalence_{}{}_{}",
        condition.name(),
        if hostile_domain.is_some() {
            "_hostile"
        } else {
            ""
        },
        std::process::id()
    ));
    let domain = match (hostile_domain, condition) {
        (Some(d), _) => d.to_string(),
        (None, Condition::Manual) => "12".to_string(),
        (None, _) => "11".to_string(),
    };
    let peer = hostile_domain.map(|d| {
        Command::new(test_support::python())
            .arg(root().join("nodes/experiment/tests/python/chaos_peer.py"))
            .args(["--domain", &d.to_string(), "--after", "30"])
            .stdout(Stdio::piped())
            .spawn()
            .expect("start chaos_peer.py (python with cyclonedds: launch_scripts/setup_venv.sh)")
    });
    let _ = std::fs::remove_dir_all(&out);
    let mut child = Command::new("bash")
        .arg(root().join("launch_scripts/ctf.sh"))
        .args(["--isolated", "--no-build"])
        // the runs without a hostile peer record ctf.mcap, whose markers are checked below
        // (issue #32, item 5)
        .args(if record {
            &[][..]
        } else {
            &["--no-record"][..]
        })
        .args(if condition == Condition::Manual {
            &["--manual"][..]
        } else {
            &[][..]
        })
        .arg("--bin-dir")
        .arg(&bins)
        .args(["--pushes", &PUSHES.to_string(), "--seed", &SEED.to_string()])
        .arg("--out")
        .arg(&out)
        .args(["--set", &format!("episode_timeout_s:={TIMEOUT_S}")])
        // Its own DDS domain: the tests of this file run in parallel, and under the test
        // runner they share one network namespace.
        .env("ROS_DOMAIN_ID", &domain)
        .stdin(Stdio::null())
        .spawn()
        .expect("start ctf.sh");
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait ctf.sh") {
            break s;
        }
        if t0.elapsed() > Duration::from_secs(600) {
            let _ = child.kill();
            panic!("ctf.sh did not finish {PUSHES} pushes within 600 s");
        }
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(status.success(), "ctf.sh failed: {status}");
    let dds = push_times_from_csv(&out.join("pushes.csv"));
    let mut cfg = load_layer_configs(&root().join("config/ctf.yaml")).expect("config/ctf.yaml");
    cfg.world.episode_timeout_s = TIMEOUT_S;
    let params = ExperimentParams {
        condition,
        pushes: PUSHES,
        max_sim_s: 1e9,
        sample_period_s: 50.0,
        changes: Vec::new(),
    };
    let inproc: Vec<f64> = run_experiment(&cfg, &params, 0, SEED)
        .expect("in-process run")
        .pushes
        .iter()
        .map(|p| p.push_time_s)
        .collect();

    assert_eq!(dds.len(), PUSHES as usize, "DDS run recorded {dds:?}");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&dds),
        bits(&inproc),
        "push times over DDS {dds:?} vs in-process {inproc:?}"
    );

    // Stronger than the push times: every motor effort of every tick, bit for bit.
    let text = std::fs::read_to_string(out.join("effort_digest.json")).expect("effort_digest.json");
    let dds_digest: EffortDigest = serde_json::from_str(&text).expect("digest json");
    assert!(
        !dds_digest.gap,
        "the monitor missed an effort: {dds_digest:?}"
    );
    let mut seeded = cfg.seeded(SEED);
    seeded.apply_condition(condition);
    let mut cores = EslasCores::new(&seeded).expect("cores");
    let mut digest = EffortDigest::default();
    let mut pushes = 0;
    while pushes < PUSHES {
        let t = cores.tick();
        digest.push(t.amaf.effort.tick, &t.amaf.effort.effort);
        pushes += t
            .events
            .iter()
            .filter(|e| e.outcome != EpisodeEvent::RESET)
            .count() as u32;
    }
    assert!(
        digest.efforts > 100,
        "too short a run to compare: {digest:?}"
    );
    assert_eq!(
        dds_digest, digest,
        "motor efforts over DDS differ from the in-process run"
    );
    if record {
        check_run_markers(&out.join("ctf.mcap"));
    }
    if let Some(peer) = peer {
        let got = peer.wait_with_output().expect("chaos_peer.py");
        assert!(got.status.success(), "chaos_peer.py failed: {}", got.status);
        let report: serde_json::Value =
            serde_json::from_slice(&got.stdout).expect("chaos_peer.py's JSON");
        let drops = read_drops(&out.join("logs"));
        // The figures: what the peer sent and what each node dropped and counted.
        eprintln!("hostile peer: {report}");
        for (node, topics) in &drops {
            eprintln!("  {node}: {topics:?}");
        }
        let count = |topic: &str, reason: &str| -> u64 {
            drops
                .values()
                .filter_map(|t| t.get(topic))
                .filter_map(|r| r.get(reason))
                .sum()
        };
        for topic in [
            "perception",
            "motivation",
            "strategy_state",
            "skill_command",
            "skill_status",
            "motor_effort",
            "episode_event",
        ] {
            // Each subscriber counts what reached it; a reader's DDS history (keep-last 16)
            // may lose some of a flood before the node sees them.
            let malformed = count(topic, "invalid") + count(topic, "undecodable");
            assert!(
                malformed >= 2,
                "{topic}: the malformed samples not counted: {drops:?}"
            );
            let ignored = ["future_tick", "foreign_writer", "stale", "duplicate"]
                .iter()
                .map(|r| count(topic, r))
                .sum::<u64>();
            assert!(
                ignored >= 500,
                "{topic}: the forged ticks and the flood not counted: {drops:?}"
            );
        }
        assert!(
            count("clock", "undecodable") >= 1,
            "a Twist as /clock not counted: {drops:?}"
        );
    }

    let _ = std::fs::remove_dir_all(&out);
}

/// Issue #32, item 5, in a lockstep run over DDS: the `/markers` eslas_sim published and
/// eslas_monitor recorded in ctf.mcap decode alike in `mcap` + `mcap-ros2-support` and
/// `rosbags`, the robot's marker is at the recorded ground truth of its stamp, and the
/// text above the robot names the skill AMAF ran (`tests/python/check_run_markers.py`).
fn check_run_markers(mcap: &Path) {
    let out = Command::new(test_support::python())
        .arg(root().join("nodes/experiment/tests/python/check_run_markers.py"))
        .arg(mcap)
        .output()
        .expect("check_run_markers.py");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).expect("JSON report");
    eprintln!("markers in ctf.mcap: {v}");
    let arrays = v["arrays"].as_u64().unwrap_or(0);
    assert!(arrays >= 20, "{v}");
    assert!(v["compared"].as_u64().unwrap_or(0) * 2 >= arrays, "{v}");
    let named: u64 = v["texts"]
        .as_object()
        .map_or(0, |t| t.values().filter_map(|n| n.as_u64()).sum());
    assert!(
        named * 2 >= arrays,
        "the running skill named in too few arrays: {v}"
    );
}
