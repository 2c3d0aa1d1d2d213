//! The `eslas_sim` section of config/ctf.yaml read the way the node reads it: the CTF world
//! of `WorldConfig::default()` and the node's settings; a bad value is an error naming the
//! parameter, its file and line and what is allowed, and an unknown name is a warning.

use eslas_runtime::test_support::SectionTest;
use eslas_runtime::ConfigError;
use eslas_sim::{SimNodeConfig, WorldConfig};

const CTF_YAML: &str = include_str!("../../config/ctf.yaml");

/// The node's section of config/ctf.yaml, read the way the node reads it.
const CTF: SectionTest<WorldConfig, ConfigError> = SectionTest::new(
    "config/ctf.yaml",
    CTF_YAML,
    "/eslas_sim",
    WorldConfig::from_parameters,
);

#[test]
fn ctf_yaml_section_is_the_default_world_and_node_settings() {
    let p = CTF.params(CTF_YAML);
    // the file spells out the defaults (so users see every parameter)
    assert_eq!(
        WorldConfig::from_parameters(&p).unwrap(),
        WorldConfig::default()
    );
    assert_eq!(
        SimNodeConfig::from_parameters(&p).unwrap(),
        SimNodeConfig::default()
    );
    assert_eq!(p.unused(), ["use_sim_time"]);
    let world = WorldConfig::from_params_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../config/ctf.yaml"
    )))
    .unwrap();
    assert_eq!(world, WorldConfig::default());
}

#[test]
fn a_wrong_type_names_parameter_file_line_and_type() {
    let e = CTF.error_with("    robot_start_random: false", "    robot_start_random: 0");
    assert_eq!(
        e,
        format!(
            "parameter 'robot_start_random' (config/ctf.yaml:{}): found integer 0; allowed: a bool",
            CTF.line_of("robot_start_random:")
        )
    );
    CTF.assert_error(
        "    puck_count: 1 ",
        "    puck_count: 1.0 ",
        &[
            &format!(
                "'puck_count' (config/ctf.yaml:{})",
                CTF.line_of("puck_count:")
            ),
            "an integer in 0..=",
        ],
    );
    CTF.assert_error(
        "    puck_fence_inset_m: off ",
        "    puck_fence_inset_m: none ",
        &["'puck_fence_inset_m'", "a double, or 'off'"],
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    let e = CTF.error_with("    dt_s: 0.1 ", "    dt_s: 0.0 ");
    assert_eq!(
        e,
        format!(
            "parameter 'dt_s' (config/ctf.yaml:{}): found 0; allowed: a finite double > 0",
            CTF.line_of("dt_s:")
        )
    );
    CTF.assert_error(
        "    puck_fence_inset_m: off ",
        "    puck_fence_inset_m: 0.0 ",
        &[
            &format!(
                "'puck_fence_inset_m' (config/ctf.yaml:{})",
                CTF.line_of("puck_fence_inset_m:")
            ),
            "> 0, or 'off'",
        ],
    );
    CTF.assert_error(
        "    puck_restitution: 0.1 ",
        "    puck_restitution: 1.5 ",
        &["'puck_restitution'", "[0, 1]"],
    );
    let e = SimNodeConfig::from_parameters(
        &CTF.params(&CTF_YAML.replace("    command_timeout_s: 0.5", "    command_timeout_s: -1")),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(&format!(
            "'command_timeout_s' (config/ctf.yaml:{})",
            CTF.line_of("command_timeout_s:")
        )) && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn off_turns_the_fence_and_the_pacing_off() {
    // the fence is off in config/ctf.yaml; a value turns it on
    let on = CTF.params(&CTF_YAML.replacen(
        "    puck_fence_inset_m: off ",
        "    puck_fence_inset_m: 0.75 ",
        1,
    ));
    assert_eq!(
        WorldConfig::from_parameters(&on)
            .unwrap()
            .puck_fence_inset_m,
        Some(0.75)
    );
    let text = CTF_YAML.replacen("    real_time_factor: 1.0", "    real_time_factor: off", 1);
    let p = CTF.params(&text);
    assert_eq!(
        WorldConfig::from_parameters(&p).unwrap().puck_fence_inset_m,
        None
    );
    assert_eq!(
        SimNodeConfig::from_parameters(&p).unwrap().real_time_factor,
        None
    );
}

#[test]
fn an_unknown_name_is_a_warning_not_an_error() {
    let p = CTF.params(&CTF_YAML.replacen("    goal_radius_m:", "    goal_radius:", 1));
    let c = WorldConfig::from_parameters(&p).unwrap();
    SimNodeConfig::from_parameters(&p).unwrap();
    assert_eq!(c.goal_radius_m, WorldConfig::default().goal_radius_m);
    assert_eq!(p.unused(), ["use_sim_time", "goal_radius"]);
}
