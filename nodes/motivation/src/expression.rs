//! Excitation expressions (paper Fig. 3): the force a drive is subject to, written by the
//! designer as an [`evalexpr`] expression over perceived properties and internal state.
//!
//! # Variables an expression may read
//!
//! | variable | meaning |
//! |---|---|
//! | `<object>.<property>` | the perceived value of that tuple, e.g. `box.distance` (SI units) |
//! | `<object>.<property>.delta` | its change since the previous tick (0 on first sighting or while unseen) |
//! | `<object>.<property>.rate` | `delta / dt_s`, per second (0 when `dt_s` is 0) |
//! | `<object>.<property>.seen` | boolean: the tuple was in this tick's perception |
//! | `dt_s` | sim seconds since the previous tick |
//! | `time_s` | sim time of this tick, seconds |
//! | `time_since_success_s` | sim seconds since this drive last gave a positive lump-sum reward (or since start) |
//! | `mu` | this drive's value before this tick's update |
//! | `threshold` | this drive's mu_theta |
//! | `pi`, `deg` | the constants pi and pi/180 (write `20.0 * deg` for 20 degrees) |
//!
//! Only `<object>.<property>` pairs declared in the configuration's `properties` list may be
//! used; object and property ids consist of ASCII letters, digits and `_` and start with a
//! letter or `_`. Every integer literal is read as a float, so `1/2` is `0.5`. Assignments
//! are not allowed. All evalexpr built-in functions are available (`if`, `min`, `max`,
//! `math::abs`, ...).

use std::collections::HashMap;

use evalexpr::{
    build_operator_tree, ContextWithMutableVariables, DefaultNumericTypes, HashMapContext, Node,
    Operator, Value,
};
use thiserror::Error;

/// Why an expression could not be compiled (wrapped with the drive's name by the config).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExpressionError {
    /// evalexpr could not parse the text.
    #[error("syntax error: {0}")]
    Syntax(String),
    /// The expression reads a variable that is neither a declared property nor internal state.
    #[error("unknown variable `{0}` (not a declared property `object.property[.delta|.rate|.seen]` nor internal state)")]
    UnknownVariable(String),
    /// The expression assigns to a variable.
    #[error("assignment to `{0}` is not allowed")]
    Assignment(String),
    /// A trial evaluation failed (unknown function, wrong argument types, ...).
    #[error("evaluation failed: {0}")]
    Evaluation(String),
    /// The expression does not give a number.
    #[error("the expression gives {0}, not a number")]
    NotANumber(String),
}

/// Internal state variables available to every expression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InternalVariable {
    /// `dt_s`.
    DtS,
    /// `time_s`.
    TimeS,
    /// `time_since_success_s`.
    TimeSinceSuccessS,
    /// `mu`.
    Mu,
    /// `threshold`.
    Threshold,
    /// `pi`.
    Pi,
    /// `deg`.
    Deg,
}

impl InternalVariable {
    /// Every internal variable.
    pub const ALL: [InternalVariable; 7] = [
        InternalVariable::DtS,
        InternalVariable::TimeS,
        InternalVariable::TimeSinceSuccessS,
        InternalVariable::Mu,
        InternalVariable::Threshold,
        InternalVariable::Pi,
        InternalVariable::Deg,
    ];

    /// The name an expression uses.
    pub fn name(self) -> &'static str {
        match self {
            InternalVariable::DtS => "dt_s",
            InternalVariable::TimeS => "time_s",
            InternalVariable::TimeSinceSuccessS => "time_since_success_s",
            InternalVariable::Mu => "mu",
            InternalVariable::Threshold => "threshold",
            InternalVariable::Pi => "pi",
            InternalVariable::Deg => "deg",
        }
    }

    fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// Which view of a perceived property a variable reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PropertyView {
    /// `<object>.<property>`.
    Value,
    /// `<object>.<property>.delta`.
    Delta,
    /// `<object>.<property>.rate`.
    Rate,
    /// `<object>.<property>.seen`.
    Seen,
}

/// What one identifier of an expression refers to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableRef {
    /// A view of the declared property with this index.
    Property {
        /// Index into the configuration's `properties` list.
        index: usize,
        /// The view.
        view: PropertyView,
    },
    /// Internal state.
    Internal(InternalVariable),
}

/// The values one evaluation reads; the caller fills them from the perception and the drive.
#[derive(Debug, Clone, Default)]
pub struct EvaluationInput {
    /// Per declared property: its value (current, or held), delta, rate and whether seen now.
    pub properties: Vec<PropertyInput>,
    /// `dt_s`.
    pub dt_s: f64,
    /// `time_s`.
    pub time_s: f64,
    /// `time_since_success_s`.
    pub time_since_success_s: f64,
    /// `mu`.
    pub mu: f64,
    /// `threshold`.
    pub threshold: f64,
}

/// The views of one declared property at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PropertyInput {
    /// The value the expression sees (`None` if never perceived).
    pub value: Option<f64>,
    /// Change since the previous tick.
    pub delta: f64,
    /// Change per second.
    pub rate: f64,
    /// Perceived in this tick.
    pub seen: bool,
}

/// A compiled excitation expression.
#[derive(Debug, Clone)]
pub struct Expression {
    source: String,
    tree: Node<DefaultNumericTypes>,
    variables: Vec<(String, VariableRef)>,
}

impl Expression {
    /// Compiles `source`, resolving every variable against the declared `properties`
    /// (`"object.property"` strings) and checking it by a trial evaluation.
    pub fn compile(source: &str, properties: &[String]) -> Result<Self, ExpressionError> {
        let mut tree: Node<DefaultNumericTypes> =
            build_operator_tree(source).map_err(|e| ExpressionError::Syntax(e.to_string()))?;
        floatify_constants(&mut tree);
        if let Some(written) = tree.iter().find_map(|n| match n.operator() {
            Operator::VariableIdentifierWrite { identifier } => Some(identifier.clone()),
            _ => None,
        }) {
            return Err(ExpressionError::Assignment(written));
        }
        let index: HashMap<&str, usize> = properties
            .iter()
            .enumerate()
            .map(|(i, p)| (p.as_str(), i))
            .collect();
        let mut variables: Vec<(String, VariableRef)> = Vec::new();
        for identifier in tree.iter_read_variable_identifiers() {
            if variables.iter().any(|(name, _)| name == identifier) {
                continue;
            }
            let reference = resolve(identifier, &index)
                .ok_or_else(|| ExpressionError::UnknownVariable(identifier.to_string()))?;
            variables.push((identifier.to_string(), reference));
        }
        let expression = Self {
            source: source.to_string(),
            tree,
            variables,
        };
        // Trial evaluation: catches unknown functions, wrong argument counts and types, and
        // non-numeric results before the node starts.
        let trial = EvaluationInput {
            properties: vec![
                PropertyInput {
                    value: Some(1.0),
                    delta: 1.0,
                    rate: 1.0,
                    seen: true
                };
                properties.len()
            ],
            dt_s: 1.0,
            time_s: 1.0,
            time_since_success_s: 1.0,
            mu: 1.0,
            threshold: 1.0,
        };
        expression.evaluate(&trial)?;
        Ok(expression)
    }

    /// The source text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Every variable the expression reads, with what it refers to.
    pub fn variables(&self) -> &[(String, VariableRef)] {
        &self.variables
    }

    /// Indices of the declared properties whose value the expression needs (any view but
    /// `.seen`, which is defined whether or not the property was perceived).
    pub fn needed_properties(&self) -> Vec<usize> {
        let mut needed: Vec<usize> = self
            .variables
            .iter()
            .filter_map(|(_, r)| match r {
                VariableRef::Property { index, view } if *view != PropertyView::Seen => {
                    Some(*index)
                }
                _ => None,
            })
            .collect();
        needed.sort_unstable();
        needed.dedup();
        needed
    }

    /// Evaluates the expression. A property without a value (`None`) is an error naming it;
    /// the caller decides beforehand what to do with missing properties.
    pub fn evaluate(&self, input: &EvaluationInput) -> Result<f64, ExpressionError> {
        let mut context: HashMapContext<DefaultNumericTypes> = HashMapContext::new();
        for (name, reference) in &self.variables {
            let value = match *reference {
                VariableRef::Internal(v) => Value::Float(match v {
                    InternalVariable::DtS => input.dt_s,
                    InternalVariable::TimeS => input.time_s,
                    InternalVariable::TimeSinceSuccessS => input.time_since_success_s,
                    InternalVariable::Mu => input.mu,
                    InternalVariable::Threshold => input.threshold,
                    InternalVariable::Pi => std::f64::consts::PI,
                    InternalVariable::Deg => std::f64::consts::PI / 180.0,
                }),
                VariableRef::Property { index, view } => {
                    let p = input.properties.get(index).copied().ok_or_else(|| {
                        ExpressionError::Evaluation(format!("no input for `{name}`"))
                    })?;
                    match view {
                        PropertyView::Value => Value::Float(p.value.ok_or_else(|| {
                            ExpressionError::Evaluation(format!("`{name}` has no value"))
                        })?),
                        PropertyView::Delta => Value::Float(p.delta),
                        PropertyView::Rate => Value::Float(p.rate),
                        PropertyView::Seen => Value::Boolean(p.seen),
                    }
                }
            };
            context
                .set_value(name.clone(), value)
                .map_err(|e| ExpressionError::Evaluation(e.to_string()))?;
        }
        match self.tree.eval_with_context(&context) {
            Ok(Value::Float(f)) => Ok(f),
            Ok(Value::Int(i)) => Ok(i as f64),
            Ok(other) => Err(ExpressionError::NotANumber(format!("{other:?}"))),
            Err(e) => Err(ExpressionError::Evaluation(e.to_string())),
        }
    }
}

/// Whether `s` is a valid object or property id: `[A-Za-z_][A-Za-z0-9_]*`.
pub fn is_valid_id(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn resolve(identifier: &str, properties: &HashMap<&str, usize>) -> Option<VariableRef> {
    if let Some(v) = InternalVariable::from_name(identifier) {
        return Some(VariableRef::Internal(v));
    }
    if let Some(&index) = properties.get(identifier) {
        return Some(VariableRef::Property {
            index,
            view: PropertyView::Value,
        });
    }
    let (base, suffix) = identifier.rsplit_once('.')?;
    let view = match suffix {
        "delta" => PropertyView::Delta,
        "rate" => PropertyView::Rate,
        "seen" => PropertyView::Seen,
        _ => return None,
    };
    properties
        .get(base)
        .map(|&index| VariableRef::Property { index, view })
}

/// Rewrites every integer constant as a float, so that `1/2` is 0.5 and not 0.
fn floatify_constants(node: &mut Node<DefaultNumericTypes>) {
    if let Operator::Const { value } = node.operator_mut() {
        if let Value::Int(i) = *value {
            *value = Value::Float(i as f64);
        }
    }
    for child in node.children_mut() {
        floatify_constants(child);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn props() -> Vec<String> {
        vec!["puck0.distance".into(), "goal.angle".into()]
    }

    fn input(distance: Option<f64>, angle: Option<f64>) -> EvaluationInput {
        EvaluationInput {
            properties: vec![
                PropertyInput {
                    value: distance,
                    delta: 0.5,
                    rate: 5.0,
                    seen: distance.is_some(),
                },
                PropertyInput {
                    value: angle,
                    delta: 0.0,
                    rate: 0.0,
                    seen: angle.is_some(),
                },
            ],
            dt_s: 0.1,
            time_s: 3.0,
            time_since_success_s: 2.0,
            mu: 4.0,
            threshold: 1.0,
        }
    }

    #[test]
    fn dotted_property_names_and_views_resolve() {
        let e = Expression::compile(
            "puck0.distance * 2 + puck0.distance.rate + goal.angle.delta",
            &props(),
        )
        .unwrap();
        assert_eq!(e.evaluate(&input(Some(1.5), Some(0.0))).unwrap(), 3.0 + 5.0);
        assert_eq!(e.needed_properties(), vec![0, 1]);
    }

    #[test]
    fn integer_literals_are_floats() {
        let e = Expression::compile("1/2 + 3/2", &props()).unwrap();
        assert_eq!(e.evaluate(&input(None, None)).unwrap(), 2.0);
    }

    #[test]
    fn internal_state_and_constants() {
        let e = Expression::compile(
            "mu + threshold + dt_s + time_s + time_since_success_s",
            &props(),
        )
        .unwrap();
        assert!((e.evaluate(&input(None, None)).unwrap() - 10.1).abs() < 1e-12);
        let e =
            Expression::compile("if(math::abs(goal.angle) < 20 * deg, 1, pi)", &props()).unwrap();
        assert_eq!(e.evaluate(&input(None, Some(0.3))).unwrap(), 1.0);
        assert_eq!(
            e.evaluate(&input(None, Some(0.4))).unwrap(),
            std::f64::consts::PI
        );
    }

    #[test]
    fn seen_is_not_needed() {
        let e = Expression::compile("if(goal.angle.seen, 1, 0)", &props()).unwrap();
        assert!(e.needed_properties().is_empty());
        assert_eq!(e.evaluate(&input(None, None)).unwrap(), 0.0);
        assert_eq!(e.evaluate(&input(None, Some(1.0))).unwrap(), 1.0);
    }

    #[test]
    fn compile_errors() {
        assert!(matches!(
            Expression::compile("1 +* (", &props()),
            Err(ExpressionError::Syntax(_))
        ));
        assert_eq!(
            Expression::compile("puck1.distance + 1", &props()).unwrap_err(),
            ExpressionError::UnknownVariable("puck1.distance".into())
        );
        assert_eq!(
            Expression::compile("puck0.distance.speed", &props()).unwrap_err(),
            ExpressionError::UnknownVariable("puck0.distance.speed".into())
        );
        assert!(matches!(
            Expression::compile("mu = 3", &props()),
            Err(ExpressionError::Assignment(_))
        ));
        assert!(matches!(
            Expression::compile("nosuchfn(1)", &props()),
            Err(ExpressionError::Evaluation(_))
        ));
        assert!(matches!(
            Expression::compile("mu > 1", &props()),
            Err(ExpressionError::NotANumber(_))
        ));
        assert!(matches!(
            Expression::compile("if(mu, 1, 2)", &props()),
            Err(ExpressionError::Evaluation(_))
        ));
    }

    #[test]
    fn missing_value_is_an_error_naming_it() {
        let e = Expression::compile("puck0.distance", &props()).unwrap();
        let err = e.evaluate(&input(None, None)).unwrap_err();
        assert!(err.to_string().contains("puck0.distance"), "{err}");
    }

    #[test]
    fn ids() {
        assert!(is_valid_id("puck0"));
        assert!(is_valid_id("_x"));
        assert!(!is_valid_id("0puck"));
        assert!(!is_valid_id("a-b"));
        assert!(!is_valid_id(""));
        assert!(!is_valid_id("a.b"));
    }
}
