//! ROS 2 parameters: parameter files (`--params-file`), `-p name:=value` overrides and the
//! typed, documented getters node writers use.
//!
//! A parameter file is a ROS 2 YAML file: top-level keys name nodes (`eslas_sim`,
//! `/robot1/eslas_sim`, `/**` for every node, `/**/eslas_sim` for that node in any
//! namespace, `*` for one name segment), each holding a `ros__parameters:` mapping. Nested
//! node keys (`robot1: eslas_sim: ros__parameters:`) join with `/`. Keys without a leading
//! `/` are taken as absolute, as rclcpp does: `eslas_sim:` matches the node `/eslas_sim`
//! only, so a node started with `-r __ns:=/robot1` reads `/robot1/eslas_sim:`,
//! `/**/eslas_sim:` or `/**:`.
//!
//! Nested mappings under `ros__parameters` flatten with `.` (`drives: hunger: threshold: 0.5`
//! is the parameter `drives.hunger.threshold`). Values are typed like YAML (`1` integer,
//! `1.0` double, `true` bool, quoted or other text string, homogeneous lists as arrays); a
//! list of mappings or a mixed list stays a YAML value ([`ParamValue::Other`]), readable with
//! [`Parameters::get_table`] or [`Parameters::get_yaml`].
//!
//! Sources apply in command-line order, a later one overriding an earlier one; inside one
//! file, sections apply in document order.

use crate::yaml::{self, MarkedYaml};
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt;
use std::path::Path;
use std::sync::{Arc, Mutex};
use thiserror::Error;
use yaml_rust2::Yaml;

/// Where a parameter value came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamSource {
    /// A file path, or `command line` for `-p`.
    pub origin: String,
    /// 1-based line in `origin` (0 when not applicable).
    pub line: usize,
}

impl fmt::Display for ParamSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}", self.origin, self.line)
        } else {
            write!(f, "{}", self.origin)
        }
    }
}

/// A parameter value, typed like a ROS 2 parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// `bool`.
    Bool(bool),
    /// `int64`.
    Integer(i64),
    /// `double`.
    Double(f64),
    /// `string`.
    String(String),
    /// `bool[]`.
    BoolArray(Vec<bool>),
    /// `int64[]`.
    IntegerArray(Vec<i64>),
    /// `double[]` (also a list mixing integers and doubles).
    DoubleArray(Vec<f64>),
    /// `string[]`.
    StringArray(Vec<String>),
    /// Anything ROS 2 parameters cannot type: an empty list, a list of mappings, a nested or
    /// mixed list. Not declared to the ROS 2 parameter services.
    Other(MarkedYaml),
}

impl ParamValue {
    /// The type name, for error messages (`double`, `string[]`, ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            ParamValue::Bool(_) => "bool",
            ParamValue::Integer(_) => "integer",
            ParamValue::Double(_) => "double",
            ParamValue::String(_) => "string",
            ParamValue::BoolArray(_) => "bool[]",
            ParamValue::IntegerArray(_) => "integer[]",
            ParamValue::DoubleArray(_) => "double[]",
            ParamValue::StringArray(_) => "string[]",
            ParamValue::Other(MarkedYaml::Seq { items, .. }) if items.is_empty() => "empty list",
            ParamValue::Other(MarkedYaml::Seq { .. }) => "list of mixed values",
            ParamValue::Other(MarkedYaml::Map { .. }) => "mapping",
            ParamValue::Other(MarkedYaml::Scalar { .. }) => "yaml scalar",
        }
    }

    /// The value as a plain YAML value.
    pub fn to_yaml(&self) -> Yaml {
        match self {
            ParamValue::Bool(b) => Yaml::Boolean(*b),
            ParamValue::Integer(i) => Yaml::Integer(*i),
            ParamValue::Double(d) => Yaml::Real(format_f64(*d)),
            ParamValue::String(s) => Yaml::String(s.clone()),
            ParamValue::BoolArray(v) => Yaml::Array(v.iter().map(|b| Yaml::Boolean(*b)).collect()),
            ParamValue::IntegerArray(v) => {
                Yaml::Array(v.iter().map(|i| Yaml::Integer(*i)).collect())
            }
            ParamValue::DoubleArray(v) => {
                Yaml::Array(v.iter().map(|d| Yaml::Real(format_f64(*d))).collect())
            }
            ParamValue::StringArray(v) => {
                Yaml::Array(v.iter().map(|s| Yaml::String(s.clone())).collect())
            }
            ParamValue::Other(m) => m.to_yaml(),
        }
    }

    /// The ROS 2 parameter value (`None` for [`ParamValue::Other`]).
    #[cfg(feature = "dds")]
    pub fn to_ros(&self) -> Option<ros2_client::ParameterValue> {
        use ros2_client::ParameterValue as P;
        Some(match self {
            ParamValue::Bool(b) => P::Boolean(*b),
            ParamValue::Integer(i) => P::Integer(*i),
            ParamValue::Double(d) => P::Double(*d),
            ParamValue::String(s) => P::String(s.clone()),
            ParamValue::BoolArray(v) => P::BooleanArray(v.clone()),
            ParamValue::IntegerArray(v) => P::IntegerArray(v.clone()),
            ParamValue::DoubleArray(v) => P::DoubleArray(v.clone()),
            ParamValue::StringArray(v) => P::StringArray(v.clone()),
            ParamValue::Other(_) => return None,
        })
    }

    /// Types a leaf YAML node (a scalar or a list). `None` for a null scalar.
    fn from_marked(node: &MarkedYaml) -> Option<ParamValue> {
        match node {
            MarkedYaml::Scalar { value, .. } => scalar_value(value),
            MarkedYaml::Seq { items, .. } => {
                let scalars: Option<Vec<ParamValue>> = items
                    .iter()
                    .map(|i| match i {
                        MarkedYaml::Scalar { value, .. } => scalar_value(value),
                        _ => None,
                    })
                    .collect();
                let Some(scalars) = scalars.filter(|s| !s.is_empty()) else {
                    return Some(ParamValue::Other(node.clone()));
                };
                if let Some(v) = collect(&scalars, |s| {
                    if let ParamValue::Bool(b) = s {
                        Some(*b)
                    } else {
                        None
                    }
                }) {
                    return Some(ParamValue::BoolArray(v));
                }
                if let Some(v) = collect(&scalars, |s| {
                    if let ParamValue::Integer(i) = s {
                        Some(*i)
                    } else {
                        None
                    }
                }) {
                    return Some(ParamValue::IntegerArray(v));
                }
                if let Some(v) = collect(&scalars, |s| match s {
                    ParamValue::Integer(i) => Some(*i as f64),
                    ParamValue::Double(d) => Some(*d),
                    _ => None,
                }) {
                    return Some(ParamValue::DoubleArray(v));
                }
                if let Some(v) = collect(&scalars, |s| {
                    if let ParamValue::String(t) = s {
                        Some(t.clone())
                    } else {
                        None
                    }
                }) {
                    return Some(ParamValue::StringArray(v));
                }
                Some(ParamValue::Other(node.clone()))
            }
            MarkedYaml::Map { .. } => Some(ParamValue::Other(node.clone())),
        }
    }

    /// Parses the value of `-p name:=value` like a YAML scalar or flow list.
    pub fn parse_cli(text: &str) -> Result<ParamValue, String> {
        let node = yaml::parse(text).map_err(|e| e.message)?;
        match node {
            None => Ok(ParamValue::String(String::new())),
            Some(MarkedYaml::Map { .. }) => Err("a mapping is not a parameter value".to_string()),
            Some(n) => ParamValue::from_marked(&n).ok_or_else(|| "no value".to_string()),
        }
    }
}

fn collect<T>(items: &[ParamValue], f: impl Fn(&ParamValue) -> Option<T>) -> Option<Vec<T>> {
    items.iter().map(f).collect()
}

fn scalar_value(y: &Yaml) -> Option<ParamValue> {
    Some(match y {
        Yaml::Boolean(b) => ParamValue::Bool(*b),
        Yaml::Integer(i) => ParamValue::Integer(*i),
        Yaml::Real(r) => match parse_real(r) {
            Some(d) => ParamValue::Double(d),
            None => ParamValue::String(r.clone()),
        },
        Yaml::String(s) => ParamValue::String(s.clone()),
        _ => return None,
    })
}

fn parse_real(text: &str) -> Option<f64> {
    match text {
        ".inf" | ".Inf" | ".INF" | "+.inf" | "+.Inf" | "+.INF" => Some(f64::INFINITY),
        "-.inf" | "-.Inf" | "-.INF" => Some(f64::NEG_INFINITY),
        ".nan" | ".NaN" | ".NAN" => Some(f64::NAN),
        _ => text.parse().ok(),
    }
}

fn format_f64(d: f64) -> String {
    if d.is_nan() {
        ".nan".into()
    } else if d.is_infinite() {
        if d > 0.0 {
            ".inf".into()
        } else {
            "-.inf".into()
        }
    } else {
        format!("{d:?}")
    }
}

/// One parameter: its value and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// The value.
    pub value: ParamValue,
    /// Its source.
    pub source: ParamSource,
}

/// A parameter error: a wrong type or value (naming the parameter and its source), or a
/// malformed parameter file (naming the file and line).
#[derive(Debug, Clone, Error, PartialEq)]
pub enum ParamError {
    /// The parameter exists with another type.
    #[error("parameter '{name}' ({at}) must be {expected}, found {found}")]
    WrongType {
        /// Full parameter name.
        name: String,
        /// The type asked for.
        expected: &'static str,
        /// The type found.
        found: &'static str,
        /// Where it was set.
        at: ParamSource,
    },
    /// The parameter has the right type but an unacceptable value.
    #[error("parameter '{name}' ({at}): {reason}")]
    Invalid {
        /// Full parameter name.
        name: String,
        /// What is wrong.
        reason: String,
        /// Where it was set.
        at: ParamSource,
    },
    /// A required parameter is missing.
    #[error("parameter '{name}' is required but not set")]
    Missing {
        /// Full parameter name.
        name: String,
    },
    /// A parameter file cannot be read or is malformed.
    #[error("parameter file {path}, line {line}: {message}")]
    File {
        /// The file.
        path: String,
        /// 1-based line (0 if the file could not be read).
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// The parameters of one section (`node pattern -> ros__parameters`) of a parameter file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSection {
    /// Node pattern, normalised to start with `/` (`/**`, `/robot1/eslas_sim`, ...).
    pub pattern: String,
    /// Flattened parameters in document order.
    pub params: Vec<(String, Param)>,
}

/// A parsed parameter file.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamFile {
    /// Path as given.
    pub path: String,
    /// Sections in document order.
    pub sections: Vec<ParamSection>,
}

impl ParamFile {
    /// Reads and parses a ROS 2 parameter file.
    pub fn load(path: &Path) -> Result<ParamFile, ParamError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamError::File {
            path: shown.clone(),
            line: 0,
            message: format!("cannot read: {e}"),
        })?;
        Self::parse(&shown, &text)
    }

    /// Parses the text of a ROS 2 parameter file (`path` is used in errors and sources).
    pub fn parse(path: &str, text: &str) -> Result<ParamFile, ParamError> {
        let err = |line: usize, message: String| ParamError::File {
            path: path.to_string(),
            line,
            message,
        };
        let doc = yaml::parse(text).map_err(|e| err(e.line, e.message))?;
        let mut sections = Vec::new();
        match doc {
            None => {}
            Some(MarkedYaml::Map { entries, .. }) => {
                for (key, value) in &entries {
                    collect_sections(path, key, value, &mut sections)?;
                }
            }
            Some(other) => {
                return Err(err(
                    other.line(),
                    format!("expected a mapping of node names, found a {}", other.kind()),
                ))
            }
        }
        Ok(ParamFile {
            path: path.to_string(),
            sections,
        })
    }
}

fn collect_sections(
    path: &str,
    key: &str,
    node: &MarkedYaml,
    out: &mut Vec<ParamSection>,
) -> Result<(), ParamError> {
    let err = |line: usize, message: String| ParamError::File {
        path: path.to_string(),
        line,
        message,
    };
    let MarkedYaml::Map { entries, .. } = node else {
        return Err(err(
            node.line(),
            format!(
                "node section '{key}' must be a mapping holding 'ros__parameters', found a {}",
                node.kind()
            ),
        ));
    };
    if entries.is_empty() {
        return Err(err(
            node.line(),
            format!("node section '{key}' is empty (expected 'ros__parameters:')"),
        ));
    }
    for (k, v) in entries {
        if k == "ros__parameters" {
            let pattern = if key.starts_with('/') {
                key.to_string()
            } else {
                format!("/{key}")
            };
            validate_pattern(&pattern).map_err(|m| err(v.line(), m))?;
            let mut params = Vec::new();
            match v {
                MarkedYaml::Map { entries, .. } => flatten(path, "", entries, &mut params)?,
                MarkedYaml::Scalar {
                    value: Yaml::Null, ..
                } => {}
                other => {
                    return Err(err(
                        other.line(),
                        format!(
                            "'ros__parameters' of '{key}' must be a mapping, found a {}",
                            other.kind()
                        ),
                    ))
                }
            }
            out.push(ParamSection { pattern, params });
        } else {
            let joined = format!(
                "{}/{}",
                key.trim_end_matches('/'),
                k.trim_start_matches('/')
            );
            collect_sections(path, &joined, v, out)?;
        }
    }
    Ok(())
}

fn flatten(
    path: &str,
    prefix: &str,
    entries: &[(String, MarkedYaml)],
    out: &mut Vec<(String, Param)>,
) -> Result<(), ParamError> {
    for (k, v) in entries {
        let name = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if k.is_empty() || k.contains(char::is_whitespace) {
            return Err(ParamError::File {
                path: path.to_string(),
                line: v.line(),
                message: format!("invalid parameter name '{name}'"),
            });
        }
        match v {
            MarkedYaml::Map { entries, .. } if !entries.is_empty() => {
                flatten(path, &name, entries, out)?
            }
            _ => {
                let value = ParamValue::from_marked(v).ok_or_else(|| ParamError::File {
                    path: path.to_string(),
                    line: v.line(),
                    message: format!("parameter '{name}' has no value"),
                })?;
                out.push((
                    name,
                    Param {
                        value,
                        source: ParamSource {
                            origin: path.to_string(),
                            line: v.line(),
                        },
                    },
                ));
            }
        }
    }
    Ok(())
}

fn validate_pattern(pattern: &str) -> Result<(), String> {
    for seg in pattern.split('/').skip(1) {
        if seg.is_empty()
            || !seg
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '*')
        {
            return Err(format!("invalid node name pattern '{pattern}'"));
        }
    }
    Ok(())
}

/// Does the node pattern (`/**`, `/robot1/*`, `/**/eslas_sim`) match the fully qualified
/// node name (`/robot1/eslas_sim`)? `**` matches any number of segments, `*` any text
/// inside one segment.
pub fn node_pattern_matches(pattern: &str, fqn: &str) -> bool {
    let p: Vec<&str> = pattern.split('/').filter(|s| !s.is_empty()).collect();
    let n: Vec<&str> = fqn.split('/').filter(|s| !s.is_empty()).collect();
    match_segments(&p, &n)
}

fn match_segments(p: &[&str], n: &[&str]) -> bool {
    match p.first() {
        None => n.is_empty(),
        Some(&"**") => (0..=n.len()).any(|k| match_segments(&p[1..], &n[k..])),
        Some(seg) => {
            !n.is_empty()
                && glob(seg.as_bytes(), n[0].as_bytes())
                && match_segments(&p[1..], &n[1..])
        }
    }
}

fn glob(p: &[u8], s: &[u8]) -> bool {
    match p.first() {
        None => s.is_empty(),
        Some(b'*') => (0..=s.len()).any(|k| glob(&p[1..], &s[k..])),
        Some(c) => s.first() == Some(c) && glob(&p[1..], &s[1..]),
    }
}

/// Sections of parameter files in `rules` that name this node's base name but do not apply
/// to it because of its namespace (`eslas_sim:` is `/eslas_sim` only, as in rclcpp, so it
/// does not apply to `/robot1/eslas_sim`). One message per section, suggesting the fix;
/// nodes log them as warnings.
pub fn namespace_misses(rules: &[ParamRule], node_fqn: &str) -> Vec<String> {
    let base = node_fqn.rsplit('/').next().unwrap_or(node_fqn);
    let mut misses = Vec::new();
    for rule in rules {
        let ParamRule::File(file) = rule else {
            continue;
        };
        for section in &file.sections {
            let last = section.pattern.rsplit('/').next().unwrap_or("");
            if last == "**" || !glob(last.as_bytes(), base.as_bytes()) {
                continue;
            }
            if node_pattern_matches(&section.pattern, node_fqn) {
                return Vec::new(); // the node has a section of its own: the others are for other nodes
            }
            misses.push(format!(
                "parameter file {}: section '{}' does not apply to node {node_fqn} (ROS 2 matches it against \
                 the full node name); write '/**/{base}:' or '{node_fqn}:' to configure this node",
                file.path, section.pattern
            ));
        }
    }
    misses
}

/// One source of parameters, in command-line order.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamRule {
    /// `--params-file FILE`.
    File(ParamFile),
    /// `-p [node:]name:=value`.
    Override {
        /// Node name the override is restricted to (`-p node:name:=value`).
        node: Option<String>,
        /// Parameter name.
        name: String,
        /// Value.
        value: ParamValue,
    },
}

#[derive(Debug, Default)]
struct Store {
    order: Vec<String>,
    values: HashMap<String, Param>,
}

impl Store {
    fn set(&mut self, name: String, param: Param) {
        if !self.values.contains_key(&name) {
            self.order.push(name.clone());
        }
        self.values.insert(name, param);
    }
}

/// The parameters of one node: a read-only view (optionally of a sub-tree) with typed
/// getters. Cheap to clone.
///
/// Getters take a default returned when the parameter is absent; a parameter of the wrong
/// type is an error naming it and its source (file and line). Integers are accepted where a
/// double is asked for.
#[derive(Debug, Clone)]
pub struct Parameters {
    store: Arc<Store>,
    prefix: String,
    used: Arc<Mutex<BTreeSet<String>>>,
    /// The effective value of every parameter a typed getter returned (the default when it
    /// was not set), by full name: what the node declares to the ROS 2 parameter services.
    read: Arc<Mutex<BTreeMap<String, ParamValue>>>,
}

impl Default for Parameters {
    fn default() -> Self {
        Self::from_pairs(Vec::new())
    }
}

impl Parameters {
    /// The parameters that apply to the node `node_fqn` (`/robot1/eslas_sim`) whose
    /// original (un-remapped) base name is `node_name`, from `rules` in order.
    pub fn resolve(rules: &[ParamRule], node_fqn: &str, node_name: &str) -> Parameters {
        let mut store = Store::default();
        for rule in rules {
            match rule {
                ParamRule::File(file) => {
                    for section in &file.sections {
                        if node_pattern_matches(&section.pattern, node_fqn) {
                            for (name, p) in &section.params {
                                store.set(name.clone(), p.clone());
                            }
                        }
                    }
                }
                ParamRule::Override { node, name, value } => {
                    let applies = match node {
                        None => true,
                        Some(n) => {
                            n == node_name || n == node_fqn || node_pattern_matches(n, node_fqn)
                        }
                    };
                    if applies {
                        let source = ParamSource {
                            origin: "command line".into(),
                            line: 0,
                        };
                        store.set(
                            name.clone(),
                            Param {
                                value: value.clone(),
                                source,
                            },
                        );
                    }
                }
            }
        }
        Parameters {
            store: Arc::new(store),
            prefix: String::new(),
            used: Arc::default(),
            read: Arc::default(),
        }
    }

    /// Parameters from `(name, value)` pairs (for tests and in-process use), source `code`.
    pub fn from_pairs(pairs: Vec<(String, ParamValue)>) -> Parameters {
        let mut store = Store::default();
        for (name, value) in pairs {
            store.set(
                name,
                Param {
                    value,
                    source: ParamSource {
                        origin: "code".into(),
                        line: 0,
                    },
                },
            );
        }
        Parameters {
            store: Arc::new(store),
            prefix: String::new(),
            used: Arc::default(),
            read: Arc::default(),
        }
    }

    /// Parameters of a parameter file's text for the node `node_fqn` (handy in tests and
    /// in-process experiments).
    pub fn from_yaml_str(path: &str, text: &str, node_fqn: &str) -> Result<Parameters, ParamError> {
        let file = ParamFile::parse(path, text)?;
        let name = node_fqn.rsplit('/').next().unwrap_or(node_fqn);
        Ok(Self::resolve(&[ParamRule::File(file)], node_fqn, name))
    }

    fn full(&self, name: &str) -> String {
        if self.prefix.is_empty() {
            name.to_string()
        } else {
            format!("{}.{name}", self.prefix)
        }
    }

    /// The full name of `name` (relative to this view; `""` is the view's own prefix).
    pub fn full_name(&self, name: &str) -> String {
        if name.is_empty() {
            self.prefix.clone()
        } else {
            self.full(name)
        }
    }

    /// Where `name` (relative to this view) was set, without marking it used; for a prefix
    /// (`commitment` of `commitment.max_s`), the source of its first parameter.
    pub fn source_of(&self, name: &str) -> Option<ParamSource> {
        let full = self.full_name(name);
        if let Some(p) = self.store.values.get(&full) {
            return Some(p.source.clone());
        }
        let dotted = if full.is_empty() {
            String::new()
        } else {
            format!("{full}.")
        };
        self.store
            .order
            .iter()
            .find(|n| n.starts_with(&dotted))
            .and_then(|n| self.store.values.get(n))
            .map(|p| p.source.clone())
    }

    /// Records the effective value a typed getter returns for `name`.
    fn note<T>(&self, name: &str, r: &Result<T, ParamError>, to: impl Fn(&T) -> ParamValue) {
        if let Ok(v) = r {
            if let Ok(mut read) = self.read.lock() {
                read.insert(self.full(name), to(v));
            }
        }
    }

    /// Records the effective values of a configuration read from this view (names relative
    /// to it), e.g. the flattened result of [`crate::config::load`] with its defaults.
    pub fn note_effective(&self, values: Vec<(String, ParamValue)>) {
        if let Ok(mut read) = self.read.lock() {
            for (n, v) in values {
                read.insert(self.full(&n), v);
            }
        }
    }

    /// The effective value of every parameter read so far through a typed getter or
    /// [`Parameters::note_effective`] (full names): a set value, or the default the node used.
    pub fn effective(&self) -> BTreeMap<String, ParamValue> {
        self.read.lock().map(|r| r.clone()).unwrap_or_default()
    }

    /// The raw parameter `name` (relative to this view), marking it used.
    pub fn get(&self, name: &str) -> Option<&Param> {
        let full = self.full(name);
        let p = self.store.values.get(&full);
        if p.is_some() {
            if let Ok(mut used) = self.used.lock() {
                used.insert(full);
            }
        }
        p
    }

    /// Is `name` set (as a parameter, or as the prefix of a sub-tree)?
    pub fn contains(&self, name: &str) -> bool {
        let full = self.full(name);
        let dotted = format!("{full}.");
        self.store.values.contains_key(&full)
            || self.store.order.iter().any(|n| n.starts_with(&dotted))
    }

    fn wrong(&self, name: &str, expected: &'static str, p: &Param) -> ParamError {
        ParamError::WrongType {
            name: self.full(name),
            expected,
            found: p.value.type_name(),
            at: p.source.clone(),
        }
    }

    /// A `double` (an integer is converted).
    pub fn get_f64(&self, name: &str, default: f64) -> Result<f64, ParamError> {
        let r = match self.get(name) {
            None => Ok(default),
            Some(Param {
                value: ParamValue::Double(d),
                ..
            }) => Ok(*d),
            Some(Param {
                value: ParamValue::Integer(i),
                ..
            }) => Ok(*i as f64),
            Some(p) => Err(self.wrong(name, "a double", p)),
        };
        self.note(name, &r, |v| ParamValue::Double(*v));
        r
    }

    /// A finite `double` (NaN and infinities are errors).
    pub fn get_finite_f64(&self, name: &str, default: f64) -> Result<f64, ParamError> {
        let v = self.get_f64(name, default)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(name, format!("must be finite, found {v}")))
        }
    }

    /// An `integer`.
    pub fn get_i64(&self, name: &str, default: i64) -> Result<i64, ParamError> {
        let r = match self.get(name) {
            None => Ok(default),
            Some(Param {
                value: ParamValue::Integer(i),
                ..
            }) => Ok(*i),
            Some(p) => Err(self.wrong(name, "an integer", p)),
        };
        self.note(name, &r, |v| ParamValue::Integer(*v));
        r
    }

    /// A non-negative `integer` (e.g. a seed or a count).
    pub fn get_u64(&self, name: &str, default: u64) -> Result<u64, ParamError> {
        let r = match self.get(name) {
            None => Ok(default),
            Some(Param {
                value: ParamValue::Integer(i),
                source,
            }) => u64::try_from(*i).map_err(|_| ParamError::Invalid {
                name: self.full(name),
                reason: format!("must be >= 0, found {i}"),
                at: source.clone(),
            }),
            Some(p) => Err(self.wrong(name, "a non-negative integer", p)),
        };
        self.note(name, &r, |v| {
            ParamValue::Integer(i64::try_from(*v).unwrap_or(i64::MAX))
        });
        r
    }

    /// A `bool`.
    pub fn get_bool(&self, name: &str, default: bool) -> Result<bool, ParamError> {
        let r = match self.get(name) {
            None => Ok(default),
            Some(Param {
                value: ParamValue::Bool(b),
                ..
            }) => Ok(*b),
            Some(p) => Err(self.wrong(name, "a bool", p)),
        };
        self.note(name, &r, |v| ParamValue::Bool(*v));
        r
    }

    /// A `string`.
    pub fn get_string(&self, name: &str, default: &str) -> Result<String, ParamError> {
        let r = match self.get(name) {
            None => Ok(default.to_string()),
            Some(Param {
                value: ParamValue::String(s),
                ..
            }) => Ok(s.clone()),
            Some(p) => Err(self.wrong(name, "a string", p)),
        };
        self.note(name, &r, |v| ParamValue::String(v.clone()));
        r
    }

    /// A `double[]` (integers are converted; `[]` gives an empty list).
    pub fn get_f64_list(&self, name: &str, default: &[f64]) -> Result<Vec<f64>, ParamError> {
        let r = match self.get(name) {
            None => Ok(default.to_vec()),
            Some(Param {
                value: ParamValue::DoubleArray(v),
                ..
            }) => Ok(v.clone()),
            Some(Param {
                value: ParamValue::IntegerArray(v),
                ..
            }) => Ok(v.iter().map(|i| *i as f64).collect()),
            Some(p) if is_empty_list(&p.value) => Ok(Vec::new()),
            Some(p) => Err(self.wrong(name, "a list of doubles", p)),
        };
        self.note(name, &r, |v| ParamValue::DoubleArray(v.clone()));
        r
    }

    /// An `integer[]` (`[]` gives an empty list).
    pub fn get_i64_list(&self, name: &str, default: &[i64]) -> Result<Vec<i64>, ParamError> {
        let r = match self.get(name) {
            None => Ok(default.to_vec()),
            Some(Param {
                value: ParamValue::IntegerArray(v),
                ..
            }) => Ok(v.clone()),
            Some(p) if is_empty_list(&p.value) => Ok(Vec::new()),
            Some(p) => Err(self.wrong(name, "a list of integers", p)),
        };
        self.note(name, &r, |v| ParamValue::IntegerArray(v.clone()));
        r
    }

    /// A `bool[]` (`[]` gives an empty list).
    pub fn get_bool_list(&self, name: &str, default: &[bool]) -> Result<Vec<bool>, ParamError> {
        let r = match self.get(name) {
            None => Ok(default.to_vec()),
            Some(Param {
                value: ParamValue::BoolArray(v),
                ..
            }) => Ok(v.clone()),
            Some(p) if is_empty_list(&p.value) => Ok(Vec::new()),
            Some(p) => Err(self.wrong(name, "a list of bools", p)),
        };
        self.note(name, &r, |v| ParamValue::BoolArray(v.clone()));
        r
    }

    /// A `string[]` (`[]` gives an empty list).
    pub fn get_string_list(&self, name: &str, default: &[&str]) -> Result<Vec<String>, ParamError> {
        let r = match self.get(name) {
            None => Ok(default.iter().map(|s| s.to_string()).collect()),
            Some(Param {
                value: ParamValue::StringArray(v),
                ..
            }) => Ok(v.clone()),
            Some(p) if is_empty_list(&p.value) => Ok(Vec::new()),
            Some(p) => Err(self.wrong(name, "a list of strings", p)),
        };
        self.note(name, &r, |v| ParamValue::StringArray(v.clone()));
        r
    }

    /// A required parameter: `Err(Missing)` when absent, else its value.
    pub fn require(&self, name: &str) -> Result<&Param, ParamError> {
        self.get(name).ok_or_else(|| ParamError::Missing {
            name: self.full(name),
        })
    }

    /// An error about parameter `name` (for checks the node makes itself, e.g. ranges).
    pub fn invalid(&self, name: &str, reason: impl Into<String>) -> ParamError {
        let source = self
            .store
            .values
            .get(&self.full(name))
            .map(|p| p.source.clone())
            .unwrap_or(ParamSource {
                origin: "default".into(),
                line: 0,
            });
        ParamError::Invalid {
            name: self.full(name),
            reason: reason.into(),
            at: source,
        }
    }

    /// The view of the sub-tree `prefix` (`subtree("drives").get_f64("hunger.threshold", ..)`
    /// reads `drives.hunger.threshold`).
    pub fn subtree(&self, prefix: &str) -> Parameters {
        Parameters {
            store: Arc::clone(&self.store),
            prefix: self.full(prefix),
            used: Arc::clone(&self.used),
            read: Arc::clone(&self.read),
        }
    }

    /// Parameter names in this view, relative to it, in first-set (document) order.
    pub fn names(&self) -> Vec<String> {
        if self.prefix.is_empty() {
            return self.store.order.clone();
        }
        let dotted = format!("{}.", self.prefix);
        self.store
            .order
            .iter()
            .filter_map(|n| n.strip_prefix(&dotted).map(str::to_string))
            .collect()
    }

    /// First-level keys of this view in document order (`drives` with `drives.hunger.mu` and
    /// `drives.thirst.mu` has children `hunger`, `thirst`).
    pub fn children(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for n in self.names() {
            let first = n.split('.').next().unwrap_or(&n).to_string();
            if !out.contains(&first) {
                out.push(first);
            }
        }
        out
    }

    /// A list of mappings (e.g. `drives: [{name: hunger, threshold: 0.5}, ...]`) as one
    /// [`Parameters`] per item, keeping file and line; `[]` or absent gives an empty list.
    pub fn get_table(&self, name: &str) -> Result<Vec<Parameters>, ParamError> {
        let Some(p) = self.get(name) else {
            return Ok(Vec::new());
        };
        let ParamValue::Other(MarkedYaml::Seq { items, .. }) = &p.value else {
            return Err(self.wrong(name, "a list of mappings", p));
        };
        let mut out = Vec::new();
        for (i, item) in items.iter().enumerate() {
            let MarkedYaml::Map { entries, .. } = item else {
                return Err(ParamError::Invalid {
                    name: format!("{}[{i}]", self.full(name)),
                    reason: format!("must be a mapping, found a {}", item.kind()),
                    at: ParamSource {
                        origin: p.source.origin.clone(),
                        line: item.line(),
                    },
                });
            };
            let mut params = Vec::new();
            let origin = &p.source.origin;
            flatten(origin, "", entries, &mut params).map_err(|e| match e {
                ParamError::File { line, message, .. } => ParamError::Invalid {
                    name: format!("{}[{i}]", self.full(name)),
                    reason: message,
                    at: ParamSource {
                        origin: origin.clone(),
                        line,
                    },
                },
                other => other,
            })?;
            let mut store = Store::default();
            for (n, prm) in params {
                store.set(n, prm);
            }
            out.push(Parameters {
                store: Arc::new(store),
                prefix: String::new(),
                used: Arc::default(),
                read: Arc::default(),
            });
        }
        Ok(out)
    }

    /// `name` as a plain YAML value: a parameter's value, or for a sub-tree prefix a mapping
    /// of its children. `None` when neither exists.
    pub fn get_yaml(&self, name: &str) -> Option<Yaml> {
        if let Some(p) = self.get(name) {
            return Some(p.value.to_yaml());
        }
        let sub = self.subtree(name);
        let names = sub.names();
        if names.is_empty() {
            return None;
        }
        let mut root = yaml_rust2::yaml::Hash::new();
        for n in names {
            let Some(p) = sub.get(&n) else { continue };
            insert_path(
                &mut root,
                &n.split('.').collect::<Vec<_>>(),
                p.value.to_yaml(),
            );
        }
        Some(Yaml::Hash(root))
    }

    /// Every parameter of this view with a ROS 2 type, with full names (what the node
    /// declares to the ROS 2 parameter services).
    #[cfg(feature = "dds")]
    pub fn ros_values(&self) -> Vec<(String, ros2_client::ParameterValue)> {
        self.names()
            .into_iter()
            .filter_map(|n| {
                let full = self.full(&n);
                self.store
                    .values
                    .get(&full)
                    .and_then(|p| p.value.to_ros())
                    .map(|v| (full, v))
            })
            .collect()
    }

    /// Parameters that were set but never read through this view or its sub-trees (typos in
    /// a parameter file show up here; nodes log them as warnings after configuration).
    pub fn unused(&self) -> Vec<String> {
        let used = self.used.lock().map(|u| u.clone()).unwrap_or_default();
        self.store
            .order
            .iter()
            .filter(|n| !used.contains(*n))
            .cloned()
            .collect()
    }
}

fn is_empty_list(v: &ParamValue) -> bool {
    matches!(v, ParamValue::Other(MarkedYaml::Seq { items, .. }) if items.is_empty())
}

fn insert_path(h: &mut yaml_rust2::yaml::Hash, path: &[&str], value: Yaml) {
    let Some((first, rest)) = path.split_first() else {
        return;
    };
    let key = Yaml::String(first.to_string());
    if rest.is_empty() {
        h.insert(key, value);
        return;
    }
    let entry = h
        .entry(key)
        .or_insert_with(|| Yaml::Hash(yaml_rust2::yaml::Hash::new()));
    if let Yaml::Hash(inner) = entry {
        insert_path(inner, rest, value);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "\
/**:
  ros__parameters:
    use_sim_time: true
    rate_hz: 10
eslas_sim:
  ros__parameters:
    rate_hz: 20.5
    world:
      size_m: [4, 3.5]
      name: \"ctf\"
    pucks: [puck0, puck1]
    drives:
      - {name: hunger, threshold: 0.5}
      - {name: thirst, threshold: 0.25}
    empty: []
/robot1/eslas_sim:
  ros__parameters:
    rate_hz: 30.0
/**/eslas_amaf:
  ros__parameters:
    seed: 7
robot2:
  eslas_sim:
    ros__parameters:
      rate_hz: 40.0
";

    fn params(fqn: &str) -> Parameters {
        Parameters::from_yaml_str("ctf.yaml", FILE, fqn).unwrap()
    }

    #[test]
    fn sections_match_by_pattern() {
        let p = params("/eslas_sim");
        assert!(p.get_bool("use_sim_time", false).unwrap());
        assert_eq!(p.get_f64("rate_hz", 0.0).unwrap(), 20.5);
        // only /** applies to another node
        assert_eq!(params("/eslas_strategy").get_i64("rate_hz", 0).unwrap(), 10);
        // a namespaced node: /robot1/eslas_sim matches, plain eslas_sim does not
        let r1 = params("/robot1/eslas_sim");
        assert_eq!(r1.get_f64("rate_hz", 0.0).unwrap(), 30.0);
        assert!(!r1.contains("world"));
        // nested node keys join with '/'
        assert_eq!(
            params("/robot2/eslas_sim").get_f64("rate_hz", 0.0).unwrap(),
            40.0
        );
        // ** matches any namespace depth, including none
        assert_eq!(params("/a/b/eslas_amaf").get_u64("seed", 0).unwrap(), 7);
        assert_eq!(params("/eslas_amaf").get_u64("seed", 0).unwrap(), 7);
    }

    #[test]
    fn typed_getters_and_nesting() {
        let p = params("/eslas_sim");
        assert_eq!(p.get_f64_list("world.size_m", &[]).unwrap(), vec![4.0, 3.5]);
        assert_eq!(p.subtree("world").get_string("name", "").unwrap(), "ctf");
        assert_eq!(
            p.get_string_list("pucks", &[]).unwrap(),
            vec!["puck0", "puck1"]
        );
        assert_eq!(p.get_f64_list("empty", &[1.0]).unwrap(), Vec::<f64>::new());
        assert_eq!(p.get_f64("absent", 1.5).unwrap(), 1.5);
        assert_eq!(
            p.children()[..2],
            ["use_sim_time".to_string(), "rate_hz".to_string()]
        );
        assert_eq!(p.subtree("world").names(), vec!["size_m", "name"]);
        let drives = p.get_table("drives").unwrap();
        assert_eq!(drives.len(), 2);
        assert_eq!(drives[1].get_string("name", "").unwrap(), "thirst");
        assert_eq!(drives[1].get_f64("threshold", 0.0).unwrap(), 0.25);
        let y = p.get_yaml("world").unwrap();
        assert_eq!(y["name"].as_str(), Some("ctf"));
    }

    #[test]
    fn wrong_type_names_parameter_file_and_line() {
        let p = params("/eslas_sim");
        let e = p.get_bool("rate_hz", false).unwrap_err();
        let text = e.to_string();
        assert!(
            text.contains("'rate_hz'") && text.contains("ctf.yaml:7") && text.contains("bool"),
            "{text}"
        );
        let e = p.subtree("world").get_f64("name", 0.0).unwrap_err();
        assert!(
            e.to_string().contains("'world.name'") && e.to_string().contains("ctf.yaml:10"),
            "{e}"
        );
        let e = p.get_table("pucks").unwrap_err();
        assert!(e.to_string().contains("list of mappings"), "{e}");
        let e = params("/eslas_strategy").get_u64("rate_hz", 0);
        assert_eq!(e.unwrap(), 10);
    }

    #[test]
    fn malformed_files_name_file_and_line() {
        let e = ParamFile::parse("bad.yaml", "a:\n  ros__parameters:\n    x: [1, 2\n").unwrap_err();
        assert!(
            matches!(e, ParamError::File { ref path, line, .. } if path == "bad.yaml" && line >= 3),
            "{e}"
        );
        let e = ParamFile::parse("bad.yaml", "a:\n  ros__parameters: 5\n").unwrap_err();
        assert!(matches!(e, ParamError::File { line: 2, .. }), "{e}");
        let e = ParamFile::parse("bad.yaml", "a:\n  ros__parameters:\n    x:\n").unwrap_err();
        assert!(
            e.to_string().contains("'x' has no value") && e.to_string().contains("line 3"),
            "{e}"
        );
        let e = ParamFile::parse("bad.yaml", "- 1\n- 2\n").unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
        let e = ParamFile::parse("bad.yaml", "a: 3\n").unwrap_err();
        assert!(e.to_string().contains("'a' must be a mapping"), "{e}");
        let e = ParamFile::parse("bad.yaml", "a b:\n  ros__parameters: {x: 1}\n").unwrap_err();
        assert!(e.to_string().contains("invalid node name pattern"), "{e}");
    }

    #[test]
    fn overrides_apply_in_order() {
        let file = ParamFile::parse("f.yaml", FILE).unwrap();
        let rules = vec![
            ParamRule::Override {
                node: None,
                name: "rate_hz".into(),
                value: ParamValue::Integer(1),
            },
            ParamRule::File(file),
            ParamRule::Override {
                node: Some("eslas_sim".into()),
                name: "seed".into(),
                value: ParamValue::Integer(3),
            },
            ParamRule::Override {
                node: Some("other".into()),
                name: "seed".into(),
                value: ParamValue::Integer(4),
            },
        ];
        let p = Parameters::resolve(&rules, "/eslas_sim", "eslas_sim");
        assert_eq!(p.get_f64("rate_hz", 0.0).unwrap(), 20.5); // the file came later
        assert_eq!(p.get_i64("seed", 0).unwrap(), 3);
        assert_eq!(p.get("seed").unwrap().source.origin, "command line");
    }

    #[test]
    fn cli_values_are_yaml_typed() {
        assert_eq!(ParamValue::parse_cli("1").unwrap(), ParamValue::Integer(1));
        assert_eq!(
            ParamValue::parse_cli("1.5").unwrap(),
            ParamValue::Double(1.5)
        );
        assert_eq!(
            ParamValue::parse_cli("true").unwrap(),
            ParamValue::Bool(true)
        );
        assert_eq!(
            ParamValue::parse_cli("hello").unwrap(),
            ParamValue::String("hello".into())
        );
        assert_eq!(
            ParamValue::parse_cli("'1'").unwrap(),
            ParamValue::String("1".into())
        );
        assert_eq!(
            ParamValue::parse_cli("[1, 2]").unwrap(),
            ParamValue::IntegerArray(vec![1, 2])
        );
        assert_eq!(
            ParamValue::parse_cli("[a, b]").unwrap(),
            ParamValue::StringArray(vec!["a".into(), "b".into()])
        );
        assert!(ParamValue::parse_cli("[1, 2").is_err());
        assert!(ParamValue::parse_cli("{a: 1}").is_err());
    }

    #[test]
    #[cfg(feature = "dds")]
    fn unused_and_ros_values() {
        let p = params("/eslas_sim");
        p.get_f64("rate_hz", 0.0).unwrap();
        let unused = p.unused();
        assert!(unused.contains(&"pucks".to_string()) && !unused.contains(&"rate_hz".to_string()));
        let ros = p.ros_values();
        assert!(ros.iter().any(|(n, v)| n == "world.size_m"
            && *v == ros2_client::ParameterValue::DoubleArray(vec![4.0, 3.5])));
        assert!(!ros.iter().any(|(n, _)| n == "drives"));
    }

    #[test]
    fn namespace_misses_are_reported() {
        let file = ParamFile::parse("ctf.yaml", FILE).unwrap();
        let rules = vec![ParamRule::File(file)];
        let misses = namespace_misses(&rules, "/robot3/eslas_sim");
        assert_eq!(misses.len(), 3, "{misses:?}"); // eslas_sim, /robot1/eslas_sim, /robot2/eslas_sim
        assert!(
            misses[0].contains("'/eslas_sim'") && misses[0].contains("/**/eslas_sim"),
            "{}",
            misses[0]
        );
        assert!(namespace_misses(&rules, "/eslas_sim").is_empty()); // its own section applies
        assert!(namespace_misses(&rules, "/robot1/eslas_sim").is_empty());
        assert!(namespace_misses(&rules, "/x/eslas_amaf").is_empty()); // /**/eslas_amaf applies
    }

    #[test]
    fn patterns() {
        assert!(node_pattern_matches("/**", "/a"));
        assert!(node_pattern_matches("/**", "/ns/a"));
        assert!(node_pattern_matches("/*/a", "/ns/a"));
        assert!(!node_pattern_matches("/*/a", "/a"));
        assert!(node_pattern_matches("/ns/eslas_*", "/ns/eslas_sim"));
        assert!(!node_pattern_matches("/a", "/ns/a"));
        assert!(node_pattern_matches("/ns/**", "/ns/a"));
    }
}
