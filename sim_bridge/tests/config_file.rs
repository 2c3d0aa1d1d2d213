//! The `eslas_sim` section of config/ctf.yaml read the way the node reads it: the CTF world
//! of `WorldConfig::default()` and the node's settings; a bad value is an error naming the
//! parameter, its file and line and what is allowed, and an unknown name is a warning.

use eslas_runtime::Parameters;
use eslas_sim::{SimNodeConfig, WorldConfig};

const CTF_YAML: &str = include_str!("../../config/ctf.yaml");

fn params(text: &str) -> Parameters {
    Parameters::from_yaml_str("config/ctf.yaml", text, "/eslas_sim").unwrap()
}

/// config/ctf.yaml's world error with `from` replaced by `to`.
fn error_with(from: &str, to: &str) -> String {
    assert!(CTF_YAML.contains(from), "{from}");
    WorldConfig::from_parameters(&params(&CTF_YAML.replacen(from, to, 1)))
        .unwrap_err()
        .to_string()
}

/// The 1-based line of config/ctf.yaml's sim section that starts with `prefix`.
fn line_of(prefix: &str) -> usize {
    let start = CTF_YAML.find("\neslas_sim:").unwrap();
    let before = CTF_YAML[..start].lines().count();
    CTF_YAML[start..]
        .lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + before
}

#[test]
fn ctf_yaml_section_is_the_default_world_and_node_settings() {
    let p = params(CTF_YAML);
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
    let e = error_with("    robot_start_random: false", "    robot_start_random: 0");
    assert_eq!(
        e,
        format!(
            "parameter 'robot_start_random' (config/ctf.yaml:{}): found integer 0; allowed: a bool",
            line_of("robot_start_random:")
        )
    );
    let e = error_with("    puck_count: 1 ", "    puck_count: 1.0 ");
    assert!(
        e.contains(&format!(
            "'puck_count' (config/ctf.yaml:{})",
            line_of("puck_count:")
        )) && e.contains("an integer in 0..="),
        "{e}"
    );
    let e = error_with(
        "    puck_fence_inset_m: 0.75 ",
        "    puck_fence_inset_m: none ",
    );
    assert!(
        e.contains("'puck_fence_inset_m'") && e.contains("a double, or 'off'"),
        "{e}"
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    let e = error_with("    dt_s: 0.1 ", "    dt_s: 0.0 ");
    assert_eq!(
        e,
        format!(
            "parameter 'dt_s' (config/ctf.yaml:{}): found 0; allowed: a finite double > 0",
            line_of("dt_s:")
        )
    );
    let e = error_with(
        "    puck_fence_inset_m: 0.75 ",
        "    puck_fence_inset_m: 0.0 ",
    );
    assert!(
        e.contains(&format!(
            "'puck_fence_inset_m' (config/ctf.yaml:{})",
            line_of("puck_fence_inset_m:")
        )) && e.contains("> 0, or 'off'"),
        "{e}"
    );
    let e = error_with("    puck_restitution: 0.1 ", "    puck_restitution: 1.5 ");
    assert!(
        e.contains("'puck_restitution'") && e.contains("[0, 1]"),
        "{e}"
    );
    let e = SimNodeConfig::from_parameters(&params(
        &CTF_YAML.replace("    command_timeout_s: 0.5", "    command_timeout_s: -1"),
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(&format!(
            "'command_timeout_s' (config/ctf.yaml:{})",
            line_of("command_timeout_s:")
        )) && e.contains("> 0"),
        "{e}"
    );
}

#[test]
fn off_turns_the_fence_and_the_pacing_off() {
    let text = CTF_YAML
        .replacen(
            "    puck_fence_inset_m: 0.75 ",
            "    puck_fence_inset_m: off ",
            1,
        )
        .replacen("    real_time_factor: 1.0", "    real_time_factor: off", 1);
    let p = params(&text);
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
    let p = params(&CTF_YAML.replacen("    goal_radius_m:", "    goal_radius:", 1));
    let c = WorldConfig::from_parameters(&p).unwrap();
    SimNodeConfig::from_parameters(&p).unwrap();
    assert_eq!(c.goal_radius_m, WorldConfig::default().goal_radius_m);
    assert_eq!(p.unused(), ["use_sim_time", "goal_radius"]);
}
