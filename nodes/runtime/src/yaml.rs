//! A YAML tree that remembers the line of every node, so that parameter errors can name
//! the file and line they come from. Built on the event parser of `yaml-rust2`.

use thiserror::Error;
use yaml_rust2::parser::{Event, MarkedEventReceiver, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};
use yaml_rust2::Yaml;

/// A YAML node with the (1-based) line it starts on.
#[derive(Debug, Clone, PartialEq)]
pub enum MarkedYaml {
    /// A scalar, typed the YAML 1.2 core way (quoted scalars are strings).
    Scalar {
        /// The typed value (`Yaml::Integer`, `Yaml::Real`, `Yaml::Boolean`, `Yaml::String`, `Yaml::Null`).
        value: Yaml,
        /// Line of the scalar.
        line: usize,
    },
    /// A sequence.
    Seq {
        /// The items.
        items: Vec<MarkedYaml>,
        /// Line of the sequence start.
        line: usize,
    },
    /// A mapping, entries in document order.
    Map {
        /// `(key, value)` pairs; keys are the scalar text of the key.
        entries: Vec<(String, MarkedYaml)>,
        /// Line of the mapping start.
        line: usize,
    },
}

impl MarkedYaml {
    /// The line this node starts on (1-based).
    pub fn line(&self) -> usize {
        match self {
            MarkedYaml::Scalar { line, .. }
            | MarkedYaml::Seq { line, .. }
            | MarkedYaml::Map { line, .. } => *line,
        }
    }

    /// The plain `yaml_rust2::Yaml` value of this node (markers dropped).
    pub fn to_yaml(&self) -> Yaml {
        match self {
            MarkedYaml::Scalar { value, .. } => value.clone(),
            MarkedYaml::Seq { items, .. } => {
                Yaml::Array(items.iter().map(MarkedYaml::to_yaml).collect())
            }
            MarkedYaml::Map { entries, .. } => {
                let mut h = yaml_rust2::yaml::Hash::new();
                for (k, v) in entries {
                    h.insert(Yaml::String(k.clone()), v.to_yaml());
                }
                Yaml::Hash(h)
            }
        }
    }

    /// Short name of the node kind, for error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            MarkedYaml::Scalar {
                value: Yaml::Null, ..
            } => "null",
            MarkedYaml::Scalar { .. } => "scalar",
            MarkedYaml::Seq { .. } => "list",
            MarkedYaml::Map { .. } => "mapping",
        }
    }
}

/// A YAML syntax or structure error, with its line.
#[derive(Debug, Clone, Error, PartialEq)]
#[error("line {line}: {message}")]
pub struct YamlError {
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Types a plain (unquoted) scalar like YAML 1.2's core schema (as `yaml-rust2` does).
pub fn type_plain_scalar(text: &str) -> Yaml {
    Yaml::from_str(text)
}

#[derive(Default)]
struct Builder {
    /// Open containers: (node, pending key for maps).
    stack: Vec<(MarkedYaml, Option<(String, usize)>)>,
    docs: Vec<MarkedYaml>,
    anchors: std::collections::HashMap<usize, MarkedYaml>,
    /// Anchor ids of the open containers, parallel to `stack`.
    anchor_ids: Vec<usize>,
    error: Option<YamlError>,
}

impl Builder {
    fn push_node(&mut self, node: MarkedYaml, anchor: usize) {
        if anchor > 0 {
            self.anchors.insert(anchor, node.clone());
        }
        let Some((parent, pending_key)) = self.stack.last_mut() else {
            self.docs.push(node);
            return;
        };
        match parent {
            MarkedYaml::Seq { items, .. } => items.push(node),
            MarkedYaml::Map { entries, .. } => match pending_key.take() {
                None => match node {
                    MarkedYaml::Scalar { value, line } => {
                        let key = match value {
                            Yaml::String(s) | Yaml::Real(s) => s,
                            Yaml::Integer(i) => i.to_string(),
                            Yaml::Boolean(b) => b.to_string(),
                            Yaml::Null => "~".to_string(),
                            _ => String::new(),
                        };
                        *pending_key = Some((key, line));
                    }
                    other => {
                        self.error.get_or_insert(YamlError {
                            line: other.line(),
                            message: format!("a {} cannot be a mapping key", other.kind()),
                        });
                    }
                },
                Some((key, _)) => {
                    if entries.iter().any(|(k, _)| *k == key) {
                        self.error.get_or_insert(YamlError {
                            line: node.line(),
                            message: format!("duplicate key '{key}'"),
                        });
                    }
                    entries.push((key, node));
                }
            },
            MarkedYaml::Scalar { .. } => {}
        }
    }
}

impl MarkedEventReceiver for Builder {
    fn on_event(&mut self, ev: Event, mark: Marker) {
        if self.error.is_some() {
            return;
        }
        let line = mark.line();
        match ev {
            Event::Scalar(text, style, anchor, _tag) => {
                // an empty value (`key:` then a newline) is reported at the next token: use the key's line
                let line = match self.stack.last() {
                    Some((MarkedYaml::Map { .. }, Some((_, key_line))))
                        if text.is_empty() && style == TScalarStyle::Plain =>
                    {
                        *key_line
                    }
                    _ => line,
                };
                let value = if style == TScalarStyle::Plain {
                    type_plain_scalar(&text)
                } else {
                    Yaml::String(text)
                };
                self.push_node(MarkedYaml::Scalar { value, line }, anchor);
            }
            Event::SequenceStart(anchor, _) => {
                self.stack.push((
                    MarkedYaml::Seq {
                        items: Vec::new(),
                        line,
                    },
                    None,
                ));
                self.anchor_ids.push(anchor);
            }
            Event::MappingStart(anchor, _) => {
                self.stack.push((
                    MarkedYaml::Map {
                        entries: Vec::new(),
                        line,
                    },
                    None,
                ));
                self.anchor_ids.push(anchor);
            }
            Event::SequenceEnd | Event::MappingEnd => {
                if let (Some((node, _)), Some(anchor)) = (self.stack.pop(), self.anchor_ids.pop()) {
                    self.push_node(node, anchor);
                }
            }
            Event::Alias(id) => match self.anchors.get(&id).cloned() {
                Some(node) => self.push_node(node, 0),
                None => {
                    self.error = Some(YamlError {
                        line,
                        message: format!("unknown alias {id}"),
                    });
                }
            },
            Event::Nothing
            | Event::StreamStart
            | Event::StreamEnd
            | Event::DocumentStart
            | Event::DocumentEnd => {}
        }
    }
}

/// Parses `text` (one YAML document; an empty text gives `None`).
pub fn parse(text: &str) -> Result<Option<MarkedYaml>, YamlError> {
    let mut builder = Builder::default();
    let mut parser = Parser::new_from_str(text);
    parser.load(&mut builder, false).map_err(|e| YamlError {
        line: e.marker().line(),
        message: e.info().to_string(),
    })?;
    if let Some(e) = builder.error {
        return Err(e);
    }
    Ok(builder.docs.into_iter().next())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_types() {
        let doc = parse("a:\n  b: 1\n  c: [1.5, 'x']\n  d: \"true\"\n  e: true\n")
            .unwrap()
            .unwrap();
        let MarkedYaml::Map { entries, line } = &doc else {
            panic!()
        };
        assert_eq!(*line, 1);
        let MarkedYaml::Map { entries: inner, .. } = &entries[0].1 else {
            panic!()
        };
        assert_eq!(inner[0].0, "b");
        assert_eq!(
            inner[0].1,
            MarkedYaml::Scalar {
                value: Yaml::Integer(1),
                line: 2
            }
        );
        assert_eq!(inner[1].1.line(), 3);
        assert_eq!(
            inner[2].1,
            MarkedYaml::Scalar {
                value: Yaml::String("true".into()),
                line: 4
            }
        );
        assert_eq!(
            inner[3].1,
            MarkedYaml::Scalar {
                value: Yaml::Boolean(true),
                line: 5
            }
        );
    }

    #[test]
    fn syntax_error_has_line() {
        let e = parse("a: 1\nb: [1, 2\nc: 3\n").unwrap_err();
        assert!(e.line >= 2, "{e}");
    }

    #[test]
    fn duplicate_key_is_an_error() {
        let e = parse("a: 1\nb: 2\na: 3\n").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.message.contains("duplicate key 'a'"));
    }

    #[test]
    fn anchors_and_empty() {
        assert_eq!(parse("").unwrap(), None);
        let doc = parse("x: &v [1, 2]\ny: *v\n").unwrap().unwrap();
        let MarkedYaml::Map { entries, .. } = doc else {
            panic!()
        };
        assert_eq!(entries[0].1.to_yaml(), entries[1].1.to_yaml());
    }
}
