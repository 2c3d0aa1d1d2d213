//! The `eslas_amaf` node binary refuses a bad configuration at start-up (exit code 1),
//! naming the parameter, where it was set and what is allowed; an unknown name is a
//! warning and the node runs.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use std::path::PathBuf;

use eslas_runtime::{isolation, test_support};

/// Runs the test `name` of this binary under `isolated` when not isolated yet. Returns true
/// when the caller should go on (already isolated).
fn ensure_isolated(name: &str) -> bool {
    isolation::ensure_isolated(name).unwrap() == isolation::Isolation::Here
}

/// The node's exit code and stderr, started with config/ctf.yaml and `extra` and stopped
/// (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(extra: &[&str]) -> (Option<i32>, String) {
    test_support::run_briefly(
        env!("CARGO_BIN_EXE_eslas_amaf"),
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../config/ctf.yaml"),
        67,
        extra,
    )
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !ensure_isolated("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    let (code, err) = run_briefly(&["-p", "search.horizon_ticks:=long"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains(
            "parameter 'search.horizon_ticks' (command line): found string \"long\"; allowed: an integer"
        ),
        "{err}"
    );
    // an unknown enum variant: the variants allowed
    let (code, err) = run_briefly(&["-p", "complex_steps.carried_target_lost.then:=give_up"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("'complex_steps.carried_target_lost.then' (command line)")
            && err.contains("one of 'step_back', 'restart', 'fail'"),
        "{err}"
    );
    // out of range: the parameter, where it was set and the range
    let (code, err) = run_briefly(&["-p", "dof:=0"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.contains("parameter 'dof' (command line): found 0; allowed: an integer in 1..=16"),
        "{err}"
    );
    // an unknown name is a warning: the node runs and stops cleanly
    let (code, err) = run_briefly(&["-p", "search.horizon_tick:=5"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("'search.horizon_tick'") && err.contains("not used"),
        "{err}"
    );
}
