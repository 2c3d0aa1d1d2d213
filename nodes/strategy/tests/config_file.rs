//! The `eslas_strategy` section of config/ctf.yaml read the way the node reads it: the CTF
//! state of eslas_ctf and the commitment; a bad value is an error naming the parameter, its
//! file and line and what is allowed, and an unknown name is a warning.

use eslas_runtime::test_support::SectionTest;
use eslas_runtime::ConfigError;
use eslas_strategy::config::{Commitment, TrainCommitment};
use eslas_strategy::params::config_from_parameters;

const CTF_YAML: &str = include_str!("../../../config/ctf.yaml");

/// The node's section of config/ctf.yaml, read the way the node reads it.
const CTF: SectionTest<eslas_strategy::StrategyConfig, ConfigError> = SectionTest::new(
    "config/ctf.yaml",
    CTF_YAML,
    "/eslas_strategy",
    config_from_parameters,
);

#[test]
fn ctf_yaml_section_is_the_ctf_state_with_commitment() {
    let p = CTF.params(CTF_YAML);
    let c = config_from_parameters(&p).unwrap();
    let ctf = eslas_ctf::strategy::config();
    assert_eq!(
        (&c.state_dims, &c.state_scales),
        (&ctf.state_dims, &ctf.state_scales)
    );
    assert_eq!(
        c.commitment,
        Some(Commitment {
            max_s: 30.0,
            lapse_restarts: false,
            train: Some(TrainCommitment { max_s: 45.0 }),
        })
    );
    // the node reads these itself
    assert_eq!(
        p.unused(),
        ["use_sim_time", "lockstep", "state_file", "save_period_s"]
    );
}

#[test]
fn a_wrong_type_names_parameter_file_line_and_type() {
    let e = CTF.error_with("      lapse_restarts: false ", "      lapse_restarts: no ");
    assert!(
        e.contains(&format!(
            "parameter 'commitment.lapse_restarts' (config/ctf.yaml:{}): found string \"no\"; allowed: a bool",
            CTF.line_of("lapse_restarts:")
        )),
        "{e}"
    );
    CTF.assert_error(
        "    tie_order: multi_target_first",
        "    tie_order: random",
        &["one of 'index', 'multi_target_first'"],
    );
    CTF.assert_error(
        "      visits: 40 ",
        "      visits: 40.5 ",
        &[
            &format!(
                "'optimism.visits' (config/ctf.yaml:{})",
                CTF.line_of("visits: 40")
            ),
            "an integer in 0..=",
        ],
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    CTF.assert_error(
        "        max_s: 45.0 ",
        "        max_s: 0.0 ",
        &[
            &format!(
                "parameter 'commitment.train.max_s' (config/ctf.yaml:{})",
                CTF.line_of("max_s: 45.0")
            ),
            "> 0",
        ],
    );
    CTF.assert_error(
        "    theta_f: 0.01 ",
        "    theta_f: 0.6 ",
        &["'theta_f'", "0 < theta_f < 1/2"],
    );
}

#[test]
fn an_unknown_name_is_a_warning_not_an_error() {
    let p = CTF.params(&CTF_YAML.replace("      lapse_restarts:", "      lapse_restart:"));
    let c = config_from_parameters(&p).unwrap();
    assert!(c.commitment.unwrap().lapse_restarts, "the default");
    assert!(
        p.unused().contains(&"commitment.lapse_restart".to_string()),
        "{:?}",
        p.unused()
    );
}

#[test]
fn off_turns_a_commitment_off() {
    let text = CTF_YAML.replace(
        "      train:                   #",
        "      train: off               #",
    );
    let text = text.replace("        max_s: 45.0 ", "");
    let c = config_from_parameters(&CTF.params(&text)).unwrap();
    assert_eq!(c.commitment.unwrap().train, None);
}

#[test]
fn settings_that_can_be_off_take_off_or_a_value_in_range() {
    let c = config_from_parameters(&CTF.params(CTF_YAML)).unwrap();
    assert_eq!(
        (
            c.theta_m,
            c.instant_success_s,
            c.deadline_s,
            c.optimism.multi_target_visits
        ),
        (None, Some(0.25), None, Some(160))
    );
    let on_off = CTF_YAML
        .replace("    theta_m: off ", "    theta_m: 500 ")
        .replace(
            "    instant_success_s: 0.25 ",
            "    instant_success_s: off ",
        )
        .replace("    deadline_s: off ", "    deadline_s: 0.5 ")
        .replace(
            "      multi_target_visits: 160 ",
            "      multi_target_visits: off ",
        );
    let c = config_from_parameters(&CTF.params(&on_off)).unwrap();
    assert_eq!(
        (
            c.theta_m,
            c.instant_success_s,
            c.deadline_s,
            c.optimism.multi_target_visits
        ),
        (Some(500), None, Some(0.5), None)
    );
    // 0 is no longer a way to say off: the error says what is allowed
    for (from, to, name) in [
        ("    theta_m: off ", "    theta_m: 0 ", "theta_m"),
        (
            "    instant_success_s: 0.25 ",
            "    instant_success_s: 0 ",
            "instant_success_s",
        ),
        ("    deadline_s: off ", "    deadline_s: 0.0 ", "deadline_s"),
    ] {
        CTF.assert_error(
            from,
            to,
            &[
                &format!(
                    "parameter '{name}' (config/ctf.yaml:{})",
                    CTF.line_of(&format!("{name}:"))
                ),
                "or off",
            ],
        );
    }
    CTF.assert_error(
        "    theta_m: off ",
        "    theta_m: -3 ",
        &["'theta_m'", "an integer"],
    );
}

#[test]
fn nested_groups_are_read_by_their_dotted_names() {
    let text = CTF_YAML.replace(
        "    theta_f: 0.01 ",
        "    split:\n      max_regions: 64\n    merge:\n      value_tolerance: 0.5\n    epsilon:\n      min: 0.05\n    theta_f: 0.01 ",
    );
    let p = CTF.params(&text);
    let c = config_from_parameters(&p).unwrap();
    assert_eq!(
        (c.split.max_regions, c.split.min_points),
        (64, eslas_strategy::Split::default().min_points)
    );
    assert_eq!(c.merge.value_tolerance, 0.5);
    assert_eq!(c.epsilon.min, 0.05);
    assert_eq!(
        (c.optimism.visits, c.optimism.train_visits),
        (40, 320),
        "config/ctf.yaml's bounds"
    );
    let e = config_from_parameters(&CTF.params(&text.replace("max_regions: 64", "max_regions: 0")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'split.max_regions'") && e.contains(">= 1"),
        "{e}"
    );
}
