//! The `eslas_motivation` section of config/ctf.yaml is the paper's CTF drive (as eslas_ctf
//! holds it), read the way the node reads it; a bad file is an error naming the parameter,
//! its file and line and what is allowed, and an unknown name is a warning.

use eslas_motivation::driver::config_from_parameters;
use eslas_motivation::{MotivationConfig, MotivationCore};
use eslas_runtime::test_support::SectionTest;
use eslas_runtime::{ConfigError, Parameters};

const CTF_YAML: &str = include_str!("../../../config/ctf.yaml");

/// The node's section of config/ctf.yaml, read the way the node reads it.
const CTF: SectionTest<MotivationConfig, ConfigError> = SectionTest::new(
    "config/ctf.yaml",
    CTF_YAML,
    "/eslas_motivation",
    config_from_parameters,
);

#[test]
fn ctf_yaml_section_is_the_ctf_drive() {
    let p = CTF.params(CTF_YAML);
    let config = config_from_parameters(&p).unwrap();
    assert_eq!(config, eslas_ctf::motivation::config());
    MotivationCore::new(config).unwrap();
    // the node reads `lockstep` itself; everything else is the layer's
    assert_eq!(p.unused(), ["use_sim_time", "lockstep"]);
}

#[test]
fn a_wrong_type_names_parameter_file_line_and_type() {
    CTF.assert_error(
        "        threshold: 0.0 ",
        "        threshold: \"low\" ",
        &[
            &format!(
                "parameter 'drive.capture_flag.threshold' (config/ctf.yaml:{})",
                CTF.line_of("threshold:")
            ),
            "found string \"low\"; allowed: a double",
        ],
    );
    CTF.assert_error(
        "        mode: \"rate\"",
        "        mode: \"integral\"",
        &["'drive.capture_flag.mode'", "one of 'rate', 'level'"],
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    CTF.assert_error(
        "    rho_theta: 5.0 ",
        "    rho_theta: -5.0 ",
        &[
            &format!(
                "parameter 'rho_theta' (config/ctf.yaml:{})",
                CTF.line_of("rho_theta:")
            ),
            "> 0",
        ],
    );
}

#[test]
fn an_unknown_name_is_a_warning_not_an_error() {
    let p = CTF.params(&CTF.replaced("    rho_theta: 5.0 ", "    rho_thetta: 5.0 "));
    config_from_parameters(&p).unwrap();
    assert!(
        p.unused().contains(&"rho_thetta".to_string()),
        "{:?}",
        p.unused()
    );
    let p = CTF.params(&CTF.replaced(
        "        initial: 0.0 ",
        "        initial: 0.0\n        inital: 1.0 ",
    ));
    config_from_parameters(&p).unwrap();
    assert!(
        p.unused()
            .contains(&"drive.capture_flag.inital".to_string()),
        "{:?}",
        p.unused()
    );
}

#[test]
fn expression_errors_name_the_drive_parameter_and_expression() {
    let yaml = r#"
eslas_motivation:
  ros__parameters:
    properties: ["puck0.angle", "robot.deliveries"]
    drives: ["deliver", "home"]
    drive:
      deliver:
        excitation: "if(robot.deliveries.delta > 0, -100, 0.1)"
        threshold: 0.5
        initial: 0
      home:
        excitation: "robot.base_distance * 2"
        threshold: 1.0
        initial: 0.0
"#;
    let load = |text: &str| {
        config_from_parameters(
            &Parameters::from_yaml_str("test.yaml", text, "/eslas_motivation").unwrap(),
        )
    };
    let err = load(yaml).unwrap_err().to_string();
    assert!(
        err.contains("'drive.home.excitation' (test.yaml:12)")
            && err.contains("robot.base_distance * 2")
            && err.contains("`robot.base_distance`"),
        "{err}"
    );
    // The same file with the property declared works, and an empty list is "no drives".
    let fixed = yaml.replace(
        r#"["puck0.angle", "robot.deliveries"]"#,
        r#"["puck0.angle", "robot.deliveries", "robot.base_distance"]"#,
    );
    assert_eq!(load(&fixed).unwrap().drives.len(), 2);
    let empty = fixed.replace(r#"drives: ["deliver", "home"]"#, "drives: []");
    assert!(load(&empty)
        .unwrap_err()
        .to_string()
        .contains("'drives' (test.yaml:5)"));
    // A missing threshold names the parameter.
    let missing = fixed.replace("        threshold: 0.5\n", "");
    let err = load(&missing).unwrap_err().to_string();
    assert!(err.contains("'drive.deliver.threshold' (not set)"), "{err}");
}
