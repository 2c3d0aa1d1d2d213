//! The `eslas_sim` node binary refuses a bad configuration: it does not start (exit code 1)
//! and names the parameter, where it was set and what is allowed; an unknown name is a
//! warning and the node runs.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use eslas_runtime::isolation;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

/// Runs the test `name` of this binary under `isolated` when not isolated yet. Returns true
/// when the caller should go on (already isolated).
fn ensure_isolated(name: &str) -> bool {
    isolation::ensure_isolated(name).unwrap() == isolation::Isolation::Here
}

/// The node's exit code and stderr, started on config/ctf.yaml with `extra` and stopped
/// (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    let child = Command::new(env!("CARGO_BIN_EXE_eslas_sim"))
        .args(["--ros-args", "--params-file"])
        .arg(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../config/ctf.yaml"))
        .args(["-p", "use_sim_time:=false", "-p", "real_time_factor:=off"])
        .args(extra)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !ensure_isolated("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    let (code, err) = run_briefly(66, &["-p", "robot_start_random:=1"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "configuration: parameter 'robot_start_random' (command line): found integer 1; \
             allowed: a bool"
        ),
        "{err}"
    );
    // out of range: the parameter, where it was set and the range
    let (code, err) = run_briefly(66, &["-p", "puck_count:=0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'puck_count' (command line)") && err.contains("1..=64"),
        "{err}"
    );
    let (code, err) = run_briefly(66, &["-p", "aux_period_ticks:=0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'aux_period_ticks'") && err.contains(">= 1"),
        "{err}"
    );
    // an unknown name is a warning: the node runs and stops cleanly
    let (code, err) = run_briefly(66, &["-p", "puck_counts:=2"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("'puck_counts'") && err.contains("not used"),
        "{err}"
    );
}
