//! The Rust types and the `.msg` files of `eslas_msgs` describe the same messages:
//! every `.msg` file has a Rust type whose `DEFINITION` is that file, the CMake package lists
//! every file, constants agree, and every line follows the ROS 2 `.msg` rules.
//! (Field order and types on the wire are checked by `cdr_agreement.rs`.)

use eslas_msgs::schema::{self, TypeInfo, ESLAS_TYPES};
use eslas_msgs::*;
use std::collections::BTreeSet;
use std::fs;
use std::path::PathBuf;

fn msg_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("msg")
}

/// Names of the `.msg` files in msgs/msg, without extension.
fn msg_files() -> BTreeSet<String> {
    fs::read_dir(msg_dir())
        .expect("msgs/msg exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "msg"))
        .map(|p| {
            p.file_stem()
                .expect("file stem")
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

#[test]
fn every_msg_file_has_a_rust_type_and_back() {
    let files = msg_files();
    let types: BTreeSet<String> = ESLAS_TYPES.iter().map(|t| t.name.to_string()).collect();
    assert_eq!(
        files, types,
        ".msg files (left) and Rust types in schema::ESLAS_TYPES (right) differ"
    );
    assert!(ESLAS_TYPES.iter().all(|t| t.package == "eslas_msgs"));
}

#[test]
fn rust_definitions_equal_the_msg_files() {
    for t in ESLAS_TYPES {
        let path = msg_dir().join(format!("{}.msg", t.name));
        let text = fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            t.definition,
            text,
            "DEFINITION of {} differs from {}",
            t.name,
            path.display()
        );
    }
}

#[test]
fn cmake_lists_every_msg_file() {
    let cmake =
        fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("CMakeLists.txt"))
            .expect("CMakeLists.txt");
    let listed: BTreeSet<String> = cmake
        .lines()
        .filter_map(|l| l.trim().strip_prefix("\"msg/"))
        .filter_map(|l| l.strip_suffix(".msg\""))
        .map(str::to_string)
        .collect();
    assert_eq!(
        listed,
        msg_files(),
        "rosidl_generate_interfaces in CMakeLists.txt (left) vs msgs/msg (right)"
    );
}

/// Every constant of the `.msg` files with its Rust value, as text.
fn rust_constants() -> Vec<(&'static str, &'static str, String)> {
    vec![
        (
            "EpisodeEvent",
            "DELIVERED",
            EpisodeEvent::DELIVERED.to_string(),
        ),
        ("EpisodeEvent", "TIMEOUT", EpisodeEvent::TIMEOUT.to_string()),
        ("EpisodeEvent", "RESET", EpisodeEvent::RESET.to_string()),
        (
            "SkillCommand",
            "TRAIN",
            format!("\"{}\"", SkillCommand::TRAIN),
        ),
        (
            "SkillDefinition",
            "BASIC",
            SkillDefinition::BASIC.to_string(),
        ),
        (
            "SkillDefinition",
            "COMPLEX",
            SkillDefinition::COMPLEX.to_string(),
        ),
        ("SkillStatus", "STARTING", SkillStatus::STARTING.to_string()),
        (
            "SkillStatus",
            "EXECUTION",
            SkillStatus::EXECUTION.to_string(),
        ),
        ("SkillStatus", "SUCCESS", SkillStatus::SUCCESS.to_string()),
        ("SkillStatus", "FAILURE", SkillStatus::FAILURE.to_string()),
    ]
}

/// One non-comment line of a `.msg` file.
#[derive(Debug)]
enum Line {
    Field {
        ty: String,
        name: String,
    },
    Constant {
        ty: String,
        name: String,
        value: String,
    },
}

fn parse_line(line: &str) -> Option<Line> {
    let line = line.trim();
    if line.is_empty() || line.starts_with('#') {
        return None;
    }
    let (ty, rest) = line
        .split_once(char::is_whitespace)
        .unwrap_or_else(|| panic!("no field name in {line:?}"));
    let rest = rest.trim_start();
    if let Some((name, value)) = rest.split_once('=') {
        return Some(Line::Constant {
            ty: ty.into(),
            name: name.trim().into(),
            value: value.trim().into(),
        });
    }
    // A field: `type name [default]`, comments after `#` (not inside a string default).
    let name = rest.split_whitespace().next().unwrap_or_default();
    Some(Line::Field {
        ty: ty.into(),
        name: name.into(),
    })
}

const PRIMITIVES: &[&str] = &[
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
    "uint32", "int64", "uint64", "string", "wstring",
];

/// Names the ROS 2 generators reject or warn about (Python and C++ keywords, IDL keywords).
const RESERVED: &[&str] = &[
    "and",
    "as",
    "assert",
    "async",
    "await",
    "break",
    "class",
    "continue",
    "def",
    "del",
    "elif",
    "else",
    "except",
    "finally",
    "for",
    "from",
    "global",
    "if",
    "import",
    "in",
    "is",
    "lambda",
    "nonlocal",
    "not",
    "or",
    "pass",
    "raise",
    "return",
    "try",
    "while",
    "with",
    "yield",
    "none",
    "true",
    "false",
    "auto",
    "bool",
    "case",
    "catch",
    "char",
    "const",
    "default",
    "delete",
    "do",
    "double",
    "enum",
    "explicit",
    "extern",
    "float",
    "friend",
    "goto",
    "inline",
    "int",
    "long",
    "module",
    "mutable",
    "namespace",
    "new",
    "operator",
    "private",
    "protected",
    "public",
    "register",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "template",
    "this",
    "throw",
    "typedef",
    "typename",
    "union",
    "unsigned",
    "using",
    "virtual",
    "void",
    "volatile",
    "sequence",
    "interface",
    "octet",
];

/// ROS 2 field name rule: `[a-z][a-z0-9_]*`, no `__`, not ending in `_`.
fn valid_field_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('a'..='z'))
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_')
}

/// ROS 2 constant name rule: `[A-Z][A-Z0-9_]*`, no `__`, not ending in `_`.
fn valid_constant_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some('A'..='Z'))
        && chars.all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
        && !name.contains("__")
        && !name.ends_with('_')
}

#[test]
fn msg_files_follow_ros2_rules_and_constants_match_rust() {
    let mut problems = Vec::new();
    let mut constants_in_msgs = BTreeSet::new();
    for TypeInfo {
        name: type_name,
        definition,
        ..
    } in ESLAS_TYPES
    {
        let mut names = BTreeSet::new();
        for line in definition.lines().filter_map(parse_line) {
            match line {
                Line::Field { ty, name } => {
                    let base = ty.split('[').next().unwrap_or(&ty);
                    let known = PRIMITIVES.contains(&base) || {
                        let (pkg, n) = base.split_once('/').unwrap_or(("eslas_msgs", base));
                        schema::find_type(pkg, n).is_some()
                    };
                    if !known {
                        problems.push(format!("{type_name}.{name}: unknown type {ty}"));
                    }
                    if !valid_field_name(&name) || RESERVED.contains(&name.as_str()) {
                        problems.push(format!(
                            "{type_name}: invalid or reserved field name {name:?}"
                        ));
                    }
                    if !names.insert(name.clone()) {
                        problems.push(format!("{type_name}: duplicate field {name}"));
                    }
                }
                Line::Constant { ty, name, value } => {
                    if !PRIMITIVES.contains(&ty.as_str()) {
                        problems.push(format!(
                            "{type_name}.{name}: constants must be primitive, not {ty}"
                        ));
                    }
                    if !valid_constant_name(&name) {
                        problems.push(format!("{type_name}: invalid constant name {name:?}"));
                    }
                    constants_in_msgs.insert((type_name.to_string(), name, value));
                }
            }
        }
        if names.is_empty() {
            problems.push(format!("{type_name}: no field"));
        }
    }
    let in_rust: BTreeSet<(String, String, String)> = rust_constants()
        .into_iter()
        .map(|(t, n, v)| (t.to_string(), n.to_string(), v))
        .collect();
    if constants_in_msgs != in_rust {
        problems.push(format!(
            "constants differ:\n  only in .msg: {:?}\n  only in Rust: {:?}",
            constants_in_msgs.difference(&in_rust).collect::<Vec<_>>(),
            in_rust.difference(&constants_in_msgs).collect::<Vec<_>>()
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn ros_names() {
    assert_eq!(SkillCatalog::ros_type_name(), "eslas_msgs/msg/SkillCatalog");
    assert_eq!(
        SkillCatalog::dds_type_name(),
        "eslas_msgs::msg::dds_::SkillCatalog_"
    );
    assert_eq!(
        nav_msgs::Odometry::dds_type_name(),
        "nav_msgs::msg::dds_::Odometry_"
    );
}
