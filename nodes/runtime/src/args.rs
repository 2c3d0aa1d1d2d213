//! The ROS 2 command line: `prog [args] --ros-args [ROS args] [--] [args]`.
//!
//! Supported inside `--ros-args` (until `--` or the end; several sections are allowed):
//! `-r`/`--remap [node:]from:=to` (with `__ns:=/ns`, `__node:=name`, `__name:=name`),
//! `-p`/`--param [node:]name:=value` (value typed like YAML), `--params-file FILE`,
//! `--log-level [logger:=]level` (`debug`, `info`, `warn`, `error`, `fatal`),
//! `--enable-rosout-logs`, `--disable-rosout-logs`, `--enable-stdout-logs`,
//! `--disable-stdout-logs` (the last four are accepted; stdout logs always go to stderr).
//! Anything else inside `--ros-args` is an error naming the argument.

use crate::names::{self, Remap};
use crate::params::{ParamError, ParamFile, ParamRule, ParamValue};
use std::path::Path;
use thiserror::Error;

/// A malformed command line.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ArgsError {
    /// An option is missing its value.
    #[error("ROS argument '{arg}' needs a value")]
    MissingValue {
        /// The option.
        arg: String,
    },
    /// A value is malformed.
    #[error("ROS argument '{arg} {value}': {reason}")]
    BadValue {
        /// The option.
        arg: String,
        /// Its value.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// An option that is not a ROS argument (or not supported).
    #[error("unknown ROS argument '{arg}' (supported: -r, -p, --params-file, --log-level, --enable/--disable-rosout-logs)")]
    Unknown {
        /// The argument.
        arg: String,
    },
    /// A parameter file is malformed.
    #[error("ROS argument '--params-file {path}': {source}")]
    ParamsFile {
        /// The file.
        path: String,
        /// The error (with file and line).
        source: ParamError,
    },
}

/// Log severity, as ROS 2 names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    /// Debug.
    Debug,
    /// Info (default).
    Info,
    /// Warn.
    Warn,
    /// Error.
    Error,
    /// Fatal.
    Fatal,
}

impl LogLevel {
    /// Parses `debug`, `info`, `warn`, `error`, `fatal` (any case).
    pub fn parse(text: &str) -> Option<LogLevel> {
        Some(match text.to_ascii_lowercase().as_str() {
            "debug" => LogLevel::Debug,
            "info" => LogLevel::Info,
            "warn" | "warning" => LogLevel::Warn,
            "error" => LogLevel::Error,
            "fatal" => LogLevel::Fatal,
            _ => return None,
        })
    }

    /// The `tracing` filter name.
    pub fn as_filter(&self) -> &'static str {
        match self {
            LogLevel::Debug => "debug",
            LogLevel::Info => "info",
            LogLevel::Warn => "warn",
            LogLevel::Error | LogLevel::Fatal => "error",
        }
    }
}

/// The parsed command line of a ROS 2 node.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RosArgs {
    /// Arguments outside `--ros-args` sections, in order (without the program name).
    pub program_args: Vec<String>,
    /// Topic/service remaps (`-r from:=to`), in order (without `__ns` / `__node`).
    pub remaps: Vec<Remap>,
    /// `-r [node:]__ns:=/ns` rules, in order: `(node restriction, namespace)`.
    pub namespace_rules: Vec<(Option<String>, String)>,
    /// `-r [node:]__node:=name` rules, in order.
    pub node_name_rules: Vec<(Option<String>, String)>,
    /// Parameter files and `-p` overrides, in command-line order.
    pub param_rules: Vec<ParamRule>,
    /// `--log-level` (the last one without a logger name, or naming the node).
    pub log_level: Option<LogLevel>,
    /// `--log-level logger:=level` rules.
    pub logger_levels: Vec<(String, LogLevel)>,
    /// `--enable-rosout-logs` / `--disable-rosout-logs` (default enabled).
    pub rosout: Option<bool>,
}

fn split_assign<'a>(
    arg: &str,
    value: &'a str,
) -> Result<(Option<&'a str>, &'a str, &'a str), ArgsError> {
    let bad = |reason: &str| ArgsError::BadValue {
        arg: arg.into(),
        value: value.into(),
        reason: reason.into(),
    };
    let (lhs, rhs) = value
        .split_once(":=")
        .ok_or_else(|| bad("expected 'name:=value'"))?;
    let (node, name) = match lhs.split_once(':') {
        Some((n, name)) => (Some(n), name),
        None => (None, lhs),
    };
    if name.is_empty() {
        return Err(bad("empty name before ':='"));
    }
    if node.is_some_and(str::is_empty) {
        return Err(bad("empty node name before ':'"));
    }
    Ok((node, name, rhs))
}

impl RosArgs {
    /// Parses `std::env::args()` (skipping the program name).
    pub fn from_env() -> Result<RosArgs, ArgsError> {
        Self::parse(std::env::args().skip(1))
    }

    /// Parses arguments (without the program name). Parameter files are read here, so a
    /// malformed file is reported with its path and line.
    pub fn parse<I, S>(args: I) -> Result<RosArgs, ArgsError>
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        let mut out = RosArgs::default();
        let mut it = args.into_iter().map(Into::into);
        let mut in_ros = false;
        while let Some(arg) = it.next() {
            if !in_ros {
                if arg == "--ros-args" {
                    in_ros = true;
                } else {
                    out.program_args.push(arg);
                }
                continue;
            }
            let value = |it: &mut dyn Iterator<Item = String>| {
                it.next()
                    .ok_or(ArgsError::MissingValue { arg: arg.clone() })
            };
            match arg.as_str() {
                "--" => in_ros = false,
                "--ros-args" => {}
                "-r" | "--remap" => {
                    let v = value(&mut it)?;
                    let (node, from, to) = split_assign(&arg, &v)?;
                    let node = node.map(str::to_string);
                    let bad = |reason: String| ArgsError::BadValue {
                        arg: arg.clone(),
                        value: v.clone(),
                        reason,
                    };
                    match from {
                        "__ns" => {
                            let ns =
                                names::normalize_namespace(to).map_err(|e| bad(e.to_string()))?;
                            out.namespace_rules.push((node, ns));
                        }
                        "__node" | "__name" => {
                            names::validate_node_name(to).map_err(|e| bad(e.to_string()))?;
                            out.node_name_rules.push((node, to.to_string()));
                        }
                        _ => {
                            // validate both sides now (against a dummy node) so typos fail early
                            names::expand_name(from, "/", "node")
                                .map_err(|e| bad(e.to_string()))?;
                            names::expand_name(to, "/", "node").map_err(|e| bad(e.to_string()))?;
                            out.remaps.push(Remap {
                                node,
                                from: from.to_string(),
                                to: to.to_string(),
                            });
                        }
                    }
                }
                "-p" | "--param" => {
                    let v = value(&mut it)?;
                    let (node, name, text) = split_assign(&arg, &v)?;
                    let parsed =
                        ParamValue::parse_cli(text).map_err(|reason| ArgsError::BadValue {
                            arg: arg.clone(),
                            value: v.clone(),
                            reason,
                        })?;
                    out.param_rules.push(ParamRule::Override {
                        node: node.map(str::to_string),
                        name: name.to_string(),
                        value: parsed,
                    });
                }
                "--params-file" => {
                    let path = value(&mut it)?;
                    let file = ParamFile::load(Path::new(&path)).map_err(|source| {
                        ArgsError::ParamsFile {
                            path: path.clone(),
                            source,
                        }
                    })?;
                    out.param_rules.push(ParamRule::File(file));
                }
                "--log-level" => {
                    let v = value(&mut it)?;
                    let bad = || ArgsError::BadValue {
                        arg: arg.clone(),
                        value: v.clone(),
                        reason: "expected [logger:=]debug|info|warn|error|fatal".into(),
                    };
                    match v.split_once(":=") {
                        Some((logger, level)) => out
                            .logger_levels
                            .push((logger.to_string(), LogLevel::parse(level).ok_or_else(bad)?)),
                        None => out.log_level = Some(LogLevel::parse(&v).ok_or_else(bad)?),
                    }
                }
                "--enable-rosout-logs" => out.rosout = Some(true),
                "--disable-rosout-logs" => out.rosout = Some(false),
                "--enable-stdout-logs" | "--disable-stdout-logs" => {}
                _ => return Err(ArgsError::Unknown { arg }),
            }
        }
        Ok(out)
    }

    /// The node name: the last `__node` rule for this node (or unrestricted), else `default`.
    pub fn node_name(&self, default: &str) -> String {
        self.node_name_rules
            .iter()
            .rev()
            .find(|(n, _)| n.as_deref().is_none_or(|n| n == default))
            .map(|(_, name)| name.clone())
            .unwrap_or_else(|| default.to_string())
    }

    /// The namespace: the last `__ns` rule for this node (by its default name), else `/`.
    pub fn namespace(&self, default_node_name: &str) -> String {
        self.namespace_rules
            .iter()
            .rev()
            .find(|(n, _)| n.as_deref().is_none_or(|n| n == default_node_name))
            .map(|(_, ns)| ns.clone())
            .unwrap_or_else(|| "/".to_string())
    }

    /// The log level for the node `node_name` in the root namespace (a `--log-level
    /// node:=level` rule wins); see [`RosArgs::log_level_for_logger`].
    pub fn log_level_for(&self, node_name: &str) -> LogLevel {
        self.log_level_for_logger(node_name, node_name)
    }

    /// The log level of the node whose ROS 2 logger name is `logger` (the fully qualified
    /// node name with dots: `robot1.eslas_sim` for `/robot1/eslas_sim`, as rclcpp names it)
    /// and whose base name is `node_name`: the last `--log-level NAME:=level` rule naming
    /// the logger (or, as before, the base name), else `--log-level level`, else info.
    pub fn log_level_for_logger(&self, logger: &str, node_name: &str) -> LogLevel {
        self.logger_levels
            .iter()
            .rev()
            .find(|(l, _)| l == logger || l == node_name)
            .map(|(_, lvl)| *lvl)
            .or(self.log_level)
            .unwrap_or(LogLevel::Info)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Parameters;
    use std::io::Write;

    #[test]
    fn program_args_and_sections() {
        let a = RosArgs::parse([
            "--seed",
            "3",
            "--ros-args",
            "-r",
            "a:=b",
            "--",
            "tail",
            "--ros-args",
            "-p",
            "x:=1",
        ])
        .unwrap();
        assert_eq!(a.program_args, vec!["--seed", "3", "tail"]);
        assert_eq!(
            a.remaps,
            vec![Remap {
                node: None,
                from: "a".into(),
                to: "b".into()
            }]
        );
        assert_eq!(a.param_rules.len(), 1);
        let none = RosArgs::parse(Vec::<String>::new()).unwrap();
        assert_eq!(none.node_name("n"), "n");
        assert_eq!(none.namespace("n"), "/");
        assert_eq!(none.log_level_for("n"), LogLevel::Info);
    }

    #[test]
    fn namespace_node_and_log_level() {
        let a = RosArgs::parse([
            "--ros-args",
            "-r",
            "__ns:=/robot1",
            "-r",
            "__node:=renamed",
            "-r",
            "other:__ns:=/x",
            "--log-level",
            "debug",
            "--log-level",
            "renamed:=warn",
            "--disable-rosout-logs",
        ])
        .unwrap();
        assert_eq!(a.namespace("demo"), "/robot1");
        assert_eq!(a.namespace("other"), "/x");
        assert_eq!(a.node_name("demo"), "renamed");
        assert_eq!(a.log_level_for("renamed"), LogLevel::Warn);
        assert_eq!(a.log_level_for("demo"), LogLevel::Debug);
        assert_eq!(a.rosout, Some(false));
        let rel = RosArgs::parse(["--ros-args", "-r", "__ns:=robot2/"]).unwrap();
        assert_eq!(rel.namespace("demo"), "/robot2");
    }

    #[test]
    fn params_from_cli_and_file() {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        writeln!(f, "/**:\n  ros__parameters:\n    a: 1\n    b: x\n").unwrap();
        let path = f.path().display().to_string();
        let a = RosArgs::parse([
            "--ros-args",
            "-p",
            "a:=2.5",
            "--params-file",
            &path,
            "-p",
            "b:=[1, 2]",
        ])
        .unwrap();
        let p = Parameters::resolve(&a.param_rules, "/demo", "demo");
        assert_eq!(p.get_i64("a", 0).unwrap(), 1);
        assert_eq!(p.get_i64_list("b", &[]).unwrap(), vec![1, 2]);
    }

    #[test]
    fn errors_name_argument_file_and_line() {
        let e = RosArgs::parse(["--ros-args", "-r"]).unwrap_err();
        assert_eq!(e, ArgsError::MissingValue { arg: "-r".into() });
        let e = RosArgs::parse(["--ros-args", "-r", "ab"]).unwrap_err();
        assert!(e.to_string().contains("'-r ab'"), "{e}");
        let e = RosArgs::parse(["--ros-args", "-r", "__ns:=/a b"]).unwrap_err();
        assert!(e.to_string().contains("__ns"), "{e}");
        let e = RosArgs::parse(["--ros-args", "-r", "x:=1y"]).unwrap_err();
        assert!(e.to_string().contains("'-r x:=1y'"), "{e}");
        let e = RosArgs::parse(["--ros-args", "-p", "x:=[1,"]).unwrap_err();
        assert!(e.to_string().contains("'-p x:=[1,'"), "{e}");
        let e = RosArgs::parse(["--ros-args", "--log-level", "loud"]).unwrap_err();
        assert!(e.to_string().contains("loud"), "{e}");
        let e = RosArgs::parse(["--ros-args", "--frobnicate"]).unwrap_err();
        assert_eq!(
            e,
            ArgsError::Unknown {
                arg: "--frobnicate".into()
            }
        );
        let e = RosArgs::parse(["--ros-args", "--params-file", "/nonexistent/p.yaml"]).unwrap_err();
        assert!(
            e.to_string().contains("/nonexistent/p.yaml") && e.to_string().contains("cannot read"),
            "{e}"
        );
        let mut f = tempfile::NamedTempFile::new().unwrap();
        write!(f, "n:\n  ros__parameters:\n    a: [1\n").unwrap();
        let path = f.path().display().to_string();
        let e = RosArgs::parse(["--ros-args", "--params-file", &path]).unwrap_err();
        let ArgsError::ParamsFile {
            source: ParamError::File { path: p, line, .. },
            ..
        } = &e
        else {
            panic!("{e}")
        };
        assert_eq!(p, &path);
        assert!(*line >= 3, "{e}");
        assert!(
            e.to_string().contains(&path) && e.to_string().contains("line"),
            "{e}"
        );
    }

    #[test]
    fn log_level_by_ros2_logger_name() {
        let a = RosArgs::parse([
            "--ros-args",
            "--log-level",
            "error",
            "--log-level",
            "robot1.eslas_sim:=warn",
            "--log-level",
            "eslas_amaf:=debug",
        ])
        .unwrap();
        assert_eq!(
            a.log_level_for_logger("robot1.eslas_sim", "eslas_sim"),
            LogLevel::Warn
        );
        assert_eq!(
            a.log_level_for_logger("robot2.eslas_sim", "eslas_sim"),
            LogLevel::Error
        );
        assert_eq!(
            a.log_level_for_logger("robot1.eslas_amaf", "eslas_amaf"),
            LogLevel::Debug
        );
    }
}
