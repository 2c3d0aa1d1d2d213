//! Message schemas for MCAP and rosbag2: the `ros2msg` encoding, and a registry of every
//! message type this crate defines.
//!
//! A `ros2msg` schema is the "complete message definition" rosbag2 stores for a topic: the
//! type's own `.msg` text, then every type it depends on (recursively, each once), each
//! preceded by a line of 80 `=` and a line `MSG: pkg/Name`. This module builds it exactly as
//! rosbag2's `rosbag2_storage_mcap` message definition cache does: dependencies are the
//! non-primitive field types of a definition (an unqualified `Name` means the definition's
//! own package), visited in sorted order, depth first, each type at most once, and every
//! delimiter is preceded by a `\n` (so a definition ending in a newline is followed by an
//! empty line). Foxglove and the `rosbags` Python library parse this text.
//!
//! ```
//! use eslas_msgs::{schema, RosMessage, Perception};
//! let text = Perception::ros2msg_schema().unwrap();
//! assert!(text.starts_with(Perception::DEFINITION));
//! assert!(text.contains("\nMSG: eslas_msgs/PerceptionTuple\n"));
//! assert!(text.contains("\nMSG: builtin_interfaces/Time\n"));
//! assert_eq!(schema::SCHEMA_ENCODING, "ros2msg");
//! ```

use crate::std_types::{
    builtin_interfaces, geometry_msgs, nav_msgs, rosgraph_msgs, sensor_msgs, std_msgs, tf2_msgs,
    visualization_msgs,
};
use crate::{eslas, RosMessage};
use std::collections::{BTreeSet, HashSet};

/// MCAP schema encoding of [`ros2msg_schema`]'s text.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// MCAP message encoding of a CDR-serialised ROS 2 message (4-byte encapsulation header + body).
pub const MESSAGE_ENCODING: &str = "cdr";
/// The line that separates two definitions in a `ros2msg` schema: exactly 80 `=`.
pub const DELIMITER: &str =
    "================================================================================";

/// Deepest nesting of dependencies followed (rosbag2 stops at the same depth).
const MAX_DEPTH: usize = 50;

/// The primitive `.msg` field types (no dependency).
const PRIMITIVE_TYPES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// A message type known by name: its package, name and `.msg` definition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TypeInfo {
    /// ROS 2 package, e.g. `"eslas_msgs"`.
    pub package: &'static str,
    /// Type name inside the package, e.g. `"Perception"`.
    pub name: &'static str,
    /// The `.msg` text of this type (without its dependencies).
    pub definition: &'static str,
}

impl TypeInfo {
    /// The [`TypeInfo`] of a [`RosMessage`] type.
    pub const fn of<T: RosMessage>() -> Self {
        Self {
            package: T::PACKAGE,
            name: T::NAME,
            definition: T::DEFINITION,
        }
    }

    /// The full ROS 2 name, `pkg/msg/Name` (also the MCAP schema name).
    pub fn ros_type_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }
}

/// Every `eslas_msgs` message, one per `msgs/msg/*.msg` file.
pub const ESLAS_TYPES: &[TypeInfo] = &[
    TypeInfo::of::<eslas::ActionStep>(),
    TypeInfo::of::<eslas::DriveState>(),
    TypeInfo::of::<eslas::EpisodeEvent>(),
    TypeInfo::of::<eslas::Motivation>(),
    TypeInfo::of::<eslas::MotorEffort>(),
    TypeInfo::of::<eslas::Perception>(),
    TypeInfo::of::<eslas::PerceptionTuple>(),
    TypeInfo::of::<eslas::Reference>(),
    TypeInfo::of::<eslas::SkillCatalog>(),
    TypeInfo::of::<eslas::SkillCommand>(),
    TypeInfo::of::<eslas::SkillDefinition>(),
    TypeInfo::of::<eslas::SkillStatus>(),
    TypeInfo::of::<eslas::StrategyState>(),
    TypeInfo::of::<eslas::WeightedAction>(),
];

/// Every standard ROS 2 message this crate defines (see [`crate::std_types`]).
pub const STANDARD_TYPES: &[TypeInfo] = &[
    TypeInfo::of::<builtin_interfaces::Time>(),
    TypeInfo::of::<builtin_interfaces::Duration>(),
    TypeInfo::of::<std_msgs::Header>(),
    TypeInfo::of::<geometry_msgs::Vector3>(),
    TypeInfo::of::<geometry_msgs::Point>(),
    TypeInfo::of::<geometry_msgs::Quaternion>(),
    TypeInfo::of::<geometry_msgs::Pose>(),
    TypeInfo::of::<geometry_msgs::PoseStamped>(),
    TypeInfo::of::<geometry_msgs::Twist>(),
    TypeInfo::of::<geometry_msgs::Transform>(),
    TypeInfo::of::<geometry_msgs::TransformStamped>(),
    TypeInfo::of::<geometry_msgs::PoseWithCovariance>(),
    TypeInfo::of::<geometry_msgs::TwistWithCovariance>(),
    TypeInfo::of::<nav_msgs::Odometry>(),
    TypeInfo::of::<tf2_msgs::TFMessage>(),
    TypeInfo::of::<rosgraph_msgs::Clock>(),
    TypeInfo::of::<std_msgs::ColorRGBA>(),
    TypeInfo::of::<sensor_msgs::CompressedImage>(),
    TypeInfo::of::<visualization_msgs::UVCoordinate>(),
    TypeInfo::of::<visualization_msgs::MeshFile>(),
    TypeInfo::of::<visualization_msgs::Marker>(),
    TypeInfo::of::<visualization_msgs::MarkerArray>(),
];

/// Every message type of this crate: [`ESLAS_TYPES`] then [`STANDARD_TYPES`].
pub fn all_types() -> impl Iterator<Item = &'static TypeInfo> {
    ESLAS_TYPES.iter().chain(STANDARD_TYPES.iter())
}

/// The type `package/name` among [`all_types`], if this crate defines it.
pub fn find_type(package: &str, name: &str) -> Option<&'static TypeInfo> {
    all_types().find(|t| t.package == package && t.name == name)
}

/// Why a schema could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SchemaError {
    /// A field type names a message whose definition is unknown.
    #[error(
        "unknown message type `{type_name}` (a field type in the definition of `{referenced_by}`)"
    )]
    UnknownType {
        /// The type whose definition refers to it, `pkg/Name`.
        referenced_by: String,
        /// The unknown type, as written (qualified with the package when written bare).
        type_name: String,
    },
    /// A field type is not of the form `pkg/Name` or `pkg/msg/Name`.
    #[error("field type `{type_name}` in the definition of `{referenced_by}` is not of the form pkg/Name or pkg/msg/Name")]
    MalformedTypeName {
        /// The type whose definition holds it, `pkg/Name`.
        referenced_by: String,
        /// The field type as written.
        type_name: String,
    },
    /// Dependencies nest deeper than rosbag2 follows (50 levels): most likely a cycle.
    #[error("message definitions nest deeper than {MAX_DEPTH} levels below `{root}`")]
    TooDeep {
        /// The type the schema was built for, `pkg/Name`.
        root: String,
    },
}

/// The message types a `.msg` definition refers to, as rosbag2 finds them: the type token of
/// every field line that is not a primitive, without its array suffix, qualified with
/// `package` when written bare (`Point` in `geometry_msgs` gives `geometry_msgs/Point`).
/// Sorted and without duplicates.
pub fn field_dependencies(package: &str, definition: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    for line in definition.lines() {
        let line = line.trim_start();
        // A field (or constant) line is `type name ...`; comments and blank lines have none.
        let mut tokens = line.split_whitespace();
        let (Some(type_token), Some(_)) = (tokens.next(), tokens.next()) else {
            continue;
        };
        // Strip `[]`, `[N]` and `[<=N]` array suffixes, then `<=N` string bounds.
        let base = type_token.split('[').next().unwrap_or(type_token);
        let base = base.split("<=").next().unwrap_or(base);
        let is_type_name = !base.is_empty()
            && base
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '/');
        if !is_type_name || PRIMITIVE_TYPES.contains(&base) {
            continue;
        }
        if base.contains('/') {
            deps.insert(base.to_string());
        } else {
            deps.insert(format!("{package}/{base}"));
        }
    }
    deps
}

/// Splits `pkg/Name` or `pkg/msg/Name` into `(pkg, Name)`.
fn split_type_name(type_name: &str) -> Option<(&str, &str)> {
    let is_ident = |s: &str| {
        let mut chars = s.chars();
        matches!(chars.next(), Some(c) if c.is_ascii_alphabetic())
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    let parts: Vec<&str> = type_name.split('/').collect();
    let (pkg, name) = match parts.as_slice() {
        [pkg, name] => (*pkg, *name),
        [pkg, "msg", name] => (*pkg, *name),
        _ => return None,
    };
    (is_ident(pkg) && is_ident(name)).then_some((pkg, name))
}

/// The complete `ros2msg` schema of the type `package/name` whose `.msg` text is
/// `definition`, resolving every dependency `(package, name)` with `resolve` (which returns
/// its `.msg` text). Use this for types defined outside this crate; [`ros2msg_schema`]
/// resolves with this crate's registry.
pub fn ros2msg_schema_with<F>(
    package: &str,
    name: &str,
    definition: &str,
    resolve: F,
) -> Result<String, SchemaError>
where
    F: Fn(&str, &str) -> Option<String>,
{
    let root = format!("{package}/{name}");
    let mut seen: HashSet<String> = HashSet::new();
    let mut out = String::new();
    append_recursive(
        &mut out, &root, package, definition, &resolve, &mut seen, MAX_DEPTH, &root,
    )?;
    Ok(out)
}

/// Appends `definition` then each unseen dependency (delimiter + its own expansion).
#[allow(clippy::too_many_arguments)]
fn append_recursive<F>(
    out: &mut String,
    this: &str,
    package: &str,
    definition: &str,
    resolve: &F,
    seen: &mut HashSet<String>,
    depth: usize,
    root: &str,
) -> Result<(), SchemaError>
where
    F: Fn(&str, &str) -> Option<String>,
{
    if depth == 0 {
        return Err(SchemaError::TooDeep {
            root: root.to_string(),
        });
    }
    out.push_str(definition);
    for dep in field_dependencies(package, definition) {
        if !seen.insert(dep.clone()) {
            continue;
        }
        let (dep_pkg, dep_name) =
            split_type_name(&dep).ok_or_else(|| SchemaError::MalformedTypeName {
                referenced_by: this.to_string(),
                type_name: dep.clone(),
            })?;
        let dep_def = resolve(dep_pkg, dep_name).ok_or_else(|| SchemaError::UnknownType {
            referenced_by: this.to_string(),
            type_name: dep.clone(),
        })?;
        out.push('\n');
        out.push_str(DELIMITER);
        out.push_str("\nMSG: ");
        out.push_str(&dep);
        out.push('\n');
        let dep_full = format!("{dep_pkg}/{dep_name}");
        append_recursive(
            out,
            &dep_full,
            dep_pkg,
            &dep_def,
            resolve,
            seen,
            depth - 1,
            root,
        )?;
    }
    Ok(())
}

/// The complete `ros2msg` schema of `package/name` (see the [module docs](self)), resolving
/// dependencies among this crate's types ([`all_types`]).
pub fn ros2msg_schema(package: &str, name: &str, definition: &str) -> Result<String, SchemaError> {
    ros2msg_schema_with(package, name, definition, |p, n| {
        find_type(p, n).map(|t| t.definition.to_string())
    })
}

/// The complete `ros2msg` schema of the [`RosMessage`] type `T`.
pub fn ros2msg_schema_of<T: RosMessage>() -> Result<String, SchemaError> {
    ros2msg_schema(T::PACKAGE, T::NAME, T::DEFINITION)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dependencies_skip_primitives_comments_constants_and_strip_arrays() {
        let def = "# a comment naming Foo bar\n\
                   uint8 A=1\n\
                   string S=\"x y\"\n\
                   float64[36] covariance\n\
                   string<=8 short\n\
                   string<=8[<=3] shorts\n\
                   Point[] points\n\
                   \x20 geometry_msgs/Vector3 v  # trailing comment\n\
                   other_pkg/msg/Thing[4] things\n\
                   Point again\n\
                   \n";
        let deps: Vec<String> = field_dependencies("geometry_msgs", def)
            .into_iter()
            .collect();
        assert_eq!(
            deps,
            vec![
                "geometry_msgs/Point",
                "geometry_msgs/Vector3",
                "other_pkg/msg/Thing"
            ]
        );
    }

    #[test]
    fn odometry_schema_matches_rosbag2_layout() {
        let text = ros2msg_schema_of::<nav_msgs::Odometry>().unwrap();
        let d = DELIMITER;
        // Sorted, depth first, each type once, "\n" before every delimiter.
        let expected = format!(
            "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n\
             \n{d}\nMSG: geometry_msgs/PoseWithCovariance\nPose pose\nfloat64[36] covariance\n\
             \n{d}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n\
             \n{d}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n\
             \n{d}\nMSG: geometry_msgs/Quaternion\nfloat64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n\
             \n{d}\nMSG: geometry_msgs/TwistWithCovariance\nTwist twist\nfloat64[36] covariance\n\
             \n{d}\nMSG: geometry_msgs/Twist\nVector3 linear\nVector3 angular\n\
             \n{d}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n\
             \n{d}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
             \n{d}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"
        );
        assert_eq!(text, expected);
    }

    #[test]
    fn every_type_of_the_crate_has_a_complete_schema() {
        for t in all_types() {
            let text = ros2msg_schema(t.package, t.name, t.definition)
                .unwrap_or_else(|e| panic!("{}: {e}", t.ros_type_name()));
            assert!(text.starts_with(t.definition));
            // Every dependency named anywhere in the text has its own section.
            for section in text.split(&format!("\n{DELIMITER}\n")).skip(1) {
                assert!(
                    section.starts_with("MSG: "),
                    "{}: section {section:?}",
                    t.ros_type_name()
                );
            }
        }
    }

    #[test]
    fn primitive_only_type_has_no_sections() {
        let text = ros2msg_schema_of::<eslas::PerceptionTuple>().unwrap();
        assert_eq!(text, eslas::PerceptionTuple::DEFINITION);
    }

    #[test]
    fn unknown_and_malformed_dependencies_are_errors() {
        let err = ros2msg_schema("my_pkg", "Msg", "foo_msgs/Bar bar\n").unwrap_err();
        assert_eq!(
            err,
            SchemaError::UnknownType {
                referenced_by: "my_pkg/Msg".into(),
                type_name: "foo_msgs/Bar".into()
            }
        );
        assert!(err.to_string().contains("foo_msgs/Bar"));
        let err = ros2msg_schema("my_pkg", "Msg", "a/b/c/D d\n").unwrap_err();
        assert!(
            matches!(err, SchemaError::MalformedTypeName { .. }),
            "{err}"
        );
    }

    #[test]
    fn a_cycle_is_an_error_not_a_hang() {
        let err = ros2msg_schema_with("p", "A", "B b\n", |_, n| {
            Some(if n == "B" { "A a\n" } else { "B b\n" }.to_string())
        });
        // The seen set stops the cycle at the second visit, so this terminates without error...
        assert!(err.is_ok());
        // ...and an endless chain of fresh names hits the depth limit.
        let deep = ros2msg_schema_with("p", "T0", "T1 next\n", |_, n| {
            let i: usize = n.trim_start_matches('T').parse().unwrap_or(0);
            Some(format!("T{} next\n", i + 1))
        });
        assert_eq!(
            deep,
            Err(SchemaError::TooDeep {
                root: "p/T0".into()
            })
        );
    }

    #[test]
    fn registry_finds_types_and_names_them() {
        let t = find_type("eslas_msgs", "SkillCatalog").unwrap();
        assert_eq!(t.ros_type_name(), "eslas_msgs/msg/SkillCatalog");
        assert!(find_type("eslas_msgs", "Nope").is_none());
        let names: HashSet<_> = all_types().map(|t| (t.package, t.name)).collect();
        assert_eq!(
            names.len(),
            ESLAS_TYPES.len() + STANDARD_TYPES.len(),
            "duplicate registry entries"
        );
    }
}
