//! ROS 2 name resolution (design article "Topic and Service name mapping"): absolute
//! (`/clock`), relative (`cmd_vel` -> `<ns>/cmd_vel`) and private (`~/status` ->
//! `<ns>/<node>/status`) names, `{node}` / `{ns}` substitutions, then `-r from:=to` remaps.
//! Correct in the root namespace too (`cmd_vel` in `/` is `/cmd_vel`, never `//cmd_vel`).

use thiserror::Error;

/// A name that cannot be resolved.
#[derive(Debug, Clone, Error, PartialEq, Eq)]
pub enum NameError {
    /// The name is not a valid ROS 2 name.
    #[error("invalid name '{name}': {reason}")]
    Invalid {
        /// The name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The namespace is not valid.
    #[error("invalid namespace '{namespace}': {reason}")]
    InvalidNamespace {
        /// The namespace.
        namespace: String,
        /// What is wrong.
        reason: String,
    },
    /// The node name is not valid.
    #[error("invalid node name '{name}': must match [A-Za-z_][A-Za-z0-9_]*")]
    InvalidNodeName {
        /// The name.
        name: String,
    },
}

/// Checks one name token: `[A-Za-z_][A-Za-z0-9_]*`, no `__`.
fn token_ok(tok: &str) -> Result<(), String> {
    let mut chars = tok.chars();
    match chars.next() {
        None => return Err("empty name component (repeated or trailing '/')".into()),
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {}
        Some(c) => return Err(format!("component '{tok}' must not start with '{c}'")),
    }
    if let Some(c) = tok
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || *c == '_'))
    {
        return Err(format!("character '{c}' is not allowed"));
    }
    if tok.contains("__") {
        return Err(format!("component '{tok}' contains repeated underscores"));
    }
    Ok(())
}

/// Validates a node base name.
pub fn validate_node_name(name: &str) -> Result<(), NameError> {
    let ok = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(NameError::InvalidNodeName {
            name: name.to_string(),
        })
    }
}

/// Normalises and validates a namespace: `robot1` and `/robot1/` become `/robot1`; `""` and
/// `/` are the root namespace `/`.
pub fn normalize_namespace(ns: &str) -> Result<String, NameError> {
    let trimmed = ns.trim_end_matches('/');
    if trimmed.is_empty() {
        return Ok("/".to_string());
    }
    let abs = if trimmed.starts_with('/') {
        trimmed.to_string()
    } else {
        format!("/{trimmed}")
    };
    for tok in abs[1..].split('/') {
        token_ok(tok).map_err(|reason| NameError::InvalidNamespace {
            namespace: ns.to_string(),
            reason,
        })?;
    }
    Ok(abs)
}

/// Expands `name` to a fully qualified name for a node `node_name` in `namespace` (already
/// normalised, e.g. `/` or `/robot1`), without remapping.
pub fn expand_name(name: &str, namespace: &str, node_name: &str) -> Result<String, NameError> {
    let invalid = |reason: String| NameError::Invalid {
        name: name.to_string(),
        reason,
    };
    if name.is_empty() {
        return Err(invalid("empty".into()));
    }
    let ns = if namespace == "/" { "" } else { namespace };
    let substituted = name.replace("{node}", node_name).replace("{ns}", ns);
    if substituted.contains('{') || substituted.contains('}') {
        return Err(invalid(
            "unknown substitution (only {node} and {ns})".into(),
        ));
    }
    let full = if substituted == "~" {
        format!("{ns}/{node_name}")
    } else if let Some(rest) = substituted.strip_prefix("~/") {
        format!("{ns}/{node_name}/{rest}")
    } else if substituted.starts_with('~') {
        return Err(invalid("'~' must be followed by '/'".into()));
    } else if substituted.starts_with('/') {
        substituted
    } else {
        format!("{ns}/{substituted}")
    };
    if full.ends_with('/') {
        return Err(invalid("must not end with '/'".into()));
    }
    for tok in full[1..].split('/') {
        token_ok(tok).map_err(invalid)?;
    }
    Ok(full)
}

/// One `-r [node:]from:=to` remapping rule, as given on the command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Remap {
    /// Node the rule is restricted to (`-r node:from:=to`), by its original name.
    pub node: Option<String>,
    /// Name matched (expanded against the node before comparing).
    pub from: String,
    /// Replacement (expanded against the node).
    pub to: String,
}

/// Resolves topic and service names of one node: expansion, then the first matching remap.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NameResolver {
    namespace: String,
    node_name: String,
    /// (expanded from, expanded to)
    rules: Vec<(String, String)>,
}

impl NameResolver {
    /// A resolver for the node `node_name` in `namespace` (normalised here), with the remap
    /// rules that apply to it (`original_node_name` selects node-specific rules). Rules that
    /// do not expand to valid names are errors.
    pub fn new(
        namespace: &str,
        node_name: &str,
        original_node_name: &str,
        remaps: &[Remap],
    ) -> Result<Self, NameError> {
        let namespace = normalize_namespace(namespace)?;
        validate_node_name(node_name)?;
        let mut rules = Vec::new();
        for r in remaps {
            if r.node
                .as_deref()
                .is_some_and(|n| n != original_node_name && n != node_name)
            {
                continue;
            }
            if r.from.starts_with("__") {
                continue; // __ns, __node: handled by the caller
            }
            let from = expand_name(&r.from, &namespace, node_name)?;
            let to = expand_name(&r.to, &namespace, node_name)?;
            rules.push((from, to));
        }
        Ok(Self {
            namespace,
            node_name: node_name.to_string(),
            rules,
        })
    }

    /// The node's namespace (`/` or `/robot1`).
    pub fn namespace(&self) -> &str {
        &self.namespace
    }

    /// The node's base name.
    pub fn node_name(&self) -> &str {
        &self.node_name
    }

    /// The node's fully qualified name (`/robot1/eslas_sim`).
    pub fn node_fqn(&self) -> String {
        if self.namespace == "/" {
            format!("/{}", self.node_name)
        } else {
            format!("{}/{}", self.namespace, self.node_name)
        }
    }

    /// The fully qualified, remapped name of `name` (`perception` -> `/robot1/perception`).
    pub fn resolve(&self, name: &str) -> Result<String, NameError> {
        let expanded = expand_name(name, &self.namespace, &self.node_name)?;
        Ok(self
            .rules
            .iter()
            .find(|(from, _)| *from == expanded)
            .map(|(_, to)| to.clone())
            .unwrap_or(expanded))
    }
}

/// The DDS topic name of a fully qualified ROS 2 topic name (`/robot1/odom` -> `rt/robot1/odom`).
pub fn dds_topic_name(fqn: &str) -> String {
    format!("rt{fqn}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remap(from: &str, to: &str) -> Remap {
        Remap {
            node: None,
            from: from.into(),
            to: to.into(),
        }
    }

    #[test]
    fn root_namespace() {
        let r = NameResolver::new("/", "demo", "demo", &[]).unwrap();
        assert_eq!(r.resolve("cmd_vel").unwrap(), "/cmd_vel");
        assert_eq!(r.resolve("/clock").unwrap(), "/clock");
        assert_eq!(r.resolve("~/status").unwrap(), "/demo/status");
        assert_eq!(
            r.resolve("ground_truth/robot").unwrap(),
            "/ground_truth/robot"
        );
        assert_eq!(r.node_fqn(), "/demo");
        assert_eq!(dds_topic_name(&r.resolve("cmd_vel").unwrap()), "rt/cmd_vel");
    }

    #[test]
    fn namespaced() {
        let r = NameResolver::new("robot1/", "demo", "demo", &[]).unwrap();
        assert_eq!(r.namespace(), "/robot1");
        assert_eq!(r.resolve("cmd_vel").unwrap(), "/robot1/cmd_vel");
        assert_eq!(r.resolve("/clock").unwrap(), "/clock");
        assert_eq!(r.resolve("~/status").unwrap(), "/robot1/demo/status");
        assert_eq!(r.resolve("~").unwrap(), "/robot1/demo");
        assert_eq!(r.resolve("{node}/x").unwrap(), "/robot1/demo/x");
        assert_eq!(r.node_fqn(), "/robot1/demo");
        let deep = NameResolver::new("/a/b", "n", "n", &[]).unwrap();
        assert_eq!(deep.resolve("t").unwrap(), "/a/b/t");
    }

    #[test]
    fn remaps() {
        let rules = vec![
            remap("perception", "percept_remapped"),
            remap("/clock", "/sim/clock"),
            remap("~/status", "/status_all"),
            Remap {
                node: Some("other".into()),
                from: "cmd_vel".into(),
                to: "never".into(),
            },
            Remap {
                node: Some("demo".into()),
                from: "odom".into(),
                to: "odom_demo".into(),
            },
            remap("__ns", "/ignored_here"),
        ];
        let r = NameResolver::new("/robot1", "renamed", "demo", &rules).unwrap();
        assert_eq!(r.resolve("perception").unwrap(), "/robot1/percept_remapped");
        assert_eq!(
            r.resolve("/robot1/perception").unwrap(),
            "/robot1/percept_remapped"
        );
        assert_eq!(r.resolve("/clock").unwrap(), "/sim/clock");
        assert_eq!(r.resolve("~/status").unwrap(), "/status_all");
        assert_eq!(r.resolve("cmd_vel").unwrap(), "/robot1/cmd_vel");
        assert_eq!(r.resolve("odom").unwrap(), "/robot1/odom_demo");
        // a rule for a relative name in the root namespace
        let root = NameResolver::new("/", "demo", "demo", &[remap("a", "b")]).unwrap();
        assert_eq!(root.resolve("a").unwrap(), "/b");
        assert_eq!(root.resolve("/a").unwrap(), "/b");
    }

    #[test]
    fn invalid_names() {
        let r = NameResolver::new("/", "demo", "demo", &[]).unwrap();
        for bad in [
            "", "a//b", "a/", "1abc", "a b", "~x", "a__b", "{foo}/x", "a-b",
        ] {
            assert!(r.resolve(bad).is_err(), "{bad}");
        }
        assert!(normalize_namespace("/ro bot").is_err());
        assert!(normalize_namespace("/a//b").is_err());
        assert!(NameResolver::new("/", "9demo", "demo", &[]).is_err());
        assert!(NameResolver::new("/", "demo", "demo", &[remap("a", "b c")]).is_err());
    }
}
