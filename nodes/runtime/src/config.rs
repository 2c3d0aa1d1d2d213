//! One configuration loader for every layer: a typed, nested serde struct read from a
//! node's [`Parameters`] with ROS 2 parameter names.
//!
//! A layer declares its configuration as `#[derive(Deserialize)] #[serde(default)]` structs
//! and reads it with [`load`]:
//!
//! | Rust | parameter(s) |
//! |---|---|
//! | field `max_s` of a nested struct field `commitment` | `commitment.max_s` (dots, as rclcpp flattens nested YAML) |
//! | `f64` | a double (an integer is accepted) |
//! | `u32`, `usize`, `i64`, ... | an integer in the type's range |
//! | `bool`, `String` | a bool, a string |
//! | an enum of unit variants (`#[serde(rename_all = "snake_case")]`) | a string naming the variant |
//! | `Vec<T>` | an array (`[]` is an empty list) |
//! | `BTreeMap<String, T>` | the names under a prefix (`drive.a.*`, `drive.b.*` is `{a, b}`) |
//! | `Option<T>` | [`OFF`] (the string `off`) is `None`; a value (or, for a struct, any of its nested parameters) is `Some` |
//!
//! A parameter that is not set keeps the value of the struct's `Default` (for a field inside
//! an `Option<Struct>` that is set, the nested struct's own `Default`). Only the names the
//! structs declare are read: any other name (a typo) stays unread, and the node reports it
//! with [`Parameters::unused`] (`Node::warn_unused_params`) as a warning.
//!
//! Every error is a [`ConfigError`] naming the parameter, its file and line, what was found
//! and what is allowed (the expected type, the enum's variants, the range). Checks the types
//! cannot express (ranges, relations) return a [`Violation`] naming the parameter; [`locate`]
//! adds its file and line.
//!
//! Why a deserializer of our own: the crates that deserialize serde structs from ROS 2
//! parameters bind to an rclrs/rclcpp parameter server (this project uses no ROS client
//! library), and the generic ones (serde_yaml, config, figment) read YAML text, not the
//! flattened, typed parameters of a node, and lose the file and line of the value the node
//! really got (a `-p name:=value` override, the `/**` section or the node's own section).

use crate::params::{ParamError, ParamSource, ParamValue, Parameters};
use crate::yaml::MarkedYaml;
use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use std::fmt;

/// The value that turns an `Option` setting off (`commitment: off`).
pub const OFF: &str = "off";

/// A bad configuration: the one error of [`load`] and [`locate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A parameter has a wrong type or value, or a required one is not set.
    #[error("parameter '{name}' ({at}): found {found}; allowed: {allowed}")]
    Invalid {
        /// Full parameter name (`commitment.max_s`).
        name: String,
        /// Where it was set (`config/ctf.yaml:91`, `command line`, `default`, `not set`).
        at: ParamSource,
        /// What was found.
        found: String,
        /// What is allowed.
        allowed: String,
    },
    /// Parameters, each valid on its own, that do not fit together (e.g. of two layers).
    #[error("{}", conflict_text(.params, .reason))]
    Conflict {
        /// The parameters involved, with where each was set (names may carry their node:
        /// `eslas_amaf: trials.max_ticks`).
        params: Vec<(String, ParamSource)>,
        /// Why they conflict and what is allowed.
        reason: String,
    },
    /// A parameter file could not be read or parsed, or a getter failed.
    #[error(transparent)]
    Param(#[from] ParamError),
}

fn conflict_text(params: &[(String, ParamSource)], reason: &str) -> String {
    let names: Vec<String> = params
        .iter()
        .map(|(n, at)| format!("'{n}' ({at})"))
        .collect();
    format!("parameters {}: {reason}", names.join(" and "))
}

/// A value a layer's own check rejects (a range, a relation between its fields), before its
/// file and line are known; [`locate`] makes it a [`ConfigError`].
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Parameter name relative to the layer's parameters (`commitment.max_s`).
    pub name: String,
    /// The value found, printed.
    pub found: String,
    /// What is allowed (`a double > 0`).
    pub allowed: String,
}

impl Violation {
    /// A violation of `name`.
    pub fn new(
        name: impl Into<String>,
        found: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            found: found.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Where `name` (relative to `params`) was set, for an error about it: its source, the
/// first source under it for a prefix, or `default` when it is not set.
pub fn source_of(params: &Parameters, name: &str) -> ParamSource {
    params.source_of(name).unwrap_or(ParamSource {
        origin: "default".into(),
        line: 0,
    })
}

/// The [`ConfigError`] of a layer's [`Violation`], with the parameter's full name and the
/// file and line it was set at (`default` when it was not set).
pub fn locate(params: &Parameters, v: Violation) -> ConfigError {
    ConfigError::Invalid {
        name: params.full_name(&v.name),
        at: source_of(params, &v.name),
        found: v.found,
        allowed: v.allowed,
    }
}

/// Reads the configuration `T` from `params` (see the module docs for the names and types).
/// Only the names `T` declares are read, so every other name stays in
/// [`Parameters::unused`].
pub fn load<T: DeserializeOwned>(params: &Parameters) -> Result<T, ConfigError> {
    T::deserialize(Tree {
        view: params.clone(),
    })
    .map_err(|e| {
        let e = if e.at.is_some() {
            e
        } else if e.missing {
            let name = e.name.clone().unwrap_or_default();
            e.located(params.full_name(&name), not_set())
        } else {
            e.located(params.full_name(""), source_of(params, ""))
        };
        ConfigError::Invalid {
            name: e.name.unwrap_or_default(),
            at: e.at.unwrap_or_else(not_set),
            found: e.found,
            allowed: e.allowed,
        }
    })
}

/// [`load`], and records the configuration's effective values (defaults included) in
/// `params` ([`Parameters::note_effective`]), so that the node declares what it runs with to
/// the ROS 2 parameter services (`ros2 param get` shows a default as the value in use).
pub fn load_effective<T: DeserializeOwned + serde::Serialize>(
    params: &Parameters,
) -> Result<T, ConfigError> {
    let cfg: T = load(params)?;
    params.note_effective(effective_values(&cfg));
    Ok(cfg)
}

/// The effective values of a configuration `config` (what a node runs with, defaults
/// included), flattened to ROS 2 parameter names as [`load`] reads them:
/// nested structs and maps join with `.`, `None` is [`OFF`], unit enum
/// variants are their names. Lists of mappings and empty lists have no ROS 2 parameter type
/// and are left out.
pub fn effective_values<T: serde::Serialize>(config: &T) -> Vec<(String, ParamValue)> {
    let mut out = Vec::new();
    if let Ok(v) = serde_json::to_value(config) {
        flatten_json("", &v, &mut out);
    }
    out
}

fn flatten_json(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, ParamValue)>) {
    use serde_json::Value as J;
    let leaf = |out: &mut Vec<(String, ParamValue)>, p: ParamValue| {
        if !prefix.is_empty() {
            out.push((prefix.to_string(), p));
        }
    };
    match v {
        J::Object(map) => {
            for (k, child) in map {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten_json(&name, child, out);
            }
        }
        J::Null => leaf(out, ParamValue::String(OFF.to_string())),
        J::Bool(b) => leaf(out, ParamValue::Bool(*b)),
        J::Number(n) => leaf(
            out,
            match n.as_i64() {
                Some(i) if !n.is_f64() => ParamValue::Integer(i),
                _ => ParamValue::Double(n.as_f64().unwrap_or(f64::NAN)),
            },
        ),
        J::String(s) => leaf(out, ParamValue::String(s.clone())),
        J::Array(items) => {
            let v = if items.is_empty() {
                None
            } else if items.iter().all(J::is_boolean) {
                Some(ParamValue::BoolArray(
                    items.iter().filter_map(J::as_bool).collect(),
                ))
            } else if items.iter().all(|i| i.is_i64() || i.is_u64()) {
                Some(ParamValue::IntegerArray(
                    items.iter().filter_map(J::as_i64).collect(),
                ))
            } else if items.iter().all(J::is_number) {
                Some(ParamValue::DoubleArray(
                    items.iter().filter_map(J::as_f64).collect(),
                ))
            } else if items.iter().all(J::is_string) {
                Some(ParamValue::StringArray(
                    items
                        .iter()
                        .filter_map(|s| s.as_str().map(str::to_string))
                        .collect(),
                ))
            } else {
                None
            };
            if let Some(v) = v {
                leaf(out, v);
            }
        }
    }
}

fn not_set() -> ParamSource {
    ParamSource {
        origin: "not set".into(),
        line: 0,
    }
}

/// The deserializer's error: what was found and what is allowed, located (name, source) by
/// the innermost parameter that knows it.
#[derive(Debug)]
struct DeError {
    name: Option<String>,
    at: Option<ParamSource>,
    found: String,
    allowed: String,
    /// A required field is absent (`name` is the field, relative to its struct).
    missing: bool,
}

impl DeError {
    fn new(found: impl Into<String>, allowed: impl Into<String>) -> Self {
        Self {
            name: None,
            at: None,
            found: found.into(),
            allowed: allowed.into(),
            missing: false,
        }
    }

    fn located(mut self, name: String, at: ParamSource) -> Self {
        self.name = Some(name);
        self.at = Some(at);
        self.missing = false;
        self
    }

    /// Locates an error raised inside the parameter (or prefix) `full` set at `at`.
    fn inside(self, full: &str, at: &ParamSource) -> Self {
        if self.at.is_some() {
            self
        } else if self.missing {
            let field = self.name.clone().unwrap_or_default();
            self.located(format!("{full}.{field}"), not_set())
        } else {
            self.located(full.to_string(), at.clone())
        }
    }
}

impl fmt::Display for DeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "found {}; allowed: {}", self.found, self.allowed)
    }
}

impl std::error::Error for DeError {}

impl de::Error for DeError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        DeError::new(msg.to_string(), "see the layer's documentation")
    }

    fn invalid_type(unexp: de::Unexpected<'_>, exp: &dyn de::Expected) -> Self {
        let found = match unexp {
            de::Unexpected::Map => "a group of nested parameters".to_string(),
            other => other.to_string(),
        };
        DeError::new(found, exp.to_string())
    }

    fn invalid_value(unexp: de::Unexpected<'_>, exp: &dyn de::Expected) -> Self {
        DeError::new(unexp.to_string(), exp.to_string())
    }

    fn invalid_length(len: usize, exp: &dyn de::Expected) -> Self {
        DeError::new(format!("{len} elements"), exp.to_string())
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        DeError::new(format!("'{variant}'"), one_of(expected))
    }

    fn missing_field(field: &'static str) -> Self {
        DeError {
            name: Some(field.to_string()),
            at: None,
            found: "nothing".into(),
            allowed: "a value (this parameter is required)".into(),
            missing: true,
        }
    }
}

fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    format!("one of {}", quoted.join(", "))
}

/// A printed parameter value, with its type (`string "high"`, `integer -1`).
fn describe(v: &ParamValue) -> String {
    match v {
        ParamValue::Bool(b) => format!("bool {b}"),
        ParamValue::Integer(i) => format!("integer {i}"),
        ParamValue::Double(d) => format!("double {d}"),
        ParamValue::String(s) => format!("string \"{s}\""),
        other => other.type_name().to_string(),
    }
}

/// A group of parameters: the root view or a prefix (`commitment`), deserialized as a
/// struct (its declared fields that are set) or a map (every first-level name).
struct Tree {
    view: Parameters,
}

/// The deserializer methods [`Tree`] and [`Leaf`] share: a newtype struct is read as its
/// content, an ignored value is skipped.
macro_rules! newtype_and_ignored {
    () => {
        fn deserialize_newtype_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            visitor: V,
        ) -> Result<V::Value, DeError> {
            visitor.visit_newtype_struct(self)
        }

        fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
            visitor.visit_unit()
        }
    };
}

impl<'de> de::Deserializer<'de> for Tree {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        self.deserialize_map(visitor)
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let keys = self.view.children();
        visitor.visit_map(Entries {
            view: self.view,
            keys,
            next: 0,
        })
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        let keys = fields
            .iter()
            .filter(|f| self.view.contains(f))
            .map(|f| f.to_string())
            .collect();
        visitor.visit_map(Entries {
            view: self.view,
            keys,
            next: 0,
        })
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_some(self)
    }

    newtype_and_ignored!();

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string
        bytes byte_buf unit unit_struct seq tuple tuple_struct enum identifier
    }
}

/// The entries of a [`Tree`]: each key with its value, a single parameter or a prefix.
struct Entries {
    view: Parameters,
    keys: Vec<String>,
    next: usize,
}

impl<'de> de::MapAccess<'de> for Entries {
    type Error = DeError;

    fn next_key_seed<K: de::DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, DeError> {
        match self.keys.get(self.next) {
            None => Ok(None),
            Some(k) => seed
                .deserialize(de::value::StrDeserializer::<DeError>::new(k))
                .map(Some),
        }
    }

    fn next_value_seed<V: de::DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, DeError> {
        let key = self.keys.get(self.next).cloned().unwrap_or_default();
        self.next += 1;
        seed.deserialize(Entry {
            view: self.view.clone(),
            key,
        })
    }
}

/// The value of `key` in `view`: a parameter ([`Leaf`]) or a prefix ([`Tree`]); errors
/// inside it get its full name and source.
struct Entry {
    view: Parameters,
    key: String,
}

enum Target {
    Leaf(Leaf),
    Tree(Tree),
}

impl Entry {
    fn full(&self) -> String {
        self.view.full_name(&self.key)
    }

    /// Reads the value (marking the parameter used).
    fn target(&self, optional: bool) -> Target {
        match self.view.get(&self.key) {
            Some(p) => Target::Leaf(Leaf {
                value: p.value.clone(),
                optional,
            }),
            None => Target::Tree(Tree {
                view: self.view.subtree(&self.key),
            }),
        }
    }
}

macro_rules! entry_forward {
    ($($method:ident ( $($arg:ident : $ty:ty),* ))*) => {
        $(
            fn $method<V: Visitor<'de>>(self, $($arg: $ty,)* visitor: V) -> Result<V::Value, DeError> {
                let full = self.full();
                let at = source_of(&self.view, &self.key);
                match self.target(false) {
                    Target::Leaf(l) => l.$method($($arg,)* visitor),
                    Target::Tree(t) => t.$method($($arg,)* visitor),
                }
                .map_err(|e| e.inside(&full, &at))
            }
        )*
    };
}

impl<'de> de::Deserializer<'de> for Entry {
    type Error = DeError;

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        let full = self.full();
        let at = source_of(&self.view, &self.key);
        match self.target(true) {
            Target::Leaf(l) if matches!(&l.value, ParamValue::String(s) if s == OFF) => {
                visitor.visit_none()
            }
            Target::Leaf(l) => visitor.visit_some(l),
            Target::Tree(t) => visitor.visit_some(t),
        }
        .map_err(|e| e.inside(&full, &at))
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        visitor.visit_unit()
    }

    entry_forward! {
        deserialize_any() deserialize_bool() deserialize_i8() deserialize_i16()
        deserialize_i32() deserialize_i64() deserialize_u8() deserialize_u16()
        deserialize_u32() deserialize_u64() deserialize_f32() deserialize_f64()
        deserialize_char() deserialize_str() deserialize_string() deserialize_bytes()
        deserialize_byte_buf() deserialize_unit() deserialize_seq() deserialize_map()
        deserialize_identifier()
        deserialize_unit_struct(name: &'static str)
        deserialize_newtype_struct(name: &'static str)
        deserialize_tuple(len: usize)
        deserialize_tuple_struct(name: &'static str, len: usize)
        deserialize_struct(name: &'static str, fields: &'static [&'static str])
        deserialize_enum(name: &'static str, variants: &'static [&'static str])
    }
}

/// One parameter value (or one element of an array parameter). `optional`: read for an
/// `Option`, so [`OFF`] is allowed too.
struct Leaf {
    value: ParamValue,
    optional: bool,
}

impl Leaf {
    fn wrong(&self, allowed: &str) -> DeError {
        let allowed = if self.optional {
            format!("{allowed}, or '{OFF}'")
        } else {
            allowed.to_string()
        };
        DeError::new(describe(&self.value), allowed)
    }

    fn integer(&self, min: i128, max: i128) -> Result<i64, DeError> {
        match &self.value {
            ParamValue::Integer(i) if (min..=max).contains(&i128::from(*i)) => Ok(*i),
            _ if min == 0 => Err(self.wrong(&format!("an integer in 0..={max}"))),
            _ => Err(self.wrong(&format!("an integer in {min}..={max}"))),
        }
    }

    fn elements(&self) -> Option<Vec<ParamValue>> {
        Some(match &self.value {
            ParamValue::BoolArray(v) => v.iter().map(|b| ParamValue::Bool(*b)).collect(),
            ParamValue::IntegerArray(v) => v.iter().map(|i| ParamValue::Integer(*i)).collect(),
            ParamValue::DoubleArray(v) => v.iter().map(|d| ParamValue::Double(*d)).collect(),
            ParamValue::StringArray(v) => v.iter().map(|s| ParamValue::String(s.clone())).collect(),
            ParamValue::Other(MarkedYaml::Seq { items, .. }) if items.is_empty() => Vec::new(),
            _ => return None,
        })
    }
}

macro_rules! leaf_int {
    ($($method:ident $t:ty => $visit:ident;)*) => {
        $(
            fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
                let i = self.integer(i128::from(<$t>::MIN), <$t>::MAX as i128)?;
                visitor.$visit(i)
            }
        )*
    };
}

impl<'de> de::Deserializer<'de> for Leaf {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.value {
            ParamValue::Bool(b) => visitor.visit_bool(b),
            ParamValue::Integer(i) => visitor.visit_i64(i),
            ParamValue::Double(d) => visitor.visit_f64(d),
            ParamValue::String(s) => visitor.visit_string(s),
            _ => self.deserialize_seq(visitor),
        }
    }

    fn deserialize_bool<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.value {
            ParamValue::Bool(b) => visitor.visit_bool(b),
            _ => Err(self.wrong("a bool")),
        }
    }

    leaf_int! {
        deserialize_i8 i8 => visit_i64;
        deserialize_i16 i16 => visit_i64;
        deserialize_i32 i32 => visit_i64;
        deserialize_i64 i64 => visit_i64;
        deserialize_u8 u8 => visit_i64;
        deserialize_u16 u16 => visit_i64;
        deserialize_u32 u32 => visit_i64;
        deserialize_u64 u64 => visit_i64;
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.value {
            ParamValue::Double(d) => visitor.visit_f64(d),
            ParamValue::Integer(i) => visitor.visit_f64(i as f64),
            _ => Err(self.wrong("a double")),
        }
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        self.deserialize_string(visitor)
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.value {
            ParamValue::String(s) => visitor.visit_string(s),
            _ => Err(self.wrong("a string")),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match &self.value {
            ParamValue::String(s) if s == OFF => visitor.visit_none(),
            _ => visitor.visit_some(Leaf {
                optional: true,
                ..self
            }),
        }
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, DeError> {
        match self.elements() {
            Some(items) => visitor.visit_seq(de::value::SeqDeserializer::new(
                items.into_iter().map(|value| Leaf {
                    value,
                    optional: false,
                }),
            )),
            None => Err(self.wrong("a list")),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, DeError> {
        match self.value {
            ParamValue::String(s) => visitor.visit_enum(s.into_deserializer()),
            _ => Err(self.wrong(&one_of(variants))),
        }
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, DeError> {
        let nested: Vec<String> = fields.iter().map(|f| format!(".{f}")).collect();
        Err(self.wrong(&format!("nested parameters {}", nested.join(", "))))
    }

    fn deserialize_map<V: Visitor<'de>>(self, _visitor: V) -> Result<V::Value, DeError> {
        Err(self.wrong("nested parameters (name.<key>.*)"))
    }

    newtype_and_ignored!();

    serde::forward_to_deserialize_any! {
        i128 u128 char bytes byte_buf unit unit_struct tuple tuple_struct identifier
    }
}

impl<'de> IntoDeserializer<'de, DeError> for Leaf {
    type Deserializer = Leaf;

    fn into_deserializer(self) -> Leaf {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use std::collections::BTreeMap;

    #[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Mode {
        Rate,
        Level,
    }

    #[derive(Debug, Clone, PartialEq, Deserialize)]
    #[serde(default)]
    struct Limit {
        max_s: f64,
        restart: bool,
        inner: Option<Inner>,
    }

    impl Default for Limit {
        fn default() -> Self {
            Self {
                max_s: 60.0,
                restart: true,
                inner: None,
            }
        }
    }

    #[derive(Debug, Clone, PartialEq, Default, Deserialize)]
    #[serde(default)]
    struct Inner {
        max_s: f64,
    }

    #[derive(Debug, Clone, PartialEq, Deserialize)]
    #[serde(default)]
    struct Layer {
        seed: u64,
        visits: u32,
        rate: f64,
        name: String,
        mode: Mode,
        dims: Vec<String>,
        scales: Vec<f64>,
        limit: Option<Limit>,
        window_s: Option<f64>,
        items: BTreeMap<String, Item>,
    }

    impl Default for Layer {
        fn default() -> Self {
            Self {
                seed: 0,
                visits: 10,
                rate: 0.5,
                name: "x".into(),
                mode: Mode::Rate,
                dims: vec!["a.b".into()],
                scales: vec![1.0],
                limit: Some(Limit::default()),
                window_s: Some(1.0),
                items: BTreeMap::new(),
            }
        }
    }

    #[derive(Debug, Clone, PartialEq, Deserialize)]
    struct Item {
        threshold: f64,
        #[serde(default)]
        mode: Option<Mode>,
    }

    fn params(body: &str) -> Parameters {
        let text = format!("layer:\n  ros__parameters:\n{body}");
        Parameters::from_yaml_str("f.yaml", &text, "/layer").unwrap()
    }

    fn err(body: &str) -> ConfigError {
        load::<Layer>(&params(body)).unwrap_err()
    }

    #[test]
    fn nested_names_enums_lists_options_and_defaults() {
        let p = params(
            "    seed: 7\n    rate: 2\n    mode: level\n    dims: [x.y, z.w]\n    scales: [1, 2.5]\n\
             \x20   limit:\n      max_s: 30.0\n      inner:\n        max_s: 45.0\n    window_s: off\n\
             \x20   items:\n      b: {threshold: 1.0}\n      a: {threshold: 2, mode: rate}\n\
             \x20   lockstep: true\n",
        );
        let c: Layer = load(&p).unwrap();
        assert_eq!(c.seed, 7);
        assert_eq!(c.visits, 10); // default
        assert_eq!(c.rate, 2.0); // an integer is a double
        assert_eq!(c.mode, Mode::Level);
        assert_eq!(c.dims, vec!["x.y", "z.w"]);
        assert_eq!(c.scales, vec![1.0, 2.5]);
        // a nested struct that is set: its unset fields take the nested struct's Default
        assert_eq!(
            c.limit,
            Some(Limit {
                max_s: 30.0,
                restart: true,
                inner: Some(Inner { max_s: 45.0 })
            })
        );
        assert_eq!(c.window_s, None);
        assert_eq!(c.items.len(), 2);
        assert_eq!(c.items["a"].mode, Some(Mode::Rate));
        assert_eq!(c.items["b"].threshold, 1.0);
        // what no struct declares stays unused (a warning), the rest is read
        assert_eq!(p.unused(), vec!["lockstep"]);
        let off: Layer = load(&params("    limit: off\n    dims: []\n")).unwrap();
        assert_eq!(off.limit, None);
        assert!(off.dims.is_empty());
        assert_eq!(load::<Layer>(&params("")).unwrap(), Layer::default());
    }

    #[test]
    fn errors_name_parameter_file_line_and_what_is_allowed() {
        let e = err("    seed: 1\n    rate: high\n").to_string();
        assert_eq!(
            e,
            "parameter 'rate' (f.yaml:4): found string \"high\"; allowed: a double"
        );
        let e = err("    visits: -1\n").to_string();
        assert!(
            e.contains("'visits' (f.yaml:3)") && e.contains("an integer in 0..=4294967295"),
            "{e}"
        );
        let e = err("    mode: integral\n").to_string();
        assert!(
            e.contains("'mode' (f.yaml:3)") && e.contains("one of 'rate', 'level'"),
            "{e}"
        );
        let e = err("    limit:\n      max_s: [1, 2]\n").to_string();
        assert!(
            e.contains("'limit.max_s' (f.yaml:4)") && e.contains("a double"),
            "{e}"
        );
        let e = err("    window_s: never\n").to_string();
        assert!(e.contains("a double, or 'off'"), "{e}");
        let e = err("    limit: true\n").to_string();
        assert!(
            e.contains("'limit' (f.yaml:3)")
                && e.contains("nested parameters .max_s, .restart, .inner, or 'off'"),
            "{e}"
        );
        let e = err("    dims: [1, 2]\n").to_string();
        assert!(e.contains("'dims'") && e.contains("a string"), "{e}");
        let e = err("    items:\n      a: {mode: rate}\n").to_string();
        assert!(
            e.contains("'items.a.threshold' (not set)") && e.contains("required"),
            "{e}"
        );
        let e = err("    items:\n      a: {threshold: 1, mode: fast}\n").to_string();
        assert!(e.contains("'items.a.mode' (f.yaml:4)"), "{e}");
    }

    #[test]
    fn command_line_overrides_and_subtree_views() {
        let p = Parameters::from_pairs(vec![(
            "layer.seed".into(),
            ParamValue::String("one".into()),
        )]);
        let e = load::<Layer>(&p.subtree("layer")).unwrap_err().to_string();
        assert!(e.contains("'layer.seed' (code)"), "{e}");
    }

    #[test]
    fn violations_are_located() {
        let p = params("    seed: 1\n    limit:\n      max_s: -3\n");
        let e = locate(&p, Violation::new("limit.max_s", -3.0, "a double > 0"));
        assert_eq!(
            e.to_string(),
            "parameter 'limit.max_s' (f.yaml:5): found -3; allowed: a double > 0"
        );
        let e = locate(&p, Violation::new("rate", 0.5, "a double > 1"));
        assert!(e.to_string().contains("'rate' (default)"), "{e}");
        let e = ConfigError::Conflict {
            params: vec![
                ("a".into(), source_of(&p, "seed")),
                ("b: c".into(), source_of(&p, "limit")),
            ],
            reason: "a must exceed c".into(),
        };
        assert_eq!(
            e.to_string(),
            "parameters 'a' (f.yaml:3) and 'b: c' (f.yaml:5): a must exceed c"
        );
    }

    #[test]
    fn effective_values_flatten_like_the_loader() {
        #[derive(serde::Serialize)]
        struct Inner {
            max_s: f64,
            off: Option<f64>,
        }
        #[derive(serde::Serialize)]
        struct Cfg {
            n: u32,
            x: f64,
            name: String,
            commitment: Inner,
            list: Vec<String>,
            empty: Vec<f64>,
        }
        let v = effective_values(&Cfg {
            n: 3,
            x: 2.0,
            name: "a".into(),
            commitment: Inner {
                max_s: 1.5,
                off: None,
            },
            list: vec!["p".into()],
            empty: vec![],
        });
        let m: BTreeMap<String, ParamValue> = v.into_iter().collect();
        assert_eq!(m["n"], ParamValue::Integer(3));
        assert_eq!(m["x"], ParamValue::Double(2.0));
        assert_eq!(m["commitment.max_s"], ParamValue::Double(1.5));
        assert_eq!(m["commitment.off"], ParamValue::String("off".into()));
        assert_eq!(m["list"], ParamValue::StringArray(vec!["p".into()]));
        assert!(!m.contains_key("empty"));
    }
}
