//! Drive configuration (paper III-A, Fig. 3): what the designer writes to "program" ESLAS.
//!
//! The node reads it from its ROS 2 parameters with the project's one loader
//! ([`eslas_runtime::config`]), nested names flattened with dots as ROS 2 does:
//!
//! | parameter | type | meaning |
//! |---|---|---|
//! | `properties` | string[] | the perceived `object.property` pairs expressions may use |
//! | `rho_theta` | double | default rho_theta of Eq. (4) for every drive, 1/s ([`DEFAULT_RHO_THETA`]) |
//! | `drives` | string[] | drive names, in priority order for ties |
//! | `drive.<name>.excitation` | string | the excitation expression ([`crate::expression`]), required |
//! | `drive.<name>.threshold` | double | mu_theta (>= 0), required |
//! | `drive.<name>.initial` | double | mu at start (>= 0), required |
//! | `drive.<name>.mode` | string | `rate` (default) or `level`, see [`DriveMode`] |
//! | `drive.<name>.on_missing` | string | `hold` (default) or `freeze`, see [`MissingPolicy`] |
//! | `drive.<name>.rho_theta` | double | this drive's rho_theta, 1/s (default: `rho_theta`) |
//!
//! Every drive named in `drives` needs its `drive.<name>.*` parameters, and every
//! `drive.<name>` must be named in `drives`.

use std::collections::BTreeMap;

use eslas_runtime::config::{self as loader, Violation};
use eslas_runtime::Parameters;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::expression::{is_valid_id, Expression, ExpressionError};

/// Default reward-rate threshold rho_theta of Eq. (4), 1/s: a change of mu faster than 5 per
/// second is a lump sum, a slower one a rate.
pub const DEFAULT_RHO_THETA: f64 = 5.0;

/// How a drive's expression moves mu.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveMode {
    /// The expression is the excitation e = d(mu)/dt (Fig. 3's force):
    /// `mu_k = max(0, mu_{k-1} + e_k * dt_s)` and the published d(mu)/dt is e_k.
    #[default]
    Rate,
    /// The expression gives mu itself (the paper's mu_i : S -> R): `mu_k = max(0, e_k)` and
    /// d(mu)/dt = (mu_k - mu_{k-1}) / dt_s.
    Level,
}

/// What a drive does when a property its expression needs is not in this tick's perception
/// (the object is out of sight).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissingPolicy {
    /// Evaluate with the property's last perceived value (its `.delta` and `.rate` are 0
    /// while unseen). A property never perceived yet freezes the drive as [`MissingPolicy::Freeze`].
    #[default]
    Hold,
    /// Do not evaluate: the excitation is 0, mu keeps its value, d(mu)/dt and the rewards are 0.
    Freeze,
}

/// One drive as configured.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveConfig {
    /// Drive name.
    pub name: String,
    /// The excitation expression ([`crate::expression`]).
    pub excitation: String,
    /// mu_theta: satisfied when mu < threshold (Eq. 1 and Fig. 3).
    pub threshold: f64,
    /// mu before the first perception.
    pub initial: f64,
    /// How the expression moves mu.
    pub mode: DriveMode,
    /// Behaviour for properties out of sight.
    pub on_missing: MissingPolicy,
    /// rho_theta of Eq. (4), 1/s.
    pub rho_theta: f64,
}

/// The whole motivation layer's configuration. The default has no drive (a task's
/// configuration names its drives; [`MotivationCore::new`](crate::MotivationCore::new)
/// refuses a configuration without one).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MotivationConfig {
    /// The `object.property` pairs expressions may read.
    pub properties: Vec<String>,
    /// The drives, in order (ties in the selection go to the earlier one).
    pub drives: Vec<DriveConfig>,
}

/// A configuration error, naming the parameter (and, for expression errors, the drive and
/// the expression). [`ConfigError::violation`] turns it into the loader's
/// [`Violation`], which [`eslas_runtime::config::locate`] completes with file and line.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A drive named in `drives` has no `drive.<name>.*` parameters.
    #[error("drive `{drive}`: missing parameter `{parameter}`")]
    MissingField {
        /// The drive.
        drive: String,
        /// The full parameter name.
        parameter: String,
    },
    /// A parameter has an invalid value.
    #[error("parameter `{parameter}`: found {found}; allowed: {allowed}")]
    InvalidValue {
        /// The full parameter name.
        parameter: String,
        /// The value found.
        found: String,
        /// What is allowed.
        allowed: String,
    },
    /// No drive is configured.
    #[error("no drives configured (parameter `drives` is empty)")]
    NoDrives,
    /// Two drives share a name.
    #[error("drive `{0}` is configured twice")]
    DuplicateDrive(String),
    /// A drive's excitation expression is invalid.
    #[error("drive `{drive}`: excitation `{expression}`: {source}")]
    Expression {
        /// The drive.
        drive: String,
        /// The expression text.
        expression: String,
        /// What is wrong with it.
        source: ExpressionError,
    },
}

impl ConfigError {
    /// The parameter this error is about, what was found and what is allowed.
    pub fn violation(&self) -> Violation {
        match self {
            ConfigError::MissingField { parameter, .. } => Violation::new(
                parameter.clone(),
                "nothing",
                "a value (this parameter is required for every drive in `drives`)",
            ),
            ConfigError::InvalidValue {
                parameter,
                found,
                allowed,
            } => Violation::new(parameter.clone(), found, allowed.clone()),
            ConfigError::NoDrives => {
                Violation::new("drives", "an empty list", "at least one drive name")
            }
            ConfigError::DuplicateDrive(name) => Violation::new(
                "drives",
                format!("`{name}` twice"),
                "distinct drive names",
            ),
            ConfigError::Expression {
                drive,
                expression,
                source,
            } => Violation::new(
                format!("drive.{drive}.excitation"),
                format!("`{expression}` ({source})"),
                "a numeric expression over the `properties` and the internal state (crate::expression)",
            ),
        }
    }
}

impl DriveConfig {
    /// A rate drive with `hold` for missing properties and the default rho_theta.
    pub fn rate(
        name: impl Into<String>,
        excitation: impl Into<String>,
        threshold: f64,
        initial: f64,
    ) -> Self {
        Self {
            name: name.into(),
            excitation: excitation.into(),
            threshold,
            initial,
            mode: DriveMode::Rate,
            on_missing: MissingPolicy::Hold,
            rho_theta: DEFAULT_RHO_THETA,
        }
    }

    /// A level drive with `hold` for missing properties and the default rho_theta.
    pub fn level(
        name: impl Into<String>,
        expression: impl Into<String>,
        threshold: f64,
        initial: f64,
    ) -> Self {
        Self {
            mode: DriveMode::Level,
            ..Self::rate(name, expression, threshold, initial)
        }
    }
}

/// The parameters as the module docs list them (what [`eslas_runtime::config::load`] reads).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
struct Params {
    properties: Vec<String>,
    rho_theta: f64,
    drives: Vec<String>,
    drive: BTreeMap<String, DriveParams>,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            properties: Vec::new(),
            rho_theta: DEFAULT_RHO_THETA,
            drives: Vec::new(),
            drive: BTreeMap::new(),
        }
    }
}

/// `drive.<name>.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct DriveParams {
    excitation: String,
    threshold: f64,
    initial: f64,
    #[serde(default)]
    mode: DriveMode,
    #[serde(default)]
    on_missing: MissingPolicy,
    /// `None`: the layer's `rho_theta`.
    #[serde(default)]
    rho_theta: Option<f64>,
}

impl MotivationConfig {
    /// Reads and checks the configuration from the node's ROS 2 parameters (names relative
    /// to its `ros__parameters`; names it does not declare, e.g. `lockstep`, stay unread
    /// for [`Parameters::unused`]). Errors name the parameter, its file and line and what is
    /// allowed.
    pub fn from_parameters(params: &Parameters) -> Result<Self, loader::ConfigError> {
        let p: Params = loader::load_effective(params)?;
        let locate = |e: ConfigError| loader::locate(params, e.violation());
        let mut drives = Vec::with_capacity(p.drives.len());
        for name in &p.drives {
            let d = p.drive.get(name).ok_or_else(|| {
                locate(ConfigError::MissingField {
                    drive: name.clone(),
                    parameter: format!("drive.{name}.excitation"),
                })
            })?;
            drives.push(DriveConfig {
                name: name.clone(),
                excitation: d.excitation.clone(),
                threshold: d.threshold,
                initial: d.initial,
                mode: d.mode,
                on_missing: d.on_missing,
                rho_theta: d.rho_theta.unwrap_or(p.rho_theta),
            });
        }
        if !(p.rho_theta.is_finite() && p.rho_theta > 0.0) {
            return Err(locate(ConfigError::InvalidValue {
                parameter: "rho_theta".into(),
                found: p.rho_theta.to_string(),
                allowed: "a finite double > 0".into(),
            }));
        }
        let config = Self {
            properties: p.properties,
            drives,
        };
        config.validate().map_err(locate)?;
        if let Some(extra) = p.drive.keys().find(|k| !p.drives.contains(k)) {
            return Err(locate(ConfigError::InvalidValue {
                parameter: format!("drive.{extra}"),
                found: format!("a drive `{extra}` not named in `drives`"),
                allowed: "the drives named in `drives`".into(),
            }));
        }
        Ok(config)
    }

    /// Checks the configuration and compiles every expression; returns the compiled
    /// expressions in drive order.
    pub fn validate(&self) -> Result<Vec<Expression>, ConfigError> {
        for (i, p) in self.properties.iter().enumerate() {
            let valid = p
                .split_once('.')
                .is_some_and(|(o, q)| is_valid_id(o) && is_valid_id(q));
            if !valid {
                return Err(ConfigError::InvalidValue {
                    parameter: "properties".into(),
                    found: format!("`{p}`"),
                    allowed: "`object.property` names (ids: letters, digits, `_`)".into(),
                });
            }
            if self.properties[..i].contains(p) {
                return Err(ConfigError::InvalidValue {
                    parameter: "properties".into(),
                    found: format!("`{p}` twice"),
                    allowed: "distinct names".into(),
                });
            }
        }
        if self.drives.is_empty() {
            return Err(ConfigError::NoDrives);
        }
        let mut compiled = Vec::with_capacity(self.drives.len());
        for (i, d) in self.drives.iter().enumerate() {
            if d.name.is_empty() {
                return Err(ConfigError::InvalidValue {
                    parameter: "drives".into(),
                    found: "an empty drive name".into(),
                    allowed: "non-empty names".into(),
                });
            }
            if self.drives[..i].iter().any(|o| o.name == d.name) {
                return Err(ConfigError::DuplicateDrive(d.name.clone()));
            }
            let check = |field: &str, v: f64, positive: bool| {
                let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 };
                if ok {
                    Ok(())
                } else {
                    Err(ConfigError::InvalidValue {
                        parameter: format!("drive.{}.{field}", d.name),
                        found: v.to_string(),
                        allowed: format!(
                            "a finite double {}",
                            if positive { "> 0" } else { ">= 0" }
                        ),
                    })
                }
            };
            check("threshold", d.threshold, false)?;
            check("initial", d.initial, false)?;
            check("rho_theta", d.rho_theta, true)?;
            let expression =
                Expression::compile(&d.excitation, &self.properties).map_err(|source| {
                    ConfigError::Expression {
                        drive: d.name.clone(),
                        expression: d.excitation.clone(),
                        source,
                    }
                })?;
            compiled.push(expression);
        }
        Ok(compiled)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The CTF drive for the unit tests: config/ctf.yaml's section (the task crate
    /// eslas_ctf holds the drive for non-test code; tests/config_file.rs checks that the
    /// two agree).
    pub(crate) fn ctf_test_config() -> MotivationConfig {
        let text = include_str!("../../../config/ctf.yaml");
        let p = Parameters::from_yaml_str("config/ctf.yaml", text, "/eslas_motivation").unwrap();
        MotivationConfig::from_parameters(&p).unwrap()
    }

    /// The CTF drive's excitation ([`ctf_test_config`]).
    fn ctf_excitation() -> String {
        ctf_test_config().drives[0].excitation.clone()
    }

    const FILE: &str = r#"eslas_motivation:
  ros__parameters:
    lockstep: true
    properties: ["goal.angle", "goal.distance", "puck0.angle", "puck0.distance", "puck0.goal_distance", "robot.deliveries"]
    drives: ["capture_flag"]
    drive:
      capture_flag:
        threshold: 0
        initial: 0.0
        excitation: "EXCITATION"
"#;

    fn file() -> String {
        FILE.replace("EXCITATION", &ctf_excitation())
    }

    fn load(text: &str) -> Result<MotivationConfig, loader::ConfigError> {
        let p = Parameters::from_yaml_str("m.yaml", text, "/eslas_motivation").unwrap();
        MotivationConfig::from_parameters(&p)
    }

    /// The error text of `file()` with `from` replaced by `to`.
    fn error_with(from: &str, to: &str) -> String {
        let text = file().replace(from, to);
        assert_ne!(text, file(), "{from}");
        load(&text).unwrap_err().to_string()
    }

    /// Asserts that [`error_with`]`(from, to)` contains every one of `parts`.
    #[track_caller]
    fn assert_error(from: &str, to: &str, parts: &[&str]) {
        eslas_runtime::test_support::assert_contains(&error_with(from, to), parts);
    }

    #[test]
    fn parameters_give_the_configuration_and_leave_node_names_unread() {
        let p = Parameters::from_yaml_str("m.yaml", &file(), "/eslas_motivation").unwrap();
        assert_eq!(
            MotivationConfig::from_parameters(&p).unwrap(),
            ctf_test_config()
        );
        assert_eq!(p.unused(), vec!["lockstep"]);
        assert!(MotivationConfig::default().validate().is_err());
    }

    #[test]
    fn optional_fields() {
        let text = file().replace(
            "        threshold: 0\n",
            "        threshold: 0\n        mode: level\n        on_missing: freeze\n",
        );
        let text = text.replace("    lockstep: true\n", "    rho_theta: 7.0\n");
        let c = load(&text).unwrap();
        assert_eq!(c.drives[0].rho_theta, 7.0);
        assert_eq!(c.drives[0].mode, DriveMode::Level);
        assert_eq!(c.drives[0].on_missing, MissingPolicy::Freeze);
        let text = text.replace(
            "        initial: 0.0\n",
            "        initial: 0.0\n        rho_theta: 3\n",
        );
        assert_eq!(load(&text).unwrap().drives[0].rho_theta, 3.0);
    }

    #[test]
    fn missing_fields_name_the_parameter() {
        for field in ["excitation", "threshold", "initial"] {
            let text: String = file()
                .lines()
                .filter(|l| !l.trim_start().starts_with(&format!("{field}:")))
                .map(|l| format!("{l}\n"))
                .collect();
            let e = load(&text).unwrap_err().to_string();
            assert!(
                e.contains(&format!("'drive.capture_flag.{field}' (not set)")),
                "{e}"
            );
        }
        assert_error(
            r#"drives: ["capture_flag"]"#,
            r#"drives: ["capture_flag", "b"]"#,
            &["'drive.b.excitation'", "required"],
        );
        assert_error(
            r#"drives: ["capture_flag"]"#,
            "drives: []",
            &["'drives' (m.yaml:5)", "at least one drive"],
        );
        assert_error(
            "      capture_flag:",
            "      other:",
            &["'drive.capture_flag.excitation'"],
        );
    }

    #[test]
    fn expression_errors_name_drive_parameter_and_expression() {
        let e = error_with(&ctf_excitation(), "puck0.angle * (2 +");
        assert!(
            e.contains("'drive.capture_flag.excitation' (m.yaml:10)")
                && e.contains("puck0.angle * (2 +"),
            "{e}"
        );
        assert_error(&ctf_excitation(), "puck7.angle + 1", &["`puck7.angle`"]);
        for bad in [
            "puck0.angle > 1",
            "nosuch(puck0.angle)",
            "mu = 1",
            "if(puck0.angle, 1, 2)",
        ] {
            assert_error(
                &ctf_excitation(),
                bad,
                &["'drive.capture_flag.excitation'", bad],
            );
        }
    }

    #[test]
    fn wrong_types_and_values_name_parameter_line_and_what_is_allowed() {
        let e = error_with("threshold: 0", "threshold: high");
        assert_eq!(
            e,
            "parameter 'drive.capture_flag.threshold' (m.yaml:8): found string \"high\"; allowed: a double"
        );
        assert_error(
            "threshold: 0",
            "threshold: -1.0",
            &["'drive.capture_flag.threshold' (m.yaml:8)", ">= 0"],
        );
        assert_error(
            "initial: 0.0",
            "initial: .nan",
            &["'drive.capture_flag.initial' (m.yaml:9)"],
        );
        assert_error(
            "    lockstep: true\n",
            "    rho_theta: 0\n",
            &["'rho_theta' (m.yaml:3)", "> 0"],
        );
        assert_error(
            "threshold: 0\n",
            "threshold: 0\n        mode: integral\n",
            &["'drive.capture_flag.mode' (m.yaml:9)", "'rate', 'level'"],
        );
        assert_error(
            "threshold: 0\n",
            "threshold: 0\n        on_missing: guess\n",
            &["'hold', 'freeze'"],
        );
        assert_error(
            r#"drives: ["capture_flag"]"#,
            r#"drives: ["capture_flag", "capture_flag"]"#,
            &["'drives' (m.yaml:5)", "twice"],
        );
        assert_error(
            r#"["goal.angle","#,
            r#"["puck-0.angle", "goal.angle","#,
            &["'properties' (m.yaml:4)"],
        );
        assert_error(
            r#"["goal.angle","#,
            r#"["angle", "goal.angle","#,
            &["object.property"],
        );
        assert_error(
            r#"drives: ["capture_flag"]"#,
            "drives: capture_flag",
            &["'drives'", "a list"],
        );
    }
}
