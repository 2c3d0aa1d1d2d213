//! The ROS 2 parameter services of a node, served as rclcpp serves them (`ros2 param list /
//! get / describe / set / dump`), with our own declarations instead of ros2-client's (which
//! knows neither descriptions, ranges nor `read_only`, and declares at node creation, before
//! a node has read its configuration).
//!
//! What a node declares ([`ParamSpec`]): every parameter it reads, with its **effective**
//! value (the default when no file or `-p` set it), a description (unit and range), its
//! range, and `read_only` unless it takes effect at run time. A parameter that was set but
//! that the node does not read is not declared (the node warns about it instead:
//! [`crate::Node::warn_unused_params`]). Each declaration is published on
//! `/parameter_events` (`new_parameters`, as rclcpp does at start-up) and each accepted set
//! too (`changed_parameters`).
//!
//! A set request is answered per parameter with success or the reason: not declared,
//! read-only, wrong type (an integer is accepted for a double, as a YAML file would be),
//! outside its range, or refused by the parameter's own check. An accepted value is stored
//! (so `get` shows it) and handed to the node's loop as a [`ParamChange`]
//! ([`crate::Node::param_changes`]); the runtime applies `log_level` itself.
//!
//! Services (types `rcl_interfaces/srv/*`, names under the node's fully qualified name):
//! `~/list_parameters`, `~/get_parameters`, `~/get_parameter_types`, `~/describe_parameters`,
//! `~/set_parameters`, `~/set_parameters_atomically`. They answer clients of every RMW
//! (both request layouts: vendor/ros2-client/ESLAS-PATCH.md).

use crate::params::ParamValue;
use ros2_client::parameters::raw;
use ros2_client::rcl_interfaces as srv;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// The numeric range of a parameter (`rcl_interfaces/msg/FloatingPointRange`,
/// `IntegerRange`), inclusive; `step` 0 means any value in between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// A double in `[from, to]`.
    Floating {
        /// Lowest value.
        from: f64,
        /// Highest value.
        to: f64,
        /// Step (0: none).
        step: f64,
    },
    /// An integer in `[from, to]`.
    Integer {
        /// Lowest value.
        from: i64,
        /// Highest value.
        to: i64,
        /// Step (0: none).
        step: i64,
    },
}

impl Range {
    /// A double in `[from, to]`, any value in between.
    pub fn floating(from: f64, to: f64) -> Range {
        Range::Floating {
            from,
            to,
            step: 0.0,
        }
    }

    /// Is `v` inside (an integer counts as a double)?
    fn contains(&self, v: &ParamValue) -> bool {
        match (self, v) {
            (Range::Floating { from, to, .. }, ParamValue::Double(d)) => *from <= *d && *d <= *to,
            (Range::Integer { from, to, .. }, ParamValue::Integer(i)) => *from <= *i && *i <= *to,
            _ => true,
        }
    }

    fn text(&self) -> String {
        match self {
            Range::Floating { from, to, .. } => format!("[{from}, {to}]"),
            Range::Integer { from, to, .. } => format!("[{from}, {to}]"),
        }
    }
}

/// A check a settable parameter's new value must pass (beyond type and range); `Err` is the
/// reason given to the client.
pub type Check = Arc<dyn Fn(&ParamValue) -> Result<(), String> + Send + Sync>;

/// One declared parameter.
#[derive(Clone)]
pub struct ParamSpec {
    /// Full name (`drive.excitation.threshold`).
    pub name: String,
    /// Effective value.
    pub value: ParamValue,
    /// What it is, with unit and range.
    pub description: String,
    /// Constraints in words (`one of: debug, info, warn, error, fatal`).
    pub additional_constraints: String,
    /// Cannot change at run time (read at start-up).
    pub read_only: bool,
    /// Numeric range, if any (checked on set).
    pub range: Option<Range>,
    /// Extra check on set.
    pub check: Option<Check>,
    /// May a set change the value's type (e.g. a double or `off`)? The check then decides.
    pub dynamic_typing: bool,
}

impl std::fmt::Debug for ParamSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParamSpec")
            .field("name", &self.name)
            .field("value", &self.value)
            .field("read_only", &self.read_only)
            .field("range", &self.range)
            .finish()
    }
}

impl ParamSpec {
    /// A read-only parameter (read at start-up).
    pub fn read_only(name: &str, value: ParamValue, description: &str) -> ParamSpec {
        ParamSpec {
            name: name.to_string(),
            value,
            description: description.to_string(),
            additional_constraints: String::new(),
            read_only: true,
            range: None,
            check: None,
            dynamic_typing: false,
        }
    }

    /// A parameter that can be set at run time.
    pub fn settable(name: &str, value: ParamValue, description: &str) -> ParamSpec {
        ParamSpec {
            read_only: false,
            ..Self::read_only(name, value, description)
        }
    }

    /// With a range (checked on set).
    pub fn with_range(mut self, range: Range) -> ParamSpec {
        self.range = Some(range);
        self
    }

    /// With constraints in words and a check of new values.
    pub fn with_check(
        mut self,
        constraints: &str,
        check: impl Fn(&ParamValue) -> Result<(), String> + Send + Sync + 'static,
    ) -> ParamSpec {
        self.additional_constraints = constraints.to_string();
        self.check = Some(Arc::new(check));
        self
    }

    fn descriptor(&self) -> raw::ParameterDescriptor {
        let (floating_point_range, integer_range) = match self.range {
            Some(Range::Floating { from, to, step }) => (
                vec![raw::FloatingPointRange {
                    from_value: from,
                    to_value: to,
                    step,
                }],
                vec![],
            ),
            Some(Range::Integer { from, to, step }) => (
                vec![],
                vec![raw::IntegerRange {
                    from_value: from,
                    to_value: to,
                    step,
                }],
            ),
            None => (vec![], vec![]),
        };
        raw::ParameterDescriptor {
            name: self.name.clone(),
            r#type: ros_type(&self.value),
            description: self.description.clone(),
            additional_constraints: self.additional_constraints.clone(),
            read_only: self.read_only,
            dynamic_typing: self.dynamic_typing,
            floating_point_range,
            integer_range,
        }
    }
}

/// A parameter value a client set and the node accepted, for the node's loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamChange {
    /// Full name.
    pub name: String,
    /// New value (a double parameter set with an integer arrives as a double).
    pub value: ParamValue,
}

fn ros_type(v: &ParamValue) -> u8 {
    use raw::ParameterType as T;
    match v {
        ParamValue::Bool(_) => T::BOOL,
        ParamValue::Integer(_) => T::INTEGER,
        ParamValue::Double(_) => T::DOUBLE,
        ParamValue::String(_) => T::STRING,
        ParamValue::BoolArray(_) => T::BOOL_ARRAY,
        ParamValue::IntegerArray(_) => T::INTEGER_ARRAY,
        ParamValue::DoubleArray(_) => T::DOUBLE_ARRAY,
        ParamValue::StringArray(_) => T::STRING_ARRAY,
        ParamValue::Other(_) => T::NOT_SET,
    }
}

/// The wire form of a value (`NOT_SET` for [`ParamValue::Other`]).
pub fn to_raw(v: &ParamValue) -> raw::ParameterValue {
    match v.to_ros() {
        Some(p) => p.into(),
        None => ros2_client::ParameterValue::NotSet.into(),
    }
}

/// A value from the wire (`None` for `NOT_SET` and byte arrays, which no ESLAS parameter is).
pub fn from_raw(v: &raw::ParameterValue) -> Option<ParamValue> {
    use ros2_client::ParameterValue as P;
    Some(match P::from(v.clone()) {
        P::NotSet | P::ByteArray(_) => return None,
        P::Boolean(b) => ParamValue::Bool(b),
        P::Integer(i) => ParamValue::Integer(i),
        P::Double(d) => ParamValue::Double(d),
        P::String(s) => ParamValue::String(s),
        P::BooleanArray(a) => ParamValue::BoolArray(a),
        P::IntegerArray(a) => ParamValue::IntegerArray(a),
        P::DoubleArray(a) => ParamValue::DoubleArray(a),
        P::StringArray(a) => ParamValue::StringArray(a),
    })
}

/// The declared parameters of one node and the rules of a set: the DDS-free core of the
/// parameter services (unit-tested without a participant).
#[derive(Default)]
pub struct ParamRegistry {
    entries: Mutex<BTreeMap<String, ParamSpec>>,
}

/// What one declaration or set changed, for `/parameter_events`.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Changes {
    /// Declared for the first time.
    pub new: Vec<(String, ParamValue)>,
    /// Value changed.
    pub changed: Vec<(String, ParamValue)>,
}

impl Changes {
    /// Nothing changed?
    pub fn is_empty(&self) -> bool {
        self.new.is_empty() && self.changed.is_empty()
    }
}

impl ParamRegistry {
    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, ParamSpec>> {
        self.entries.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Declares (or re-declares, e.g. with a better description) parameters.
    pub fn declare(&self, specs: Vec<ParamSpec>) -> Changes {
        let mut entries = self.lock();
        let mut changes = Changes::default();
        for spec in specs {
            match entries.get(&spec.name) {
                None => changes.new.push((spec.name.clone(), spec.value.clone())),
                Some(old) if old.value != spec.value => changes
                    .changed
                    .push((spec.name.clone(), spec.value.clone())),
                Some(_) => {}
            }
            entries.insert(spec.name.clone(), spec);
        }
        changes
    }

    /// Is `name` declared?
    pub fn has(&self, name: &str) -> bool {
        self.lock().contains_key(name)
    }

    /// The value of `name`.
    pub fn get(&self, name: &str) -> Option<ParamValue> {
        self.lock().get(name).map(|s| s.value.clone())
    }

    /// The declared names, sorted.
    pub fn names(&self) -> Vec<String> {
        self.lock().keys().cloned().collect()
    }

    /// Checks a set of `name` to `value` without applying it: the value to store (an
    /// integer given for a double becomes a double), or the reason it is refused.
    pub fn check_set(&self, name: &str, value: &ParamValue) -> Result<ParamValue, String> {
        let entries = self.lock();
        let Some(spec) = entries.get(name) else {
            return Err(format!("parameter '{name}' is not declared by this node"));
        };
        if spec.read_only {
            return Err(format!(
                "parameter '{name}' is read-only: the node reads it at start-up (set it in the parameter file or with -p and restart)"
            ));
        }
        let value = match (&spec.value, value) {
            (ParamValue::Double(_), ParamValue::Integer(i)) => ParamValue::Double(*i as f64),
            (_, ParamValue::Integer(i)) if spec.dynamic_typing => ParamValue::Double(*i as f64),
            (_, new) if spec.dynamic_typing => new.clone(),
            (old, new) if std::mem::discriminant(old) != std::mem::discriminant(new) => {
                return Err(format!(
                    "parameter '{name}' is of type {}, setting it to {} is not allowed",
                    old.type_name(),
                    new.type_name()
                ))
            }
            (_, new) => new.clone(),
        };
        if let ParamValue::Double(d) = value {
            if !d.is_finite() {
                return Err(format!("parameter '{name}' must be finite, found {d}"));
            }
        }
        if let Some(r) = &spec.range {
            if !r.contains(&value) {
                return Err(format!(
                    "parameter '{name}': value {} is not within its range {}",
                    show(&value),
                    r.text()
                ));
            }
        }
        if let Some(check) = &spec.check {
            check(&value).map_err(|e| format!("parameter '{name}': {e}"))?;
        }
        Ok(value)
    }

    /// Stores an accepted value (from [`ParamRegistry::check_set`]).
    fn store(&self, name: &str, value: ParamValue) {
        if let Some(spec) = self.lock().get_mut(name) {
            spec.value = value;
        }
    }

    /// Answers `ListParameters` as rclcpp does: with no prefixes every name with fewer than
    /// `depth` dots (`depth` 0: all); else the names equal to a prefix or under `prefix.`
    /// within `depth` further levels. `prefixes` are the names' namespaces.
    pub fn list(&self, prefixes: &[String], depth: u64) -> srv::ListParametersResult {
        let within = |rest: &str| depth == 0 || (rest.matches('.').count() as u64) < depth;
        let mut out = srv::ListParametersResult {
            names: vec![],
            prefixes: vec![],
        };
        for name in self.lock().keys() {
            let hit = (prefixes.is_empty() && within(name))
                || prefixes.iter().any(|p| {
                    name == p
                        || name
                            .strip_prefix(p.as_str())
                            .and_then(|r| r.strip_prefix('.'))
                            .is_some_and(within)
                });
            if hit {
                out.names.push(name.clone());
                if let Some((ns, _)) = name.rsplit_once('.') {
                    if !out.prefixes.iter().any(|p| p == ns) {
                        out.prefixes.push(ns.to_string());
                    }
                }
            }
        }
        out
    }

    fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        let entries = self.lock();
        names
            .iter()
            .map(|n| match entries.get(n) {
                Some(s) => s.descriptor(),
                None => raw::ParameterDescriptor {
                    name: n.clone(),
                    r#type: raw::ParameterType::NOT_SET,
                    description: String::new(),
                    additional_constraints: String::new(),
                    read_only: false,
                    dynamic_typing: false,
                    floating_point_range: vec![],
                    integer_range: vec![],
                },
            })
            .collect()
    }
}

fn show(v: &ParamValue) -> String {
    match v {
        ParamValue::Double(d) => format!("{d}"),
        ParamValue::Integer(i) => format!("{i}"),
        ParamValue::String(s) => format!("'{s}'"),
        other => other.type_name().to_string(),
    }
}

/// The parameter services of one node over DDS.
pub(crate) struct ParamServices {
    pub registry: Arc<ParamRegistry>,
    events: crate::node::Publisher<ParameterEvent>,
    node_fqn: String,
    clock: crate::time::Clock,
}

/// `rcl_interfaces/msg/ParameterEvent` (the fields of ros2-client's raw type; a type of
/// our own so that it is a [`eslas_msgs::RosMessage`]).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ParameterEvent {
    /// When.
    pub stamp: eslas_msgs::builtin_interfaces::Time,
    /// Fully qualified node name.
    pub node: String,
    /// Declared.
    pub new_parameters: Vec<raw::Parameter>,
    /// Set.
    pub changed_parameters: Vec<raw::Parameter>,
    /// Undeclared.
    pub deleted_parameters: Vec<raw::Parameter>,
}

impl eslas_msgs::RosMessage for ParameterEvent {
    const PACKAGE: &'static str = "rcl_interfaces";
    const NAME: &'static str = "ParameterEvent";
    const DEFINITION: &'static str = "builtin_interfaces/Time stamp\nstring node\nParameter[] new_parameters\nParameter[] changed_parameters\nParameter[] deleted_parameters\n";
}

impl ParamServices {
    pub fn new(
        registry: Arc<ParamRegistry>,
        events: crate::node::Publisher<ParameterEvent>,
        node_fqn: String,
        clock: crate::time::Clock,
    ) -> Self {
        Self {
            registry,
            events,
            node_fqn,
            clock,
        }
    }

    /// Publishes `changes` on `/parameter_events` (nothing when empty).
    pub fn publish(&self, changes: &Changes) {
        if changes.is_empty() {
            return;
        }
        let now = self.clock.now();
        let param = |(n, v): &(String, ParamValue)| raw::Parameter {
            name: n.clone(),
            value: to_raw(v),
        };
        let ev = ParameterEvent {
            stamp: now,
            node: self.node_fqn.clone(),
            new_parameters: changes.new.iter().map(param).collect(),
            changed_parameters: changes.changed.iter().map(param).collect(),
            deleted_parameters: vec![],
        };
        if let Err(e) = self.events.publish(ev) {
            tracing::warn!(target: "eslas", "publishing /parameter_events: {e}");
        }
    }

    /// Sets `params` one by one (each answered on its own, as `SetParameters`), or all or
    /// none (`atomic`, as `SetParametersAtomically`). Accepted values are stored, published
    /// and sent to `sink`.
    pub fn set(
        &self,
        params: &[raw::Parameter],
        atomic: bool,
        sink: &dyn Fn(ParamChange),
    ) -> Vec<raw::SetParametersResult> {
        let checked: Vec<Result<ParamValue, String>> = params
            .iter()
            .map(|p| match from_raw(&p.value) {
                Some(v) => self.registry.check_set(&p.name, &v),
                None => Err(format!(
                    "parameter '{}': this node cannot undeclare parameters or take byte arrays",
                    p.name
                )),
            })
            .collect();
        let refused = checked.iter().find_map(|c| c.as_ref().err().cloned());
        let mut changes = Changes::default();
        let mut results = Vec::with_capacity(params.len());
        for (p, c) in params.iter().zip(checked) {
            let apply = match (&c, atomic, &refused) {
                (Ok(_), true, Some(_)) => {
                    Err("another parameter of this atomic set was refused".to_string())
                }
                _ => c,
            };
            results.push(match apply {
                Ok(v) => {
                    self.registry.store(&p.name, v.clone());
                    changes.changed.push((p.name.clone(), v.clone()));
                    sink(ParamChange {
                        name: p.name.clone(),
                        value: v,
                    });
                    raw::SetParametersResult {
                        successful: true,
                        reason: String::new(),
                    }
                }
                Err(reason) => raw::SetParametersResult {
                    successful: false,
                    reason,
                },
            });
        }
        self.publish(&changes);
        results
    }

    /// Answers `GetParameters` (`NOT_SET` for names not declared).
    pub fn get(&self, names: &[String]) -> Vec<raw::ParameterValue> {
        names
            .iter()
            .map(|n| match self.registry.get(n) {
                Some(v) => to_raw(&v),
                None => ros2_client::ParameterValue::NotSet.into(),
            })
            .collect()
    }

    /// Answers `GetParameterTypes`.
    pub fn types(&self, names: &[String]) -> Vec<u8> {
        names
            .iter()
            .map(|n| {
                self.registry
                    .get(n)
                    .map(|v| ros_type(&v))
                    .unwrap_or(raw::ParameterType::NOT_SET)
            })
            .collect()
    }

    /// Answers `DescribeParameters`.
    pub fn describe(&self, names: &[String]) -> Vec<raw::ParameterDescriptor> {
        self.registry.describe(names)
    }
}

/// Descriptions of parameters from the doc comments of a configuration's source
/// (`include_str!("config.rs")`): for every field, the `/// text` lines right above a line
/// `name: Type,` (optionally `pub`). Keys: the field name (`max_s`), when every struct that
/// documents a field of that name says the same (else it is left out, so a description
/// never belongs to another parameter); and `parent.field` (`commitment.max_s`) for every
/// field `parent` whose type names the field's struct, which tells same-named fields of
/// different structs apart. [`describe`] looks a parameter up.
pub fn field_docs(sources: &[&str]) -> BTreeMap<String, String> {
    // (struct, field) -> doc; field -> type text
    let mut fields: Vec<(String, String, String, Option<String>)> = Vec::new();
    for src in sources {
        let mut pending: Vec<&str> = Vec::new();
        let mut current = String::new();
        for line in src.lines() {
            let t = line.trim();
            if let Some(doc) = t.strip_prefix("///") {
                pending.push(doc.trim());
                continue;
            }
            if t.starts_with("#[") {
                continue;
            }
            let decl = t.strip_prefix("pub ").unwrap_or(t);
            if let Some(rest) = decl.strip_prefix("struct ") {
                current = rest
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .next()
                    .unwrap_or("")
                    .to_string();
                pending.clear();
                continue;
            }
            let field = decl.split_once(':').filter(|(n, ty)| {
                let n = n.trim();
                !n.is_empty()
                    && n.chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                    && ty.trim_end().ends_with(',')
            });
            if let Some((name, ty)) = field {
                let doc = (!pending.is_empty()).then(|| pending.join(" "));
                fields.push((
                    current.clone(),
                    name.trim().to_string(),
                    ty.trim().to_string(),
                    doc,
                ));
            }
            pending.clear();
        }
    }
    let mut by_name: BTreeMap<String, Option<String>> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for (owner, name, _, doc) in &fields {
        let Some(doc) = doc else { continue };
        by_name
            .entry(name.clone())
            .and_modify(|d| {
                if d.as_deref() != Some(doc.as_str()) {
                    *d = None;
                }
            })
            .or_insert(Some(doc.clone()));
        if owner.is_empty() {
            continue;
        }
        for (_, parent, ty, _) in &fields {
            let names_owner = ty
                .split(|c: char| !c.is_alphanumeric() && c != '_')
                .any(|w| w == owner);
            if names_owner {
                out.insert(format!("{parent}.{name}"), doc.clone());
            }
        }
    }
    for (k, v) in by_name {
        if let Some(v) = v {
            out.insert(k, v);
        }
    }
    out
}

/// The description of parameter `name` (`a.b.c`) in `docs` ([`field_docs`]): by its last
/// two segments (`b.c`), else its last (`c`), else, for an entry of a map (`b.c` with
/// `c` a key), the map's description naming the entry.
pub fn describe(docs: &BTreeMap<String, String>, name: &str) -> Option<String> {
    let segs: Vec<&str> = name.split('.').collect();
    let n = segs.len();
    if n >= 2 {
        if let Some(d) = docs.get(&format!("{}.{}", segs[n - 2], segs[n - 1])) {
            return Some(d.clone());
        }
    }
    if let Some(d) = docs.get(segs[n - 1]) {
        return Some(d.clone());
    }
    if n >= 2 {
        let parent = if n >= 3 {
            docs.get(&format!("{}.{}", segs[n - 3], segs[n - 2]))
        } else {
            None
        };
        if let Some(d) = parent.or_else(|| docs.get(segs[n - 2])) {
            return Some(format!("{d} Entry '{}'.", segs[n - 1]));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn registry() -> ParamRegistry {
        let r = ParamRegistry::default();
        r.declare(vec![
            ParamSpec::read_only("dt_s", ParamValue::Double(0.1), "step, s"),
            ParamSpec::settable("real_time_factor", ParamValue::Double(1.0), "speed")
                .with_range(Range::floating(0.01, 1000.0)),
            ParamSpec::settable("log_level", ParamValue::String("info".into()), "level")
                .with_check("one of: debug, info", |v| match v {
                    ParamValue::String(s) if s == "debug" || s == "info" => Ok(()),
                    _ => Err("must be one of: debug, info".into()),
                }),
        ]);
        r
    }

    #[test]
    fn sets_are_answered_with_success_or_a_reason() {
        let r = registry();
        assert_eq!(
            r.check_set("real_time_factor", &ParamValue::Integer(5)),
            Ok(ParamValue::Double(5.0))
        );
        let e = r.check_set("dt_s", &ParamValue::Double(0.2)).unwrap_err();
        assert!(e.contains("read-only"), "{e}");
        let e = r.check_set("nope", &ParamValue::Double(0.2)).unwrap_err();
        assert!(e.contains("not declared"), "{e}");
        let e = r
            .check_set("real_time_factor", &ParamValue::Double(0.0))
            .unwrap_err();
        assert!(e.contains("range [0.01, 1000]"), "{e}");
        let e = r
            .check_set("real_time_factor", &ParamValue::String("x".into()))
            .unwrap_err();
        assert!(e.contains("type double"), "{e}");
        let e = r
            .check_set("real_time_factor", &ParamValue::Double(f64::NAN))
            .unwrap_err();
        assert!(e.contains("finite"), "{e}");
        let e = r
            .check_set("log_level", &ParamValue::String("loud".into()))
            .unwrap_err();
        assert!(e.contains("one of"), "{e}");
    }

    #[test]
    fn declarations_report_new_and_changed() {
        let r = registry();
        let c = r.declare(vec![
            ParamSpec::read_only("dt_s", ParamValue::Double(0.05), "step, s"),
            ParamSpec::read_only("seed", ParamValue::Integer(3), "seed"),
        ]);
        assert_eq!(c.new, vec![("seed".to_string(), ParamValue::Integer(3))]);
        assert_eq!(
            c.changed,
            vec![("dt_s".to_string(), ParamValue::Double(0.05))]
        );
    }

    #[test]
    fn list_follows_rclcpp() {
        let r = ParamRegistry::default();
        r.declare(
            ["a", "b.c", "b.d.e"]
                .iter()
                .map(|n| ParamSpec::read_only(n, ParamValue::Bool(true), ""))
                .collect(),
        );
        assert_eq!(r.list(&[], 0).names, vec!["a", "b.c", "b.d.e"]);
        assert_eq!(r.list(&[], 1).names, vec!["a"]);
        let l = r.list(&["b".to_string()], 1);
        assert_eq!(l.names, vec!["b.c"]);
        assert_eq!(l.prefixes, vec!["b"]);
    }

    #[test]
    fn field_docs_are_read_from_source() {
        let src = "pub struct A {\n    /// Step of the simulation, s (> 0).\n    pub dt_s: f64,\n    /// Same name,\n    /// other text.\n    #[serde(default)]\n    n: u32,\n    /// B's.\n    pub b: Option<B>,\n    /// Per property, m.\n    pub limits: BTreeMap<String, f64>,\n}\nstruct B {\n    /// Other doc.\n    n: u32,\n    m: u8,\n}\n";
        let d = field_docs(&[src]);
        assert_eq!(d["dt_s"], "Step of the simulation, s (> 0).");
        assert!(!d.contains_key("n"), "ambiguous");
        assert_eq!(d["b.n"], "Other doc.", "told apart by the parent field");
        assert!(!d.contains_key("m"), "undocumented");
        assert_eq!(describe(&d, "x.b.n").as_deref(), Some("Other doc."));
        assert_eq!(
            describe(&d, "dt_s").as_deref(),
            Some("Step of the simulation, s (> 0).")
        );
        assert_eq!(
            describe(&d, "limits.angle").as_deref(),
            Some("Per property, m. Entry 'angle'.")
        );
        assert_eq!(describe(&d, "n"), None);
    }
}
