//! The `eslas_amaf` node binary refuses a bad configuration at start-up (exit code 1),
//! naming the parameter, where it was set and what is allowed; an unknown name is a
//! warning and the node runs.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use eslas_runtime::test_support::{self, assert_exit, ctf_yaml, isolated_here};

/// The node's exit code and stderr, started with config/ctf.yaml and `extra` and stopped
/// (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(extra: &[&str]) -> (Option<i32>, String) {
    test_support::run_briefly(env!("CARGO_BIN_EXE_eslas_amaf"), &ctf_yaml(), 67, extra)
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !isolated_here("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    assert_exit(
        run_briefly(&["-p", "search.horizon_ticks:=long"]),
        1,
        &["parameter 'search.horizon_ticks' (command line): found string \"long\"; allowed: an integer"],
    );
    // an unknown enum variant: the variants allowed
    assert_exit(
        run_briefly(&["-p", "complex_steps.carried_target_lost.then:=give_up"]),
        1,
        &[
            "'complex_steps.carried_target_lost.then' (command line)",
            "one of 'step_back', 'restart', 'fail'",
        ],
    );
    // out of range: the parameter, where it was set and the range
    assert_exit(
        run_briefly(&["-p", "dof:=0"]),
        1,
        &["parameter 'dof' (command line): found 0; allowed: an integer in 1..=16"],
    );
    // an unknown name is a warning: the node runs and stops cleanly
    assert_exit(
        run_briefly(&["-p", "search.horizon_tick:=5"]),
        0,
        &["'search.horizon_tick'", "not used"],
    );
}
