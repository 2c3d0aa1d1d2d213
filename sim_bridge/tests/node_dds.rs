//! The node binaries of this crate (`eslas_sim`, `eslas_effort_to_twist`,
//! `eslas_input_abstractor`, `eslas_sim_reset`) refuse a bad configuration: they do not start (exit code 1)
//! and name the parameter, where it was set and what is allowed; an unknown name is a
//! warning and the node runs.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use eslas_runtime::test_support::{self, assert_exit, ctf_yaml, isolated_here};

/// The sim node's exit code and stderr, started on config/ctf.yaml with `extra` and
/// stopped (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    let mut args = vec!["-p", "real_time_factor:=off"];
    args.extend_from_slice(extra);
    run_bin_briefly(env!("CARGO_BIN_EXE_eslas_sim"), domain, &args)
}

/// [`run_briefly`] for the binary `exe`.
fn run_bin_briefly(exe: &str, domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    test_support::run_briefly(exe, &ctf_yaml(), domain, extra)
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !isolated_here("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    assert_exit(
        run_briefly(66, &["-p", "robot_start_random:=1"]),
        1,
        &[
            "configuration: parameter 'robot_start_random' (command line): found integer 1; \
             allowed: a bool",
        ],
    );
    // out of range: the parameter, where it was set and the range
    assert_exit(
        run_briefly(66, &["-p", "puck_count:=0"]),
        1,
        &["'puck_count' (command line)", "1..=64"],
    );
    assert_exit(
        run_briefly(66, &["-p", "aux_period_ticks:=0"]),
        1,
        &["'aux_period_ticks'", ">= 1"],
    );
    // an unknown name is a warning: the node runs and stops cleanly
    assert_exit(
        run_briefly(66, &["-p", "puck_counts:=2"]),
        0,
        &["'puck_counts'", "not used"],
    );
}

#[test]
fn the_bridge_nodes_refuse_bad_parameters_the_same_way() {
    if !isolated_here("the_bridge_nodes_refuse_bad_parameters_the_same_way") {
        return;
    }
    let twist = env!("CARGO_BIN_EXE_eslas_effort_to_twist");
    assert_exit(
        run_bin_briefly(twist, 67, &["-p", "stop_after_s:=0.0"]),
        1,
        &[
            "configuration: parameter 'stop_after_s' (command line): found 0; allowed: a \
             finite double > 0, or 'off'",
        ],
    );
    assert_exit(
        run_bin_briefly(twist, 67, &["-p", "max_speed_mps:=fast"]),
        1,
        &["'max_speed_mps' (command line)", "a double"],
    );
    assert_exit(
        run_bin_briefly(
            twist,
            67,
            &["-p", "stop_after_s:=off", "-p", "stop_after:=1.0"],
        ),
        0,
        &["'stop_after'", "not used"],
    );
    let abstractor = env!("CARGO_BIN_EXE_eslas_input_abstractor");
    assert_exit(
        run_bin_briefly(abstractor, 67, &["-p", "object_topics:=[goal_pose]"]),
        1,
        &["'object_topics' (command line)", "one topic per object"],
    );
    assert_exit(
        run_bin_briefly(abstractor, 67, &["-p", "max_age_s:=-1.0"]),
        1,
        &["'max_age_s' (command line)", "> 0, or 'off'"],
    );
    assert_exit(
        run_bin_briefly(abstractor, 67, &["-p", "frame_id:=off", "-p", "frame:=map"]),
        0,
        &["'frame'", "not used"],
    );
    let reset = env!("CARGO_BIN_EXE_eslas_sim_reset");
    assert_exit(
        run_bin_briefly(reset, 67, &["-p", "timeout_s:=-1.0"]),
        1,
        &["configuration: parameter 'timeout_s' (command line): found -1"],
    );
}
