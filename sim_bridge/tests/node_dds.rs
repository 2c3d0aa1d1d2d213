//! The node binaries of this crate (`eslas_sim`, `eslas_effort_to_twist`,
//! `eslas_input_abstractor`, `eslas_sim_reset`) refuse a bad configuration: they do not start (exit code 1)
//! and name the parameter, where it was set and what is allowed; an unknown name is a
//! warning and the node runs.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use eslas_runtime::{isolation, test_support};
use std::path::PathBuf;

/// Runs the test `name` of this binary under `isolated` when not isolated yet. Returns true
/// when the caller should go on (already isolated).
fn ensure_isolated(name: &str) -> bool {
    isolation::ensure_isolated(name).unwrap() == isolation::Isolation::Here
}

/// The sim node's exit code and stderr, started on config/ctf.yaml with `extra` and
/// stopped (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec!["-p", "real_time_factor:=off"];
    args.extend_from_slice(extra);
    run_bin_briefly(env!("CARGO_BIN_EXE_eslas_sim"), domain, &args)
}

/// [`run_briefly`] for the binary `exe`.
fn run_bin_briefly(exe: &str, domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    let params_file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../config/ctf.yaml");
    test_support::run_briefly(exe, &params_file, domain, extra)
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

#[test]
fn the_bridge_nodes_refuse_bad_parameters_the_same_way() {
    if !ensure_isolated("the_bridge_nodes_refuse_bad_parameters_the_same_way") {
        return;
    }
    let twist = env!("CARGO_BIN_EXE_eslas_effort_to_twist");
    let (code, err) = run_bin_briefly(twist, 67, &["-p", "stop_after_s:=0.0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "configuration: parameter 'stop_after_s' (command line): found 0; allowed: a \
             finite double > 0, or 'off'"
        ),
        "{err}"
    );
    let (code, err) = run_bin_briefly(twist, 67, &["-p", "max_speed_mps:=fast"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'max_speed_mps' (command line)") && err.contains("a double"),
        "{err}"
    );
    let (code, err) = run_bin_briefly(
        twist,
        67,
        &["-p", "stop_after_s:=off", "-p", "stop_after:=1.0"],
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("'stop_after'") && err.contains("not used"),
        "{err}"
    );
    let abstractor = env!("CARGO_BIN_EXE_eslas_input_abstractor");
    let (code, err) = run_bin_briefly(abstractor, 67, &["-p", "object_topics:=[goal_pose]"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'object_topics' (command line)") && err.contains("one topic per object"),
        "{err}"
    );
    let (code, err) = run_bin_briefly(abstractor, 67, &["-p", "max_age_s:=-1.0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'max_age_s' (command line)") && err.contains("> 0, or 'off'"),
        "{err}"
    );
    let (code, err) = run_bin_briefly(abstractor, 67, &["-p", "frame_id:=off", "-p", "frame:=map"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("'frame'") && err.contains("not used"), "{err}");
    let reset = env!("CARGO_BIN_EXE_eslas_sim_reset");
    let (code, err) = run_bin_briefly(reset, 67, &["-p", "timeout_s:=-1.0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("configuration: parameter 'timeout_s' (command line): found -1"),
        "{err}"
    );
}
