//! Drive configuration (paper III-A, Fig. 3): what the designer writes to "program" ESLAS.
//!
//! The node reads it from its ROS 2 parameters (section `eslas_motivation` of
//! `config/ctf.yaml`), flattened to dotted names as ROS 2 does:
//!
//! | parameter | type | meaning |
//! |---|---|---|
//! | `properties` | string[] | the perceived `object.property` pairs expressions may use |
//! | `rho_theta` | double | default rho_theta of Eq. (4) for every drive (optional, [`DEFAULT_RHO_THETA`]) |
//! | `drives` | string[] | drive names, in priority order for ties |
//! | `drive.<name>.excitation` | string | the excitation expression ([`crate::expression`]) |
//! | `drive.<name>.threshold` | double | mu_theta (>= 0) |
//! | `drive.<name>.initial` | double | mu at start (>= 0) |
//! | `drive.<name>.mode` | string | `rate` (default) or `level`, see [`DriveMode`] |
//! | `drive.<name>.on_missing` | string | `hold` (default) or `freeze`, see [`MissingPolicy`] |
//! | `drive.<name>.rho_theta` | double | this drive's rho_theta (optional) |

use std::collections::BTreeMap;

use thiserror::Error;

use crate::expression::{is_valid_id, Expression, ExpressionError};

/// Default reward-rate threshold rho_theta of Eq. (4), 1/s: above every rate the CTF drive
/// can give (puck speeds below 3 m/s, idling 0.01/s) and below its lump sum 100.
pub const DEFAULT_RHO_THETA: f64 = 5.0;

/// One ROS 2 parameter value (the node converts the runtime's parameters to these).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// `bool`.
    Bool(bool),
    /// `integer`.
    Integer(i64),
    /// `double`.
    Double(f64),
    /// `string`.
    String(String),
    /// `bool[]`.
    BoolArray(Vec<bool>),
    /// `integer[]`.
    IntegerArray(Vec<i64>),
    /// `double[]`.
    DoubleArray(Vec<f64>),
    /// `string[]`.
    StringArray(Vec<String>),
    /// A value no ROS 2 parameter type fits (a list of mappings, a mixed list...), described.
    Unsupported(String),
}

/// How a drive's expression moves mu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DriveMode {
    /// The expression is the excitation e = d(mu)/dt (Fig. 3's force, the paper's CTF
    /// formula): `mu_k = max(0, mu_{k-1} + e_k * dt_s)` and the published d(mu)/dt is e_k.
    Rate,
    /// The expression gives mu itself (the paper's mu_i : S -> R): `mu_k = max(0, e_k)` and
    /// d(mu)/dt = (mu_k - mu_{k-1}) / dt_s.
    Level,
}

/// What a drive does when a property its expression needs is not in this tick's perception
/// (the object is out of sight).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissingPolicy {
    /// Evaluate with the property's last perceived value (its `.delta` and `.rate` are 0
    /// while unseen). A property never perceived yet freezes the drive as [`MissingPolicy::Freeze`].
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

/// The whole motivation layer's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct MotivationConfig {
    /// The `object.property` pairs expressions may read.
    pub properties: Vec<String>,
    /// The drives, in order (ties in the selection go to the earlier one).
    pub drives: Vec<DriveConfig>,
}

/// A configuration error, naming the drive and, for expression errors, the expression.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A required parameter is absent.
    #[error("drive `{drive}`: missing parameter `{parameter}`")]
    MissingField {
        /// The drive (or `*` for a top-level parameter).
        drive: String,
        /// The full parameter name.
        parameter: String,
    },
    /// A parameter has the wrong type.
    #[error("parameter `{parameter}`: expected {expected}, got {got:?}")]
    WrongType {
        /// The full parameter name.
        parameter: String,
        /// What was expected.
        expected: &'static str,
        /// What was found.
        got: ParamValue,
    },
    /// A parameter has an invalid value.
    #[error("parameter `{parameter}`: {message}")]
    InvalidValue {
        /// The full parameter name.
        parameter: String,
        /// Why.
        message: String,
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

/// The per-drive parameter fields, `drive.<name>.<field>`.
pub const DRIVE_FIELDS: [&str; 6] = [
    "excitation",
    "threshold",
    "initial",
    "mode",
    "on_missing",
    "rho_theta",
];

/// The default CTF drive's excitation (Sec. V, our reading: see the crate README), as
/// d(mu)/dt in 1/s:
/// * -100 on a delivery (the `robot.deliveries` counter went up): a lump sum of +100;
/// * else, while the puck is in front of the robot (|alpha_q| < 20 deg), the rate of change
///   of the puck's distance to the goal, m/s (pushing it toward the goal is a positive reward
///   rate); a change faster than 3 m/s is a respawn (teleport), not a push, and counts 0;
/// * else +0.01: a reward rate of -0.01 per second.
pub const CTF_EXCITATION: &str = "if(robot.deliveries.delta > 0, -100, \
if(math::abs(puck0.angle) < 20 * deg, \
if(math::abs(puck0.goal_distance.rate) < 3, puck0.goal_distance.rate, 0), \
0.01))";

impl MotivationConfig {
    /// The paper's CTF configuration (Sec. V): one drive, `capture_flag`, see [`CTF_EXCITATION`].
    pub fn ctf_default() -> Self {
        Self {
            properties: [
                "goal.angle",
                "goal.distance",
                "puck0.angle",
                "puck0.distance",
                "puck0.goal_distance",
                "robot.deliveries",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            drives: vec![DriveConfig::rate("capture_flag", CTF_EXCITATION, 0.0, 0.0)],
        }
    }

    /// Reads the configuration from flattened ROS 2 parameters (names relative to the
    /// node's `ros__parameters`; other parameters, e.g. `lockstep`, are ignored).
    pub fn from_params(params: &BTreeMap<String, ParamValue>) -> Result<Self, ConfigError> {
        Self::from_lookup(|name| params.get(name).cloned())
    }

    /// Like [`MotivationConfig::from_params`], reading each parameter by name through
    /// `lookup` (only the parameters of the table in the module docs are asked for).
    pub fn from_lookup(lookup: impl Fn(&str) -> Option<ParamValue>) -> Result<Self, ConfigError> {
        let mut params = BTreeMap::new();
        let mut fetch = |name: String| {
            if let Some(v) = lookup(&name) {
                params.insert(name, v);
            }
        };
        fetch("properties".into());
        fetch("rho_theta".into());
        fetch("drives".into());
        let names = match lookup("drives") {
            Some(ParamValue::StringArray(names)) => names,
            _ => Vec::new(),
        };
        for name in &names {
            for field in DRIVE_FIELDS {
                fetch(format!("drive.{name}.{field}"));
            }
        }
        Self::parse(&params)
    }

    fn parse(params: &BTreeMap<String, ParamValue>) -> Result<Self, ConfigError> {
        let properties = string_list(params, "properties", "*")?;
        let default_rho = optional_f64(params, "rho_theta")?.unwrap_or(DEFAULT_RHO_THETA);
        let names = string_list(params, "drives", "*")?;
        let mut drives = Vec::with_capacity(names.len());
        for name in names {
            let key = |field: &str| format!("drive.{name}.{field}");
            let excitation = match params.get(&key("excitation")) {
                Some(ParamValue::String(s)) => s.clone(),
                Some(other) => {
                    return Err(ConfigError::WrongType {
                        parameter: key("excitation"),
                        expected: "string",
                        got: other.clone(),
                    })
                }
                None => {
                    return Err(ConfigError::MissingField {
                        drive: name.clone(),
                        parameter: key("excitation"),
                    })
                }
            };
            let threshold = optional_f64(params, &key("threshold"))?.ok_or_else(|| {
                ConfigError::MissingField {
                    drive: name.clone(),
                    parameter: key("threshold"),
                }
            })?;
            let initial = optional_f64(params, &key("initial"))?.ok_or_else(|| {
                ConfigError::MissingField {
                    drive: name.clone(),
                    parameter: key("initial"),
                }
            })?;
            let mode = match optional_str(params, &key("mode"))?.as_deref() {
                None | Some("rate") => DriveMode::Rate,
                Some("level") => DriveMode::Level,
                Some(other) => {
                    return Err(ConfigError::InvalidValue {
                        parameter: key("mode"),
                        message: format!("`{other}` is not `rate` or `level`"),
                    })
                }
            };
            let on_missing = match optional_str(params, &key("on_missing"))?.as_deref() {
                None | Some("hold") => MissingPolicy::Hold,
                Some("freeze") => MissingPolicy::Freeze,
                Some(other) => {
                    return Err(ConfigError::InvalidValue {
                        parameter: key("on_missing"),
                        message: format!("`{other}` is not `hold` or `freeze`"),
                    })
                }
            };
            let rho_theta = optional_f64(params, &key("rho_theta"))?.unwrap_or(default_rho);
            drives.push(DriveConfig {
                name,
                excitation,
                threshold,
                initial,
                mode,
                on_missing,
                rho_theta,
            });
        }
        let config = Self { properties, drives };
        config.validate()?;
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
                    message: format!("`{p}` is not `object.property` (ids: letters, digits, `_`)"),
                });
            }
            if self.properties[..i].contains(p) {
                return Err(ConfigError::InvalidValue {
                    parameter: "properties".into(),
                    message: format!("`{p}` is listed twice"),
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
                    message: "empty drive name".into(),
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
                        message: format!(
                            "{v} must be finite and {}",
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

fn string_list(
    params: &BTreeMap<String, ParamValue>,
    name: &str,
    drive: &str,
) -> Result<Vec<String>, ConfigError> {
    match params.get(name) {
        Some(ParamValue::StringArray(v)) => Ok(v.clone()),
        // A YAML `[]` carries no element type.
        Some(ParamValue::BoolArray(v)) if v.is_empty() => Ok(Vec::new()),
        Some(ParamValue::IntegerArray(v)) if v.is_empty() => Ok(Vec::new()),
        Some(ParamValue::DoubleArray(v)) if v.is_empty() => Ok(Vec::new()),
        Some(other) => Err(ConfigError::WrongType {
            parameter: name.into(),
            expected: "string[]",
            got: other.clone(),
        }),
        None => Err(ConfigError::MissingField {
            drive: drive.into(),
            parameter: name.into(),
        }),
    }
}

fn optional_f64(
    params: &BTreeMap<String, ParamValue>,
    name: &str,
) -> Result<Option<f64>, ConfigError> {
    match params.get(name) {
        None => Ok(None),
        Some(ParamValue::Double(v)) => Ok(Some(*v)),
        Some(ParamValue::Integer(v)) => Ok(Some(*v as f64)),
        Some(other) => Err(ConfigError::WrongType {
            parameter: name.into(),
            expected: "double",
            got: other.clone(),
        }),
    }
}

fn optional_str(
    params: &BTreeMap<String, ParamValue>,
    name: &str,
) -> Result<Option<String>, ConfigError> {
    match params.get(name) {
        None => Ok(None),
        Some(ParamValue::String(v)) => Ok(Some(v.clone())),
        Some(other) => Err(ConfigError::WrongType {
            parameter: name.into(),
            expected: "string",
            got: other.clone(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctf_params() -> BTreeMap<String, ParamValue> {
        let mut p = BTreeMap::new();
        p.insert(
            "properties".into(),
            ParamValue::StringArray(MotivationConfig::ctf_default().properties.clone()),
        );
        p.insert(
            "drives".into(),
            ParamValue::StringArray(vec!["capture_flag".into()]),
        );
        p.insert(
            "drive.capture_flag.excitation".into(),
            ParamValue::String(CTF_EXCITATION.into()),
        );
        p.insert(
            "drive.capture_flag.threshold".into(),
            ParamValue::Integer(0),
        );
        p.insert("drive.capture_flag.initial".into(), ParamValue::Double(0.0));
        p.insert("lockstep".into(), ParamValue::Bool(true));
        p
    }

    #[test]
    fn default_config_is_valid_and_round_trips_through_params() {
        MotivationConfig::ctf_default().validate().unwrap();
        assert_eq!(
            MotivationConfig::from_params(&ctf_params()).unwrap(),
            MotivationConfig::ctf_default()
        );
    }

    #[test]
    fn optional_fields() {
        let mut p = ctf_params();
        p.insert("rho_theta".into(), ParamValue::Double(7.0));
        p.insert(
            "drive.capture_flag.mode".into(),
            ParamValue::String("level".into()),
        );
        p.insert(
            "drive.capture_flag.on_missing".into(),
            ParamValue::String("freeze".into()),
        );
        let c = MotivationConfig::from_params(&p).unwrap();
        assert_eq!(c.drives[0].rho_theta, 7.0);
        assert_eq!(c.drives[0].mode, DriveMode::Level);
        assert_eq!(c.drives[0].on_missing, MissingPolicy::Freeze);
        p.insert(
            "drive.capture_flag.rho_theta".into(),
            ParamValue::Double(3.0),
        );
        assert_eq!(
            MotivationConfig::from_params(&p).unwrap().drives[0].rho_theta,
            3.0
        );
    }

    #[test]
    fn missing_field_names_drive_and_parameter() {
        for field in ["excitation", "threshold", "initial"] {
            let mut p = ctf_params();
            p.remove(&format!("drive.capture_flag.{field}"));
            let err = MotivationConfig::from_params(&p).unwrap_err();
            assert_eq!(
                err,
                ConfigError::MissingField {
                    drive: "capture_flag".into(),
                    parameter: format!("drive.capture_flag.{field}")
                }
            );
            assert!(err.to_string().contains("capture_flag"));
        }
        let mut p = ctf_params();
        p.remove("drives");
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::MissingField { .. })
        ));
        let mut p = ctf_params();
        p.remove("properties");
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::MissingField { .. })
        ));
    }

    #[test]
    fn syntax_error_names_drive_and_expression() {
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.excitation".into(),
            ParamValue::String("puck0.angle * (2 +".into()),
        );
        let err = MotivationConfig::from_params(&p).unwrap_err();
        match &err {
            ConfigError::Expression {
                drive,
                expression,
                source: ExpressionError::Syntax(_),
            } => {
                assert_eq!(drive, "capture_flag");
                assert_eq!(expression, "puck0.angle * (2 +");
            }
            other => panic!("unexpected {other:?}"),
        }
        let text = err.to_string();
        assert!(
            text.contains("capture_flag") && text.contains("puck0.angle * (2 +"),
            "{text}"
        );
    }

    #[test]
    fn unknown_property_names_drive_expression_and_variable() {
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.excitation".into(),
            ParamValue::String("puck7.angle + 1".into()),
        );
        let err = MotivationConfig::from_params(&p).unwrap_err();
        assert_eq!(
            err,
            ConfigError::Expression {
                drive: "capture_flag".into(),
                expression: "puck7.angle + 1".into(),
                source: ExpressionError::UnknownVariable("puck7.angle".into()),
            }
        );
        let text = err.to_string();
        assert!(
            text.contains("capture_flag")
                && text.contains("puck7.angle + 1")
                && text.contains("`puck7.angle`"),
            "{text}"
        );
    }

    #[test]
    fn wrong_types_and_values() {
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.threshold".into(),
            ParamValue::String("high".into()),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::WrongType { .. })
        ));
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.threshold".into(),
            ParamValue::Double(-1.0),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.initial".into(),
            ParamValue::Double(f64::NAN),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert("rho_theta".into(), ParamValue::Double(0.0));
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.mode".into(),
            ParamValue::String("integral".into()),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert(
            "drive.capture_flag.on_missing".into(),
            ParamValue::String("guess".into()),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert("drives".into(), ParamValue::StringArray(vec![]));
        assert_eq!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::NoDrives)
        );
        let mut p = ctf_params();
        p.insert(
            "drives".into(),
            ParamValue::StringArray(vec!["capture_flag".into(), "capture_flag".into()]),
        );
        assert_eq!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::DuplicateDrive("capture_flag".into()))
        );
        let mut p = ctf_params();
        p.insert(
            "properties".into(),
            ParamValue::StringArray(vec!["puck-0.angle".into()]),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
        let mut p = ctf_params();
        p.insert(
            "properties".into(),
            ParamValue::StringArray(vec!["angle".into()]),
        );
        assert!(matches!(
            MotivationConfig::from_params(&p),
            Err(ConfigError::InvalidValue { .. })
        ));
    }

    #[test]
    fn non_numeric_or_bad_function_is_an_error() {
        for bad in [
            "puck0.angle > 1",
            "nosuch(puck0.angle)",
            "mu = 1",
            "if(puck0.angle, 1, 2)",
        ] {
            let mut p = ctf_params();
            p.insert(
                "drive.capture_flag.excitation".into(),
                ParamValue::String(bad.into()),
            );
            let err = MotivationConfig::from_params(&p).unwrap_err();
            assert!(
                matches!(&err, ConfigError::Expression { drive, expression, .. } if drive == "capture_flag" && expression == bad),
                "{err}"
            );
        }
    }
}
