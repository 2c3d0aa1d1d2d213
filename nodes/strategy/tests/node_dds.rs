//! The `eslas_strategy` node binary over DDS in lockstep mode: every tick answered once,
//! exactly like the in-process core, waiting for the catalog a status names.
//!
//! This test opens DDS participants, so it must run in a private network namespace;
//! outside one it re-runs itself under `/work/shared/bin/isolated` (skipped, saying so,
//! when that tool is absent).

use std::process::{Child, Stdio};
use std::time::Duration;

use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{
    DriveState, Motivation, Perception, PerceptionTuple, SkillCatalog, SkillCommand,
    SkillDefinition, SkillStatus, StrategyState,
};
use eslas_runtime::test_support::{
    self, answer_timeout, assert_exit, assert_no_more, ctf_yaml, isolated_here, next, stop_node,
};
use eslas_runtime::Qos;
use eslas_strategy::{StrategyCore, StrategyInput};

fn start_node(domain: u16, extra: &[&str]) -> Child {
    let exe = env!("CARGO_BIN_EXE_eslas_strategy");
    test_support::start_node(exe, &ctf_yaml(), domain, extra, Stdio::inherit())
}

/// The node's exit code and stderr, started with config/ctf.yaml and `extra` and stopped
/// (SIGINT) after 1.5 s when it did not exit by itself.
fn run_briefly(domain: u16, extra: &[&str]) -> (Option<i32>, String) {
    run_briefly_with(&ctf_yaml(), domain, extra)
}

/// [`run_briefly`] with the parameter file `params_file`.
fn run_briefly_with(
    params_file: &std::path::Path,
    domain: u16,
    extra: &[&str],
) -> (Option<i32>, String) {
    test_support::run_briefly(
        env!("CARGO_BIN_EXE_eslas_strategy"),
        params_file,
        domain,
        extra,
    )
}

#[test]
fn bad_parameters_stop_the_node_and_unknown_ones_are_warnings() {
    if !isolated_here("bad_parameters_stop_the_node_and_unknown_ones_are_warnings") {
        return;
    }
    // wrong type: the parameter, where it was set and the type allowed
    assert_exit(
        run_briefly(65, &["-p", "commitment.max_s:=long"]),
        1,
        &["parameter 'commitment.max_s' (command line): found string \"long\"; allowed: a double"],
    );
    assert_exit(
        run_briefly(65, &["-p", "train_offer:=sometimes"]),
        1,
        &["one of 'always', 'until_skill'"],
    );
    // out of range: the parameter and the range
    assert_exit(
        run_briefly(65, &["-p", "theta_f:=0.7"]),
        1,
        &["'theta_f' (command line)", "theta_f < 1/2"],
    );
    // an unknown name is a warning: the node runs and stops cleanly
    assert_exit(
        run_briefly(65, &["-p", "commitment.max_ss:=1.0"]),
        0,
        &["'commitment.max_ss'", "not used"],
    );
}

#[test]
fn a_training_commitment_shorter_than_amafs_longest_trial_stops_the_node() {
    if !isolated_here("a_training_commitment_shorter_than_amafs_longest_trial_stops_the_node") {
        return;
    }
    let text = std::fs::read_to_string(ctf_yaml()).unwrap();
    let line_of = |prefix: &str| {
        text.lines()
            .position(|l| l.trim_start().starts_with(prefix))
            .unwrap()
            + 1
    };
    let (train, ticks, dt) = (
        line_of("max_s: 45.0"),
        line_of("max_ticks:"),
        line_of("dt_s:"),
    );
    assert!(text.contains("        max_s: 45.0 "));
    let dir = tempfile::tempdir().unwrap();
    let short = dir.path().join("short.yaml");
    std::fs::write(
        &short,
        text.replace("        max_s: 45.0 ", "        max_s: 40.0 "),
    )
    .unwrap();
    let at = |line: usize| format!("({}:{line})", short.display());
    assert_exit(
        run_briefly_with(&short, 66, &[]),
        1,
        &[
            &format!("'eslas_strategy: commitment.train.max_s' {}", at(train)),
            &format!("'eslas_amaf: trials.max_ticks' {}", at(ticks)),
            &format!("'eslas_sim: dt_s' {}", at(dt)),
            "400 x 0.1 s = 40 s",
        ],
    );
    // without the eslas_amaf section there is nothing to check: the node runs
    let start = text.find("\neslas_amaf:").unwrap();
    let end = text[start + 1..]
        .find("\n# ---")
        .map_or(text.len(), |e| start + 1 + e);
    let no_amaf = dir.path().join("no_amaf.yaml");
    let cut = format!("{}{}", &text[..start], &text[end..]);
    assert!(!cut.contains("\n      max_ticks:"), "{cut}");
    std::fs::write(
        &no_amaf,
        cut.replace("        max_s: 45.0 ", "        max_s: 40.0 "),
    )
    .unwrap();
    assert_exit(run_briefly_with(&no_amaf, 66, &[]), 0, &[]);
}

fn perception(tick: u64) -> Perception {
    let x = (tick as f64 * 0.37).sin();
    Perception {
        stamp: Time::from_secs_f64(10.0 + 0.5 * tick as f64),
        tick,
        tuples: vec![
            PerceptionTuple::new("goal", "angle", x),
            PerceptionTuple::new("goal", "distance", 3.0 + x),
            PerceptionTuple::new("puck0", "angle", -x),
            PerceptionTuple::new("puck0", "distance", 1.0 + 0.1 * tick as f64),
        ],
    }
}

fn motivation(tick: u64) -> Motivation {
    Motivation {
        stamp: Time::from_secs_f64(10.0 + 0.5 * tick as f64),
        tick,
        drives: vec![DriveState {
            name: "capture_flag".into(),
            mu: 1.0,
            threshold: 0.5,
            reward_lump: if tick % 7 == 6 { 100.0 } else { 0.0 },
            reward_rate: -0.01,
            ..Default::default()
        }],
        selected: 0,
        selected_name: "capture_flag".into(),
        wellbeing: 1.0,
    }
}

fn catalog() -> SkillCatalog {
    SkillCatalog {
        version: 1,
        skills: vec![SkillDefinition {
            id: "push".into(),
            targets: 1,
            default_targets: vec!["puck0".into()],
            ..Default::default()
        }],
        ..Default::default()
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lockstep_answers_every_tick_once_like_the_core() {
    if !isolated_here("lockstep_answers_every_tick_once_like_the_core") {
        return;
    }
    let domain = 73;
    let child = start_node(domain, &["-p", "lockstep:=true"]);
    let node = test_support::peer("strategy_test_peer", domain);
    let pub_p = node
        .publisher::<Perception>("perception", Qos::Lockstep)
        .unwrap();
    let pub_m = node
        .publisher::<Motivation>("motivation", Qos::Lockstep)
        .unwrap();
    let pub_s = node
        .publisher::<SkillStatus>("skill_status", Qos::Lockstep)
        .unwrap();
    let pub_c = node
        .publisher::<SkillCatalog>("skill_catalog", Qos::Latched)
        .unwrap();
    let sub_state = node
        .subscription::<StrategyState>("strategy_state", Qos::Lockstep)
        .unwrap();
    let sub_cmd = node
        .subscription::<SkillCommand>("skill_command", Qos::Lockstep)
        .unwrap();
    // the same configuration as the node: config/ctf.yaml's eslas_strategy section
    let text = std::fs::read_to_string(ctf_yaml()).unwrap();
    let params =
        eslas_runtime::Parameters::from_yaml_str("config/ctf.yaml", &text, "/eslas_strategy")
            .unwrap();
    let cfg = eslas_strategy::params::config_from_parameters(&params).unwrap();
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut status: Option<SkillStatus> = None;
    let mut catalog_for_core: Option<SkillCatalog> = None;
    let mut last_cmd: Option<SkillCommand> = None;
    for tick in 0..30u64 {
        if tick == 3 {
            // the status of tick 3 names catalog 1: the node must wait for it at tick 4
            catalog_for_core = Some(catalog());
        }
        pub_p.publish(perception(tick)).unwrap();
        pub_m.publish(motivation(tick)).unwrap();
        if tick == 6 {
            pub_p.publish(perception(5)).unwrap(); // a repeated tick is not answered again
        }
        if let Some(s) = status.clone() {
            pub_s.publish(s).unwrap();
        }
        if tick == 4 {
            // catalog published after the status that names it
            tokio::time::sleep(Duration::from_millis(300)).await;
            pub_c.publish(catalog()).unwrap();
        }
        let want = core.process(&StrategyInput {
            perception: perception(tick),
            motivation: motivation(tick),
            status: status.clone(),
            catalog: if tick == 4 {
                catalog_for_core.clone()
            } else {
                None
            },
        });
        let got = next(&sub_state, answer_timeout(tick))
            .await
            .unwrap_or_else(|| panic!("no strategy_state for tick {tick}"));
        assert_eq!(got, want.state, "tick {tick}");
        if let Some(c) = want.command {
            let gc = next(&sub_cmd, Duration::from_secs(5))
                .await
                .unwrap_or_else(|| panic!("no command at tick {tick}"));
            assert_eq!(gc, c, "tick {tick}");
            last_cmd = Some(c);
        }
        // the test plays AMAF: the running command ends every 3rd tick
        let c = last_cmd.clone().unwrap();
        status = Some(SkillStatus {
            tick,
            command_id: c.command_id,
            skill_id: c.skill_id.clone(),
            status: if tick % 3 == 2 {
                SkillStatus::SUCCESS
            } else {
                SkillStatus::EXECUTION
            },
            catalog_version: if tick >= 3 { 1 } else { 0 },
            ..Default::default()
        });
    }
    assert_no_more(&sub_state, "state").await;
    assert!(
        core.actions().iter().any(|a| a.skill_id == "push"),
        "the catalog reached the core"
    );
    node.shutdown().await;
    stop_node(child);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn free_running_answers_perceptions_with_the_latest_inputs_and_saves_on_shutdown() {
    if !isolated_here(
        "free_running_answers_perceptions_with_the_latest_inputs_and_saves_on_shutdown",
    ) {
        return;
    }
    let domain = 74;
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("state.json");
    let file_arg = format!("state_file:={}", file.display());
    let child = start_node(domain, &["-p", "lockstep:=false", "-p", &file_arg]);
    let node = test_support::peer("strategy_test_peer2", domain);
    let pub_p = node
        .publisher::<Perception>("perception", Qos::Default)
        .unwrap();
    let pub_m = node
        .publisher::<Motivation>("motivation", Qos::Default)
        .unwrap();
    let sub_state = node
        .subscription::<StrategyState>("strategy_state", Qos::Default)
        .unwrap();
    let mut answers: Vec<StrategyState> = Vec::new();
    let deadline = tokio::time::Instant::now() + Duration::from_secs(30);
    let mut tick = 0u64;
    while answers.len() < 20 && tokio::time::Instant::now() < deadline {
        pub_m.publish(motivation(tick)).unwrap();
        tokio::time::sleep(Duration::from_millis(10)).await;
        pub_p.publish(perception(tick)).unwrap();
        tick += 1;
        while let Some(s) = next(&sub_state, Duration::from_millis(40)).await {
            answers.push(s);
        }
    }
    assert!(answers.len() >= 20, "only {} answers", answers.len());
    for w in answers.windows(2) {
        assert!(w[1].tick > w[0].tick, "in order");
    }
    assert!(answers
        .iter()
        .all(|s| s.drive == "capture_flag" && s.command_id >= 1));
    assert!(
        answers.last().unwrap().experience > 0,
        "it learns: {:?}",
        answers.last()
    );
    node.shutdown().await;
    stop_node(child);
    let core = eslas_strategy::load(eslas_ctf::strategy::config(), &file).unwrap();
    assert!(
        core.strategy("capture_flag").unwrap().experience_len() > 0,
        "saved on shutdown"
    );
}

/// Issue #32, item 2, the node the issue found listing one parameter: `eslas_strategy`
/// started with config/ctf.yaml, as a ROS 2 client on Cyclone DDS sees it
/// (`nodes/runtime/tests/python/service_peer.py`, rmw_cyclonedds_cpp's request layout):
/// every parameter it reads is declared, a default it uses (`theta_o`, not in the file)
/// with its value and a description; what cannot change at run time is `read_only` and a
/// set of it is refused with the reason; `log_level` is settable; a parameter set but not
/// used is warned about and not declared.
#[test]
fn parameters_show_as_rclcpp_shows_them() {
    if !isolated_here("parameters_show_as_rclcpp_shows_them") {
        return;
    }
    let domain = 68;
    let child = test_support::start_node(
        env!("CARGO_BIN_EXE_eslas_strategy"),
        &ctf_yaml(),
        domain,
        &["-p", "commitment.max_ss:=1.0"],
        Stdio::piped(),
    );
    let out = test_support::service_peer()
        .args(["--domain", &domain.to_string(), "--node", "/eslas_strategy"])
        .args([
            "--layout", "cyclone", "--get", "theta_o", "--get", "theta_tv",
        ])
        .args(["--get", "commitment.train.max_s", "--get", "log_level"])
        .args(["--set", "theta_tv=0.3", "--set", "log_level=info"])
        .stderr(Stdio::inherit())
        .output()
        .expect("service_peer.py");
    let (code, err) = test_support::stop_briefly(child);
    assert!(
        out.status.success(),
        "service peer failed; node log:\n{err}"
    );
    assert_eq!(code, Some(0), "{err}");
    let v = test_support::peer_report(&out.stdout);
    let names = test_support::listed_names(&v);
    // every strategy parameter of ctf.yaml, defaults, and the runtime's own
    for n in [
        "lockstep",
        "seed",
        "state_dims",
        "beta_per_s",
        "theta_tv",
        "optimism.visits",
        "commitment.max_s",
        "commitment.train.max_s",
        "train_offer",
        "theta_o",
        "theta_r",
        "use_sim_time",
        "log_level",
    ] {
        assert!(names.contains(&n), "{n} not declared: {names:?}");
    }
    assert!(names.len() > 30, "{} parameters: {names:?}", names.len());
    assert!(!names.contains(&"commitment.max_ss"), "{names:?}");
    assert!(
        err.contains("'commitment.max_ss'") && err.contains("not used"),
        "{err}"
    );
    assert_eq!(v["get"]["theta_tv"], 0.2, "{v}");
    assert_eq!(v["get"]["commitment.train.max_s"], 45.0, "{v}");
    assert!(v["get"]["theta_o"].as_f64().is_some(), "default: {v}");
    for n in ["theta_o", "theta_tv", "commitment.train.max_s"] {
        let d = &v["describe"][n];
        assert_eq!(d["read_only"], true, "{n}: {v}");
        assert!(
            !d["description"]
                .as_str()
                .unwrap()
                .starts_with("no description"),
            "{n}: {v}"
        );
    }
    assert_eq!(v["describe"]["log_level"]["read_only"], false, "{v}");
    let set = v["set"].as_array().unwrap();
    assert_eq!(set[0]["successful"], false, "{v}");
    assert!(
        set[0]["reason"].as_str().unwrap().contains("read-only"),
        "{v}"
    );
    assert_eq!(set[1]["successful"], true, "{v}");
    assert_eq!(v["get_after_set"]["theta_tv"], 0.2, "{v}");
    assert_eq!(v["get_after_set"]["log_level"], "info", "{v}");
}
