//! Basic and complex actions (paper IV-E): definitions, progress level (Eq. 24),
//! coefficient functions with shape functions (Eq. 25) and the step error (Eq. 26).
//!
//! Definitions map one to one onto `eslas_msgs::SkillDefinition`, `ActionStep`,
//! `Reference` and `WeightedAction`.

use crate::config::AmafConfig;
use crate::control::Control;
use eslas_msgs::{ActionStep, Reference, SkillDefinition, WeightedAction};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Errors of action definitions.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ActionError {
    /// Unknown shape function id.
    #[error("action: unknown shape function `{0}`")]
    UnknownShape(String),
    /// Unknown control id.
    #[error("action: unknown control `{0}`")]
    UnknownControl(String),
    /// A definition that cannot be executed.
    #[error("action: invalid definition of `{id}`: {why}")]
    Invalid {
        /// Action id.
        id: String,
        /// Reason.
        why: String,
    },
}

/// A shape function f_s: [0, 1] -> R of a coefficient function (Eq. 25).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// f_s(x) = 0 (the coefficient is `start`).
    Constant,
    /// f_s(x) = x.
    Linear,
    /// f_s(x) = x^2.
    Square,
    /// f_s(x) = sqrt(x).
    Sqrt,
    /// f_s(x) = 3x^2 - 2x^3.
    Smoothstep,
    /// f_s(x) = 1 (a step: on as soon as the step runs).
    Step,
}

impl Shape {
    /// The shape's id (`WeightedAction.shape`).
    pub fn id(self) -> &'static str {
        match self {
            Shape::Constant => "constant",
            Shape::Linear => "linear",
            Shape::Square => "square",
            Shape::Sqrt => "sqrt",
            Shape::Smoothstep => "smoothstep",
            Shape::Step => "step",
        }
    }

    /// Parses a shape id.
    pub fn parse(s: &str) -> Result<Self, ActionError> {
        Ok(match s {
            "constant" => Shape::Constant,
            "linear" => Shape::Linear,
            "square" => Shape::Square,
            "sqrt" => Shape::Sqrt,
            "smoothstep" => Shape::Smoothstep,
            "step" => Shape::Step,
            other => return Err(ActionError::UnknownShape(other.to_string())),
        })
    }

    /// f_s(x) for x in [0, 1] (x is clamped): the shape of a coefficient function
    /// cf_a. Eq. (25).
    pub fn eval(self, x: f64) -> f64 {
        let x = if x.is_finite() {
            x.clamp(0.0, 1.0)
        } else {
            0.0
        };
        match self {
            Shape::Constant => 0.0,
            Shape::Linear => x,
            Shape::Square => x * x,
            Shape::Sqrt => x.sqrt(),
            Shape::Smoothstep => x * x * (3.0 - 2.0 * x),
            Shape::Step => 1.0,
        }
    }
}

/// Progress level V_pl of a step from its reference error V_r, success threshold t_R and
/// precondition threshold s_R. Eq. (24).
///
/// When s_R <= t_R the ramp is empty: V_pl is 1 at or below t_R and 0 above.
pub fn progress_level(v_r: f64, t_r: f64, s_r: f64) -> f64 {
    if !v_r.is_finite() {
        return 0.0;
    }
    if v_r <= t_r {
        return 1.0;
    }
    if v_r >= s_r || s_r <= t_r {
        return 0.0;
    }
    (s_r - v_r) / (s_r - t_r)
}

/// A coefficient function cf_a(V_pl) = start + f_s(V_pl) * scale, clamped to [0, 1]:
/// the coefficient c_a of Eq. (25).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoefficientFn {
    /// Shape function f_s.
    pub shape: Shape,
    /// Scaling factor.
    pub scale: f64,
    /// Starting value.
    pub start: f64,
}

impl CoefficientFn {
    /// A constant coefficient `c`.
    pub fn constant(c: f64) -> Self {
        Self {
            shape: Shape::Constant,
            scale: 0.0,
            start: c,
        }
    }

    /// c_a(V_pl). Eq. (25).
    pub fn coefficient(&self, v_pl: f64) -> f64 {
        let cf = self.start + self.shape.eval(v_pl) * self.scale;
        if !cf.is_finite() || cf < 0.0 {
            0.0
        } else if cf > 1.0 {
            1.0
        } else {
            cf
        }
    }
}

/// How a reference or weighted action relates two targets: its value is not p of its
/// target t itself but a value of the pair (t, `other`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// p(t) - p(`other`), an angle wrapped to (-pi, pi] (e.g. the bearing of one object
    /// from another's, 0 when both are in the same direction).
    Difference {
        /// Index of the other target.
        other: usize,
    },
    /// p of the point P `offset_m` beyond target t on the line from `other`:
    /// P = x_t + offset_m (x_t - x_other) / |x_t - x_other|, with x the position of a
    /// target in the robot's frame from its polar pair (`perception.polar`: x = d (cos a,
    /// sin a)). p is the pair's angle (the bearing of P, rad) or its distance (|P|, m).
    Beyond {
        /// Index of the other target.
        other: usize,
        /// Offset of P beyond target t, m (>= 0).
        offset_m: f64,
    },
}

impl Relation {
    /// The other target of the relation.
    pub fn other(&self) -> usize {
        match self {
            Relation::Difference { other } | Relation::Beyond { other, .. } => *other,
        }
    }

    /// `relation` of `eslas_msgs::Reference` / `WeightedAction`.
    pub fn id(&self) -> &'static str {
        match self {
            Relation::Difference { .. } => "difference",
            Relation::Beyond { .. } => "beyond",
        }
    }
}

/// Reads a relation of a knowledge file: a [`Relation`], or the target index of a
/// difference as files before [`Relation::Beyond`] wrote it (`relative_to: 1`).
fn relation_compat<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Relation>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Repr {
        Index(usize),
        Relation(Relation),
    }
    Ok(Option::<Repr>::deserialize(d)?.map(|r| match r {
        Repr::Index(other) => Relation::Difference { other },
        Repr::Relation(r) => r,
    }))
}

/// A reference <c, p, t, w> of a step (IV-E.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefDef {
    /// Control c.
    pub control: Control,
    /// Property p.
    pub property: String,
    /// Index t into the target list.
    pub target_index: usize,
    /// Weight w >= 0.
    pub weight: f64,
    /// A relation between target t and another target ([`Relation`]); `None`: the
    /// reference is on p of target t.
    #[serde(default, alias = "relative_to", deserialize_with = "relation_compat")]
    pub relation: Option<Relation>,
}

/// A weighted basic action <c_a, p_a, t_a, cf_a> of a step (IV-E.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightedDef {
    /// Control c_a.
    pub control: Control,
    /// Property p_a.
    pub property: String,
    /// Index t_a into the target list.
    pub target_index: usize,
    /// Coefficient function cf_a.
    pub coefficient: CoefficientFn,
    /// A relation between two targets, as in [`RefDef::relation`].
    #[serde(default, alias = "relative_to", deserialize_with = "relation_compat")]
    pub relation: Option<Relation>,
}

/// A keep-out of a step: along the way to its references, property `property` of target
/// `target_index` stays at or above `min` (e.g. a distance: the robot keeps out of a
/// circle round the target). The ERROR MINIMIZER adds the depth below `min` of every
/// predicted tick of a rollout, weighted by `search.keep_out_weight`, to the step error
/// (a soft constraint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeepOut {
    /// Index into the target list.
    pub target_index: usize,
    /// The property kept at or above `min` (not an angle).
    pub property: String,
    /// The least value, in the property's unit.
    pub min: f64,
}

/// The current and initial value (av, iv) of property `p` of target `t`, or of a
/// [`Relation`] of `t` to another target. `None` if a value is missing.
fn term_values(
    src: &dyn ValueSource,
    t: usize,
    rel: Option<&Relation>,
    p: &str,
) -> Option<(f64, f64)> {
    let one = |t: usize| -> Option<(f64, f64)> {
        let av = src.value(t, p)?;
        Some((av, src.initial(t, p).unwrap_or(av)))
    };
    let (av, iv) = one(t)?;
    match rel {
        None => Some((av, iv)),
        Some(Relation::Difference { other }) => {
            let (bv, jv) = one(*other)?;
            let d = |x: f64, y: f64| {
                if src.angular(p) {
                    crate::control::wrap_angle(x - y)
                } else {
                    x - y
                }
            };
            Some((d(av, bv), d(iv, jv)))
        }
        Some(Relation::Beyond { other, offset_m }) => {
            // the point moves with both targets: its value at the start is not a
            // reference, so iv = av
            let v = beyond_value(src, t, *other, *offset_m, p)?;
            Some((v, v))
        }
    }
}

/// p of the point of [`Relation::Beyond`]: `offset_m` beyond target `t` on the line from
/// target `other`, from the polar pair of `src`. `None` without a polar pair, for another
/// property, or if a value is missing.
fn beyond_value(
    src: &dyn ValueSource,
    t: usize,
    other: usize,
    offset_m: f64,
    p: &str,
) -> Option<f64> {
    let (angle, distance) = src.polar()?;
    let pos = |i: usize| -> Option<(f64, f64)> {
        let a = src.value(i, angle)?;
        let d = src.value(i, distance)?;
        Some((d * a.cos(), d * a.sin()))
    };
    let (xa, ya) = pos(t)?;
    let (xb, yb) = pos(other)?;
    let (ex, ey) = (xa - xb, ya - yb);
    let n = (ex * ex + ey * ey).sqrt().max(1e-9);
    let (px, py) = (xa + offset_m * ex / n, ya + offset_m * ey / n);
    if p == angle {
        Some(py.atan2(px))
    } else if p == distance {
        Some((px * px + py * py).sqrt())
    } else {
        None
    }
}

/// A step <l_R, t_R, s_R, l_A> (IV-E.2, Fig. 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepDef {
    /// l_R.
    pub references: Vec<RefDef>,
    /// t_R, success condition threshold.
    pub success_threshold: f64,
    /// s_R, precondition threshold.
    pub precondition_threshold: f64,
    /// l_A.
    pub actions: Vec<WeightedDef>,
    /// A property kept at or above a least value along the way ([`KeepOut`]); `None`:
    /// none.
    #[serde(default)]
    pub keep_out: Option<KeepOut>,
}

/// The value of a property of a target, and its value when the action started.
pub trait ValueSource {
    /// Current value av of `property` of target `target_index`.
    fn value(&self, target_index: usize, property: &str) -> Option<f64>;
    /// Value iv at the action's start.
    fn initial(&self, target_index: usize, property: &str) -> Option<f64>;
    /// Whether `property` is an angle.
    fn angular(&self, property: &str) -> bool;
    /// The (angle, distance) properties that place a target in the robot's frame
    /// (`perception.polar`), for [`Relation::Beyond`]; `None`: none.
    fn polar(&self) -> Option<(&str, &str)>;
}

impl StepDef {
    /// Reference error V_r: the weighted sum of the references' errors (IV-E.2), the
    /// input of Eq. (24). `None` if a referenced value is missing.
    pub fn reference_error(&self, src: &dyn ValueSource) -> Option<f64> {
        let mut v = 0.0;
        for r in &self.references {
            let (av, iv) = term_values(src, r.target_index, r.relation.as_ref(), &r.property)?;
            v += r.weight * r.control.error(iv, av, src.angular(&r.property));
        }
        Some(v)
    }

    /// V_pl of this step. Eq. (24).
    pub fn progress(&self, src: &dyn ValueSource) -> Option<f64> {
        self.reference_error(src)
            .map(|v| progress_level(v, self.success_threshold, self.precondition_threshold))
    }

    /// The coefficients c_a of l_A at progress level `v_pl`. Eq. (25).
    pub fn coefficients(&self, v_pl: f64) -> Vec<f64> {
        self.actions
            .iter()
            .map(|a| a.coefficient.coefficient(v_pl))
            .collect()
    }

    /// The step error f_s = sum_a c_a(V_pl) e_a(p_a) with given coefficients. Eq. (26).
    pub fn step_error(&self, coefficients: &[f64], src: &dyn ValueSource) -> Option<f64> {
        let mut e = 0.0;
        for (a, c) in self.actions.iter().zip(coefficients) {
            if *c == 0.0 {
                continue;
            }
            let (av, iv) = term_values(src, a.target_index, a.relation.as_ref(), &a.property)?;
            e += c * a.control.error(iv, av, src.angular(&a.property));
        }
        Some(e)
    }

    /// Every (control, property, target index) the step uses: those of its references,
    /// then of its weighted actions, each followed by the other target of a relation.
    pub fn uses(&self) -> Vec<(Control, &str, usize)> {
        let mut v = Vec::new();
        let terms = self
            .references
            .iter()
            .map(|r| {
                (
                    r.control,
                    r.property.as_str(),
                    r.target_index,
                    r.relation.map(|rel| rel.other()),
                )
            })
            .chain(self.actions.iter().map(|a| {
                (
                    a.control,
                    a.property.as_str(),
                    a.target_index,
                    a.relation.map(|rel| rel.other()),
                )
            }));
        for (c, p, t, rel) in terms {
            v.push((c, p, t));
            if let Some(r) = rel {
                v.push((c, p, r));
            }
        }
        v
    }

    /// Number of targets referenced (max index + 1).
    pub fn targets(&self) -> usize {
        self.references
            .iter()
            .map(|r| r.target_index.max(r.relation.map_or(0, |rel| rel.other())) + 1)
            .chain(
                self.actions
                    .iter()
                    .map(|a| a.target_index.max(a.relation.map_or(0, |rel| rel.other())) + 1),
            )
            .chain(self.keep_out.iter().map(|k| k.target_index + 1))
            .max()
            .unwrap_or(0)
    }
}

/// (`relative_to_index`, `relation`, `beyond_m`) of `eslas_msgs::Reference` /
/// `WeightedAction` for a relation.
fn relation_fields(r: Option<&Relation>) -> (i32, String, f64) {
    match r {
        None => (-1, String::new(), 0.0),
        Some(rel) => (
            i32::try_from(rel.other()).unwrap_or(i32::MAX),
            rel.id().to_string(),
            match rel {
                Relation::Beyond { offset_m, .. } => *offset_m,
                Relation::Difference { .. } => 0.0,
            },
        ),
    }
}

/// The [`ActionError::Invalid`] of a message field (the caller names the action).
fn invalid<T>(why: String) -> Result<T, ActionError> {
    Err(ActionError::Invalid {
        id: String::new(),
        why,
    })
}

/// The relation of the fields `relative_to_index` (-1: none), `relation` (`difference`
/// or `beyond`; empty without a relation) and `beyond_m` (m, finite and >= 0).
fn relation_of(index: i32, kind: &str, beyond_m: f64) -> Result<Option<Relation>, ActionError> {
    let other = match index {
        -1 if kind.is_empty() => return Ok(None),
        -1 => return invalid(format!("relation `{kind}` without a relative_to_index")),
        i if i >= 0 => i as usize,
        i => {
            return invalid(format!(
                "relative_to_index {i} (must be -1 or a target index)"
            ))
        }
    };
    match kind {
        "difference" => Ok(Some(Relation::Difference { other })),
        "beyond" if beyond_m.is_finite() && beyond_m >= 0.0 => Ok(Some(Relation::Beyond {
            other,
            offset_m: beyond_m,
        })),
        "beyond" => invalid(format!("beyond_m {beyond_m} (must be finite and >= 0)")),
        k => invalid(format!("unknown relation `{k}` (difference or beyond)")),
    }
}

/// (`keep_out_index`, `keep_out_property`, `keep_out_min`) of `eslas_msgs::ActionStep`
/// for a keep-out.
fn keep_out_fields(k: Option<&KeepOut>) -> (i32, String, f64) {
    match k {
        None => (-1, String::new(), 0.0),
        Some(k) => (
            i32::try_from(k.target_index).unwrap_or(i32::MAX),
            k.property.clone(),
            k.min,
        ),
    }
}

/// The keep-out of the fields `keep_out_index` (-1: none), `keep_out_property` and
/// `keep_out_min` of `eslas_msgs::ActionStep`.
fn keep_out_of(index: i32, property: &str, min: f64) -> Result<Option<KeepOut>, ActionError> {
    match index {
        -1 => Ok(None),
        i if i < 0 => invalid(format!("keep_out_index {i} (must be -1 or a target index)")),
        _ if property.is_empty() => invalid("a keep_out_index without a keep_out_property".into()),
        _ if !min.is_finite() => invalid(format!("keep_out_min {min} (must be finite)")),
        i => Ok(Some(KeepOut {
            target_index: i as usize,
            property: property.to_string(),
            min,
        })),
    }
}

/// An abstract action of AMAF: basic <c, p> or complex (ordered steps) (IV-E).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ActionDef {
    /// A basic action <c, p> on target 0 (IV-E.1).
    Basic {
        /// Control.
        control: Control,
        /// Property.
        property: String,
    },
    /// A complex action (IV-E.2).
    Complex {
        /// Number of targets.
        targets: usize,
        /// Ordered steps.
        steps: Vec<StepDef>,
    },
}

impl ActionDef {
    /// The id of the basic action <c, p>: `"<control>_<property>"`.
    pub fn basic_id(control: &Control, property: &str) -> String {
        format!("{}_{}", control.id(), property)
    }

    /// Number of target objects.
    pub fn targets(&self) -> usize {
        match self {
            ActionDef::Basic { .. } => 1,
            ActionDef::Complex { targets, .. } => *targets,
        }
    }

    /// The executable steps. A basic action runs as one step whose reference and only
    /// weighted action are the action itself; t_R comes from the configuration and s_R is
    /// the error at the start, so V_pl ramps from 0 at the start to 1 at success.
    pub fn steps(
        &self,
        cfg: &AmafConfig,
        initial_error: impl Fn(&Control, &str) -> Option<f64>,
    ) -> Vec<StepDef> {
        match self {
            ActionDef::Basic { control, property } => {
                let t = cfg.success_threshold(property);
                let iv_err = initial_error(control, property).unwrap_or(t);
                let t_r = match control {
                    Control::Decrease | Control::ChangeBy(_) => t,
                    // success once |av| grew by t over |iv|: 1/(1 + |iv| + t)
                    Control::Increase => {
                        let iv_abs = if iv_err > 0.0 {
                            1.0 / iv_err - 1.0
                        } else {
                            0.0
                        };
                        1.0 / (1.0 + iv_abs + t)
                    }
                };
                vec![StepDef {
                    references: vec![RefDef {
                        control: *control,
                        property: property.clone(),
                        target_index: 0,
                        weight: 1.0,
                        relation: None,
                    }],
                    success_threshold: t_r,
                    precondition_threshold: iv_err.max(t_r * (1.0 + 1e-9)),
                    actions: vec![WeightedDef {
                        control: *control,
                        property: property.clone(),
                        target_index: 0,
                        coefficient: CoefficientFn::constant(1.0),
                        relation: None,
                    }],
                    keep_out: None,
                }]
            }
            ActionDef::Complex { steps, .. } => steps.clone(),
        }
    }

    /// The `SkillDefinition` of this action.
    pub fn to_definition(
        &self,
        id: &str,
        default_targets: Vec<String>,
        score: f64,
    ) -> SkillDefinition {
        match self {
            ActionDef::Basic { control, property } => SkillDefinition {
                id: id.to_string(),
                kind: SkillDefinition::BASIC,
                control: control.id(),
                property: property.clone(),
                targets: 1,
                default_targets,
                steps: Vec::new(),
                score,
            },
            ActionDef::Complex { targets, steps } => SkillDefinition {
                id: id.to_string(),
                kind: SkillDefinition::COMPLEX,
                control: String::new(),
                property: String::new(),
                targets: *targets as u32,
                default_targets,
                steps: steps
                    .iter()
                    .map(|s| {
                        let (keep_out_index, keep_out_property, keep_out_min) =
                            keep_out_fields(s.keep_out.as_ref());
                        ActionStep {
                            references: s
                                .references
                                .iter()
                                .map(|r| {
                                    let (relative_to_index, relation, beyond_m) =
                                        relation_fields(r.relation.as_ref());
                                    Reference {
                                        control: r.control.id(),
                                        property: r.property.clone(),
                                        target_index: r.target_index as u32,
                                        weight: r.weight,
                                        relative_to_index,
                                        relation,
                                        beyond_m,
                                    }
                                })
                                .collect(),
                            success_threshold: s.success_threshold,
                            precondition_threshold: s.precondition_threshold,
                            actions: s
                                .actions
                                .iter()
                                .map(|a| {
                                    let (relative_to_index, relation, beyond_m) =
                                        relation_fields(a.relation.as_ref());
                                    WeightedAction {
                                        control: a.control.id(),
                                        property: a.property.clone(),
                                        target_index: a.target_index as u32,
                                        shape: a.coefficient.shape.id().to_string(),
                                        scale: a.coefficient.scale,
                                        start: a.coefficient.start,
                                        relative_to_index,
                                        relation,
                                        beyond_m,
                                    }
                                })
                                .collect(),
                            keep_out_index,
                            keep_out_property,
                            keep_out_min,
                        }
                    })
                    .collect(),
                score,
            },
        }
    }

    /// Parses a `SkillDefinition` (the inverse of [`ActionDef::to_definition`]);
    /// `delta` is the configured delta of the `change_by` control.
    pub fn from_definition(d: &SkillDefinition, delta: f64) -> Result<Self, ActionError> {
        let control = |s: &str| {
            Control::parse(s, delta).ok_or_else(|| ActionError::UnknownControl(s.to_string()))
        };
        match d.kind {
            SkillDefinition::BASIC => Ok(ActionDef::Basic {
                control: control(&d.control)?,
                property: d.property.clone(),
            }),
            SkillDefinition::COMPLEX => {
                let mut steps = Vec::new();
                for s in &d.steps {
                    let mut references = Vec::new();
                    for r in &s.references {
                        references.push(RefDef {
                            control: control(&r.control)?,
                            property: r.property.clone(),
                            target_index: r.target_index as usize,
                            weight: r.weight,
                            relation: relation_of(r.relative_to_index, &r.relation, r.beyond_m)?,
                        });
                    }
                    let mut actions = Vec::new();
                    for a in &s.actions {
                        actions.push(WeightedDef {
                            control: control(&a.control)?,
                            property: a.property.clone(),
                            target_index: a.target_index as usize,
                            coefficient: CoefficientFn {
                                shape: Shape::parse(&a.shape)?,
                                scale: a.scale,
                                start: a.start,
                            },
                            relation: relation_of(a.relative_to_index, &a.relation, a.beyond_m)?,
                        });
                    }
                    steps.push(StepDef {
                        references,
                        success_threshold: s.success_threshold,
                        precondition_threshold: s.precondition_threshold,
                        actions,
                        keep_out: keep_out_of(
                            s.keep_out_index,
                            &s.keep_out_property,
                            s.keep_out_min,
                        )?,
                    });
                }
                let def = ActionDef::Complex {
                    targets: d.targets as usize,
                    steps,
                };
                def.check(&d.id)?;
                Ok(def)
            }
            k => Err(ActionError::Invalid {
                id: d.id.clone(),
                why: format!("unknown kind {k}"),
            }),
        }
    }

    /// Checks that a complex action is executable: at least one step, target indices in
    /// range, finite non-negative weights and thresholds.
    pub fn check(&self, id: &str) -> Result<(), ActionError> {
        let ActionDef::Complex { targets, steps } = self else {
            return Ok(());
        };
        let bad = |why: String| {
            Err(ActionError::Invalid {
                id: id.to_string(),
                why,
            })
        };
        if steps.is_empty() {
            return bad("no steps".into());
        }
        for (i, s) in steps.iter().enumerate() {
            if s.targets() > *targets {
                return bad(format!("step {i} references a target index >= {targets}"));
            }
            if !(s.success_threshold.is_finite()
                && s.success_threshold >= 0.0
                && s.precondition_threshold.is_finite())
            {
                return bad(format!("step {i} has invalid thresholds"));
            }
            if s.references
                .iter()
                .any(|r| !(r.weight.is_finite() && r.weight >= 0.0))
            {
                return bad(format!("step {i} has an invalid reference weight"));
            }
            if s.references.is_empty() {
                return bad(format!("step {i} has no references"));
            }
            if s.actions.is_empty() {
                return bad(format!("step {i} has no weighted actions"));
            }
            let relations = s
                .references
                .iter()
                .map(|r| (r.target_index, r.relation))
                .chain(s.actions.iter().map(|a| (a.target_index, a.relation)));
            for (t, rel) in relations {
                match rel {
                    Some(r) if r.other() == t => {
                        return bad(format!("step {i} relates target {t} to itself"));
                    }
                    Some(Relation::Beyond { offset_m, .. })
                        if !(offset_m.is_finite() && offset_m >= 0.0) =>
                    {
                        return bad(format!("step {i} has a beyond offset of {offset_m} m"));
                    }
                    _ => {}
                }
            }
            if s.keep_out.as_ref().is_some_and(|k| !k.min.is_finite()) {
                return bad(format!("step {i} has a non-finite keep-out minimum"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    struct Vals {
        now: BTreeMap<(usize, String), f64>,
        init: BTreeMap<(usize, String), f64>,
    }
    impl ValueSource for Vals {
        fn value(&self, t: usize, p: &str) -> Option<f64> {
            self.now.get(&(t, p.to_string())).copied()
        }
        fn initial(&self, t: usize, p: &str) -> Option<f64> {
            self.init.get(&(t, p.to_string())).copied()
        }
        fn angular(&self, p: &str) -> bool {
            p == "angle"
        }
        fn polar(&self) -> Option<(&str, &str)> {
            Some(("angle", "distance"))
        }
    }

    #[test]
    fn progress_level_eq24() {
        // t_R = 1, s_R = 3
        assert_eq!(progress_level(4.0, 1.0, 3.0), 0.0);
        assert_eq!(progress_level(3.0, 1.0, 3.0), 0.0);
        assert!((progress_level(2.0, 1.0, 3.0) - 0.5).abs() < 1e-12);
        assert!((progress_level(1.5, 1.0, 3.0) - 0.75).abs() < 1e-12);
        assert_eq!(progress_level(0.5, 1.0, 3.0), 1.0);
        assert_eq!(progress_level(f64::NAN, 1.0, 3.0), 0.0);
        // empty ramp
        assert_eq!(progress_level(2.0, 1.0, 1.0), 0.0);
        assert_eq!(progress_level(0.9, 1.0, 1.0), 1.0);
    }

    #[test]
    fn coefficient_eq25() {
        let cf = CoefficientFn {
            shape: Shape::Linear,
            scale: 2.0,
            start: -0.5,
        };
        assert_eq!(cf.coefficient(0.0), 0.0); // -0.5 clamped
        assert!((cf.coefficient(0.5) - 0.5).abs() < 1e-12);
        assert_eq!(cf.coefficient(1.0), 1.0); // 1.5 clamped
        let sq = CoefficientFn {
            shape: Shape::Square,
            scale: 1.0,
            start: 0.0,
        };
        assert!((sq.coefficient(0.5) - 0.25).abs() < 1e-12);
        let sm = CoefficientFn {
            shape: Shape::Smoothstep,
            scale: 1.0,
            start: 0.0,
        };
        assert!((sm.coefficient(0.5) - 0.5).abs() < 1e-12);
        assert_eq!(CoefficientFn::constant(0.3).coefficient(0.9), 0.3);
        for s in ["constant", "linear", "square", "sqrt", "smoothstep", "step"] {
            assert_eq!(Shape::parse(s).unwrap().id(), s);
        }
        assert!(Shape::parse("wiggle").is_err());
    }

    fn two_target_step() -> StepDef {
        StepDef {
            references: vec![
                RefDef {
                    control: Control::Decrease,
                    property: "angle".into(),
                    target_index: 0,
                    weight: 1.0,
                    relation: None,
                },
                RefDef {
                    control: Control::Decrease,
                    property: "distance".into(),
                    target_index: 1,
                    weight: 0.5,
                    relation: None,
                },
            ],
            success_threshold: 0.2,
            precondition_threshold: 2.2,
            actions: vec![
                WeightedDef {
                    control: Control::Decrease,
                    property: "angle".into(),
                    target_index: 0,
                    coefficient: CoefficientFn::constant(1.0),
                    relation: None,
                },
                WeightedDef {
                    control: Control::ChangeBy(-1.0),
                    property: "distance".into(),
                    target_index: 1,
                    coefficient: CoefficientFn {
                        shape: Shape::Linear,
                        scale: 1.0,
                        start: 0.0,
                    },
                    relation: None,
                },
            ],
            keep_out: None,
        }
    }

    #[test]
    fn step_error_eq26_multi_target() {
        let s = two_target_step();
        let mut now = BTreeMap::new();
        now.insert((0, "angle".to_string()), -0.4);
        now.insert((1, "distance".to_string()), 2.0);
        let mut init = BTreeMap::new();
        init.insert((1, "distance".to_string()), 4.0);
        let v = Vals { now, init };
        // V_r = |-0.4| + 0.5 * 2.0 = 1.4 ; V_pl = (2.2 - 1.4) / 2.0 = 0.4
        let vr = s.reference_error(&v).unwrap();
        assert!((vr - 1.4).abs() < 1e-12);
        let vpl = s.progress(&v).unwrap();
        assert!((vpl - 0.4).abs() < 1e-12);
        let c = s.coefficients(vpl);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0], 1.0);
        assert!((c[1] - 0.4).abs() < 1e-12);
        // f_s = 1 * 0.4 + 0.4 * |4 - 1 - 2| = 0.8
        let e = s.step_error(&c, &v).unwrap();
        assert!((e - 0.8).abs() < 1e-12);
        assert_eq!(s.targets(), 2);
    }

    #[test]
    fn definition_round_trip() {
        let def = ActionDef::Complex {
            targets: 2,
            steps: vec![two_target_step()],
        };
        let msg = def.to_definition("c1", vec!["puck0".into(), "goal".into()], 0.7);
        assert_eq!(msg.kind, SkillDefinition::COMPLEX);
        assert_eq!(msg.steps[0].actions[1].shape, "linear");
        let back = ActionDef::from_definition(&msg, -1.0).unwrap();
        assert_eq!(back, def);
        let basic = ActionDef::Basic {
            control: Control::Decrease,
            property: "angle".into(),
        };
        let m = basic.to_definition("decrease_angle", vec!["puck0".into()], 1.0);
        assert_eq!(ActionDef::from_definition(&m, 1.0).unwrap(), basic);
        // invalid: target index out of range
        let bad = ActionDef::Complex {
            targets: 1,
            steps: vec![two_target_step()],
        };
        assert!(bad.check("bad").is_err());
    }

    #[test]
    fn basic_action_as_one_step() {
        let cfg = AmafConfig::default();
        let b = ActionDef::Basic {
            control: Control::Decrease,
            property: "angle".into(),
        };
        let steps = b.steps(&cfg, |_, _| Some(1.0));
        assert_eq!(steps.len(), 1);
        assert_eq!(steps[0].success_threshold, cfg.success_threshold("angle"));
        assert_eq!(steps[0].precondition_threshold, 1.0);
    }

    /// A step whose reference and action are on the point 0.5 m beyond target 0 on the
    /// line from target 1, keeping out of 0.5 m round target 0.
    fn beyond_step(property: &str) -> StepDef {
        let rel = Some(Relation::Beyond {
            other: 1,
            offset_m: 0.5,
        });
        StepDef {
            references: vec![RefDef {
                control: Control::Decrease,
                property: property.into(),
                target_index: 0,
                weight: 1.0,
                relation: rel,
            }],
            success_threshold: 0.1,
            precondition_threshold: 3.0,
            actions: vec![WeightedDef {
                control: Control::Decrease,
                property: property.into(),
                target_index: 0,
                coefficient: CoefficientFn::constant(1.0),
                relation: rel,
            }],
            keep_out: Some(KeepOut {
                target_index: 0,
                property: "distance".into(),
                min: 0.5,
            }),
        }
    }

    /// Target 0 at (2, 0) in the robot's frame, target 1 at (2, 2): the point 0.5 m beyond
    /// target 0 from target 1 is (2, -0.5).
    fn beyond_values() -> Vals {
        let mut now = BTreeMap::new();
        now.insert((0, "angle".to_string()), 0.0);
        now.insert((0, "distance".to_string()), 2.0);
        now.insert((1, "angle".to_string()), std::f64::consts::FRAC_PI_4);
        now.insert((1, "distance".to_string()), 8f64.sqrt());
        Vals {
            now,
            init: BTreeMap::new(),
        }
    }

    #[test]
    fn the_point_beyond_a_target() {
        let src = beyond_values();
        let d = beyond_step("distance").reference_error(&src).unwrap();
        assert!((d - (4.0f64 + 0.25).sqrt()).abs() < 1e-12, "{d}");
        let a = beyond_step("angle").reference_error(&src).unwrap();
        assert!((a - (0.5f64 / 2.0).atan()).abs() < 1e-12, "{a}");
        // another property has no value of the point
        assert_eq!(beyond_step("speed").reference_error(&src), None);
    }

    #[test]
    fn relations_and_keep_outs_round_trip_through_messages() {
        let def = ActionDef::Complex {
            targets: 2,
            steps: vec![beyond_step("distance"), two_target_step()],
        };
        let msg = def.to_definition("aim", vec!["puck0".into(), "goal".into()], 0.5);
        let r = &msg.steps[0].references[0];
        assert_eq!(
            (r.relative_to_index, r.relation.as_str(), r.beyond_m),
            (1, "beyond", 0.5)
        );
        assert_eq!(msg.steps[0].keep_out_index, 0);
        assert_eq!(msg.steps[0].keep_out_property, "distance");
        assert_eq!(msg.steps[1].keep_out_index, -1);
        assert_eq!(msg.steps[1].references[0].relation, "");
        assert_eq!(ActionDef::from_definition(&msg, -1.0).unwrap(), def);
        // forged fields are named
        let forge = |f: &dyn Fn(&mut SkillDefinition)| {
            let mut m = msg.clone();
            f(&mut m);
            ActionDef::from_definition(&m, -1.0)
                .unwrap_err()
                .to_string()
        };
        let e = forge(&|m| m.steps[0].references[0].relation = "around".into());
        assert!(e.contains("unknown relation `around`"), "{e}");
        let e = forge(&|m| m.steps[0].actions[0].beyond_m = f64::NAN);
        assert!(e.contains("beyond_m NaN"), "{e}");
        let e = forge(&|m| m.steps[1].references[0].relation = "beyond".into());
        assert!(e.contains("without a relative_to_index"), "{e}");
        let e = forge(&|m| m.steps[0].keep_out_index = -3);
        assert!(e.contains("keep_out_index -3"), "{e}");
        let e = forge(&|m| m.steps[0].keep_out_min = f64::INFINITY);
        assert!(e.contains("keep_out_min"), "{e}");
        let e = forge(&|m| m.steps[0].keep_out_property.clear());
        assert!(e.contains("keep_out_property"), "{e}");
        let e = forge(&|m| m.steps[0].references[0].relative_to_index = 0);
        assert!(e.contains("relates target 0 to itself"), "{e}");
    }

    #[test]
    fn knowledge_files_with_a_relative_to_index_still_read() {
        let old = r#"{"control":"Decrease","property":"angle","target_index":0,"weight":1.0,"relative_to":1}"#;
        let r: RefDef = serde_json::from_str(old).unwrap();
        assert_eq!(r.relation, Some(Relation::Difference { other: 1 }));
        let none = r#"{"control":"Decrease","property":"angle","target_index":0,"weight":1.0,"relative_to":null}"#;
        assert_eq!(serde_json::from_str::<RefDef>(none).unwrap().relation, None);
        let step = beyond_step("angle");
        let text = serde_json::to_string(&step).unwrap();
        assert_eq!(serde_json::from_str::<StepDef>(&text).unwrap(), step);
    }
}
