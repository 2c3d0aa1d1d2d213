//! The `eslas_motivation` section of config/ctf.yaml is the paper's CTF drive, read the
//! way the node reads it (eslas_runtime parameters).

use eslas_motivation::driver::config_from_parameters;
use eslas_motivation::{ConfigError, ExpressionError, MotivationConfig, MotivationCore};
use eslas_runtime::Parameters;

const CTF_YAML: &str = include_str!("../../../config/ctf.yaml");

#[test]
fn ctf_yaml_section_is_the_default_ctf_drive() {
    let params =
        Parameters::from_yaml_str("config/ctf.yaml", CTF_YAML, "/eslas_motivation").unwrap();
    let config = config_from_parameters(&params).unwrap();
    assert_eq!(config, MotivationConfig::ctf_default());
    MotivationCore::new(config).unwrap();
}

#[test]
fn errors_from_a_parameter_file_name_the_drive_and_expression() {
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
    let params = Parameters::from_yaml_str("test.yaml", yaml, "/eslas_motivation").unwrap();
    let err = config_from_parameters(&params).unwrap_err();
    assert_eq!(
        err,
        ConfigError::Expression {
            drive: "home".into(),
            expression: "robot.base_distance * 2".into(),
            source: ExpressionError::UnknownVariable("robot.base_distance".into()),
        }
    );
    // The same file with the property declared works, and an empty list is "no drives".
    let fixed = yaml.replace(
        r#"["puck0.angle", "robot.deliveries"]"#,
        r#"["puck0.angle", "robot.deliveries", "robot.base_distance"]"#,
    );
    let params = Parameters::from_yaml_str("test.yaml", &fixed, "/eslas_motivation").unwrap();
    assert_eq!(config_from_parameters(&params).unwrap().drives.len(), 2);
    let empty = fixed.replace(r#"drives: ["deliver", "home"]"#, "drives: []");
    let params = Parameters::from_yaml_str("test.yaml", &empty, "/eslas_motivation").unwrap();
    assert_eq!(
        config_from_parameters(&params).unwrap_err(),
        ConfigError::NoDrives
    );
    // A missing threshold names the drive and the parameter.
    let missing = fixed.replace("        threshold: 0.5\n", "");
    let params = Parameters::from_yaml_str("test.yaml", &missing, "/eslas_motivation").unwrap();
    let err = config_from_parameters(&params).unwrap_err();
    assert!(
        err.to_string().contains("deliver") && err.to_string().contains("drive.deliver.threshold"),
        "{err}"
    );
}
