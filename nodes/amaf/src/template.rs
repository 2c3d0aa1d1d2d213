//! Complex-action templates (paper IV-E.2, IV-F): declarations, as plain data, of the
//! complex actions the ACTION MANAGER creates from the basic actions it has learned.
//!
//! The paper's ACTION MANAGER "creates new actions"; how a complex action (ordered steps
//! <l_R, t_R, s_R, l_A>, Fig. 9) is put together from basic ones it leaves open. A
//! [`ComplexTemplate`] says it as data:
//! - its [`Binding`]: which basic actions it combines (its *components*) and, for a
//!   multi-target action, on which objects (its *target slots*), with the conditions
//!   (maturity, trials) under which it applies;
//! - its [`IdPattern`]: the id of the resulting action, from the ids of its basic actions;
//! - its steps ([`StepTemplate`]): references and weighted actions, each a component on a
//!   target slot; the thresholds t_R and s_R follow from them.
//!
//! [`ComplexTemplate::bind`] finds every way a template applies to the actions known so
//! far and [`ComplexTemplate::instantiate`] builds the [`ActionDef`] of one of them: one
//! routine for every template. [`TemplateSet::standard`] holds the five templates of
//! this implementation ([`ComplexTemplate::then`], [`ComplexTemplate::carry`],
//! [`ComplexTemplate::approach_carry`], [`ComplexTemplate::align_carry`] and
//! [`ComplexTemplate::aim_carry`], whose first steps relate two targets:
//! [`ReferenceTemplate::relation`]); a user declares another one as a value and adds
//! it with [`TemplateSet::push`], without writing a constructor.

use crate::action::{
    ActionDef, CoefficientFn, KeepOut, RefDef, Relation, Shape, StepDef, WeightedDef,
};
use crate::config::AmafConfig;
use crate::control::Control;
use crate::manager::ManagedAction;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use thiserror::Error;

/// The precondition threshold s_R of a step is at least this multiple of the sum T of its
/// references' success thresholds, so that its progress level (Eq. 24) has a ramp even
/// when the recorded initial errors are small.
pub const PRECONDITION_MIN_FACTOR: f64 = 2.0;

/// Relative margin by which a step with a [`StepTemplate::threshold_factor`] keeps its
/// precondition threshold s_R above its success threshold t_R (Eq. 24 needs s_R > t_R
/// for a ramp).
pub const PRECONDITION_MARGIN: f64 = 1e-9;

/// Errors of template declarations.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TemplateError {
    /// A declaration that cannot be instantiated.
    #[error("template `{name}`: {why}")]
    Invalid {
        /// Template name.
        name: String,
        /// Reason.
        why: String,
    },
    /// Two templates of a set with the same name.
    #[error("template `{0}` declared twice")]
    Duplicate(String),
}

/// An AMAF setting a template can read when it is instantiated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TemplateParameter {
    /// `complex_steps.approach_threshold_factor`.
    ApproachThresholdFactor,
    /// `complex_steps.reach_threshold_factor`.
    ReachThresholdFactor,
    /// `complex_steps.reach_angle_weight`.
    ReachAngleWeight,
    /// The reach distance: the success threshold of the basic action on the distance of
    /// `perception.polar` (where a "reach" of a target ends), m; 0 without a polar pair.
    ReachDistance,
}

impl TemplateParameter {
    /// The setting's value in `cfg`.
    pub fn value(self, cfg: &AmafConfig) -> f64 {
        match self {
            TemplateParameter::ApproachThresholdFactor => {
                cfg.complex_steps.approach_threshold_factor
            }
            TemplateParameter::ReachThresholdFactor => cfg.complex_steps.reach_threshold_factor,
            TemplateParameter::ReachAngleWeight => cfg.complex_steps.reach_angle_weight,
            TemplateParameter::ReachDistance => cfg
                .perception
                .polar
                .as_ref()
                .map_or(0.0, |pp| cfg.success_threshold(&pp.distance)),
        }
    }
}

/// A number of a template: a constant, or an AMAF setting read at instantiation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Scalar {
    /// A constant.
    Value(f64),
    /// An AMAF setting.
    Parameter(TemplateParameter),
}

impl Scalar {
    /// The number, with the settings of `cfg`.
    pub fn value(self, cfg: &AmafConfig) -> f64 {
        match self {
            Scalar::Value(v) => v,
            Scalar::Parameter(p) => p.value(cfg),
        }
    }
}

/// What a multi-target template needs of its basic actions on the object of a target slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SlotRequirement {
    /// Mature on the object.
    Mature,
    /// Tried on the object (at least one trial: the object perceives the property).
    Tried,
}

/// Which basic actions a template combines, and on which objects.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Binding {
    /// A one-target action from an ordered tuple of `length` distinct mature basic actions
    /// (component i = the i-th of them) that are mature on a common object, on pairwise
    /// different properties if `distinct_properties`. Its single target slot 0 is not bound
    /// at creation: the action is trained on every object perceiving its properties. The
    /// error a component has recorded (for s_R) is the largest initial error of its basic
    /// action on any target.
    Sequence {
        /// Number of basic actions (components), at least 1.
        length: usize,
        /// The basic actions control pairwise different properties.
        distinct_properties: bool,
    },
    /// A multi-target action on an ordered list of distinct objects, one per slot: its
    /// single component 0 is the set P of every basic action (in id order) that meets the
    /// requirement of every slot on that slot's object, if P has at least `min_basics`
    /// actions. Every such object list is a target list of the action, trained and matured
    /// on its own. The error a basic action has recorded on a slot (for s_R) is its largest
    /// initial error on that slot's object.
    SharedSet {
        /// Requirements per target slot (the action has one target per slot).
        slots: Vec<SlotRequirement>,
        /// Smallest size of P.
        min_basics: usize,
    },
}

impl Binding {
    /// Number of components a step can refer to.
    pub fn components(&self) -> usize {
        match self {
            Binding::Sequence { length, .. } => *length,
            Binding::SharedSet { .. } => 1,
        }
    }

    /// Number of targets of the resulting action.
    pub fn targets(&self) -> usize {
        match self {
            Binding::Sequence { .. } => 1,
            Binding::SharedSet { slots, .. } => slots.len(),
        }
    }
}

/// The id of a template's action: `prefix`, the ids of its basic actions (components in
/// order, a set's actions in id order) joined by `separator`, then `suffix`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct IdPattern {
    /// Text before the basic ids.
    pub prefix: String,
    /// Text between two basic ids.
    pub separator: String,
    /// Text after the basic ids.
    pub suffix: String,
}

impl IdPattern {
    /// The id of the action made of the basic actions `ids`.
    pub fn id<'a>(&self, ids: impl IntoIterator<Item = &'a str>) -> String {
        let ids: Vec<&str> = ids.into_iter().collect();
        format!(
            "{}{}{}",
            self.prefix,
            ids.join(&self.separator),
            self.suffix
        )
    }
}

/// References of a step: every basic action of component `component`, on target slot
/// `slot`, at weight `weight` (`angular_weight` for an angular property, if given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceTemplate {
    /// Component index (see [`Binding`]).
    pub component: usize,
    /// Target slot (the reference's target index).
    pub slot: usize,
    /// Weight w.
    pub weight: Scalar,
    /// Weight of the references on angular properties (`AmafConfig::is_angular`);
    /// `None`: `weight`.
    pub angular_weight: Option<Scalar>,
    /// A relation of `slot` to the target of another slot ([`SlotRelation`]); `None`:
    /// the references are on every property of `slot` itself.
    #[serde(default)]
    pub relation: Option<SlotRelation>,
}

/// A relation of a template's references or weighted actions to another target slot: the
/// [`Relation`] of their definitions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlotRelation {
    /// [`Relation::Difference`] to the target of slot `other`, on the component's angular
    /// properties only: each the bearing of the slot's object from `other`'s.
    Difference {
        /// The other slot.
        other: usize,
    },
    /// [`Relation::Beyond`]: the point `offset` m beyond the slot's object on the line
    /// from the object of slot `other`, on the component's properties of the polar pair
    /// (`perception.polar`) only.
    Beyond {
        /// The other slot.
        other: usize,
        /// Offset of the point, m.
        offset: Scalar,
    },
}

impl SlotRelation {
    /// The other slot.
    pub fn other(&self) -> usize {
        match self {
            SlotRelation::Difference { other } | SlotRelation::Beyond { other, .. } => *other,
        }
    }

    /// Whether a basic action on `property` takes part in the relation.
    fn takes(&self, property: &str, cfg: &AmafConfig) -> bool {
        match self {
            SlotRelation::Difference { .. } => cfg.is_angular(property),
            SlotRelation::Beyond { .. } => cfg
                .perception
                .polar
                .as_ref()
                .is_some_and(|pp| pp.contains(property)),
        }
    }

    /// The relation of a definition.
    fn relation(&self, cfg: &AmafConfig) -> Relation {
        match self {
            SlotRelation::Difference { other } => Relation::Difference { other: *other },
            SlotRelation::Beyond { other, offset } => Relation::Beyond {
                other: *other,
                offset_m: offset.value(cfg),
            },
        }
    }
}

/// A keep-out of a step ([`KeepOut`]): the distance of `perception.polar` to the object
/// of `slot` stays at or above `min` m on the way.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeepOutTemplate {
    /// Target slot.
    pub slot: usize,
    /// The least distance, m.
    pub min: Scalar,
}

/// Weighted actions of a step: every basic action of component `component` on target
/// slot `slot`, with coefficient function `coefficient` (Eq. 25).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightedTemplate {
    /// Component index (see [`Binding`]).
    pub component: usize,
    /// Target slot (the action's target index).
    pub slot: usize,
    /// Coefficient function cf_a.
    pub coefficient: CoefficientFn,
    /// A relation to another slot, as in [`ReferenceTemplate::relation`].
    #[serde(default)]
    pub relation: Option<SlotRelation>,
}

/// A step of a template. With T the sum of the success thresholds of its references'
/// properties and E the sum of the errors their basic actions recorded on the references'
/// targets (see [`Binding`]): t_R = T (x `threshold_factor` if given) and
/// s_R = max(E, [`PRECONDITION_MIN_FACTOR`] T) (with a `threshold_factor`, also at least
/// t_R (1 + [`PRECONDITION_MARGIN`])).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepTemplate {
    /// l_R.
    pub references: Vec<ReferenceTemplate>,
    /// t_R as a multiple of T; `None`: t_R = T.
    pub threshold_factor: Option<Scalar>,
    /// l_A.
    pub actions: Vec<WeightedTemplate>,
    /// A keep-out on the way; `None`: none.
    #[serde(default)]
    pub keep_out: Option<KeepOutTemplate>,
}

/// A declared complex action (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComplexTemplate {
    /// Name of the template (unique in a [`TemplateSet`]).
    pub name: String,
    /// Which basic actions it combines, on which objects.
    pub binding: Binding,
    /// Id of the resulting action.
    pub id: IdPattern,
    /// Steps, executed in order (IV-E.2).
    pub steps: Vec<StepTemplate>,
}

/// A basic action bound to a component of a template.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundBasic {
    /// Id of the basic action.
    pub id: String,
    /// Its control.
    pub control: Control,
    /// Its property.
    pub property: String,
    /// The error it recorded per target slot (see [`Binding`]), for s_R.
    pub errors: Vec<f64>,
}

/// One way a template applies: the basic actions of each component and, for a
/// multi-target template, the target list.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    /// Basic actions per component.
    pub components: Vec<Vec<BoundBasic>>,
    /// The objects of the target slots; `None` for a one-target [`Binding::Sequence`].
    pub targets: Option<Vec<String>>,
}

/// Every ordered tuple of `k` indices below `n` that `ok` (the tuple so far, the next
/// index) accepts element by element, the first element varying slowest.
fn ordered_tuples(n: usize, k: usize, ok: &dyn Fn(&[usize], usize) -> bool) -> Vec<Vec<usize>> {
    fn extend(
        n: usize,
        k: usize,
        ok: &dyn Fn(&[usize], usize) -> bool,
        cur: &mut Vec<usize>,
        out: &mut Vec<Vec<usize>>,
    ) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in 0..n {
            if ok(cur, i) {
                cur.push(i);
                extend(n, k, ok, cur, out);
                cur.pop();
            }
        }
    }
    let mut out = Vec::new();
    extend(n, k, ok, &mut Vec::with_capacity(k), &mut out);
    out
}

impl ComplexTemplate {
    /// "A then B" (one target, two steps, Fig. 8, 9): for ordered pairs (A, B) of mature
    /// basic actions on different properties that are mature on a common object,
    /// `A_then_B`: step 1 references A, controls A and fades B in as A progresses
    /// (linear coefficient); step 2 references B, controls B and keeps A at half weight.
    pub fn then() -> Self {
        let (a, b) = (0, 1);
        Self {
            name: "then".into(),
            binding: Binding::Sequence {
                length: 2,
                distinct_properties: true,
            },
            id: IdPattern {
                prefix: String::new(),
                separator: "_then_".into(),
                suffix: String::new(),
            },
            steps: vec![
                StepTemplate {
                    references: vec![reference(a, 0)],
                    threshold_factor: None,
                    actions: vec![
                        weighted(a, 0, CoefficientFn::constant(1.0)),
                        weighted(
                            b,
                            0,
                            CoefficientFn {
                                shape: Shape::Linear,
                                scale: 1.0,
                                start: 0.0,
                            },
                        ),
                    ],
                    keep_out: None,
                },
                StepTemplate {
                    references: vec![reference(b, 0)],
                    threshold_factor: None,
                    actions: vec![
                        weighted(b, 0, CoefficientFn::constant(1.0)),
                        weighted(a, 0, CoefficientFn::constant(0.5)),
                    ],
                    keep_out: None,
                },
            ],
        }
    }

    /// "Carry" (IV-E.2: "the complex action can control the value of the properties of
    /// different objects at the same time"): for an object X on which a set P of at least
    /// two basic actions is mature and another object Y on which every action of P was
    /// tried, `carry[P]` on (X, Y): step 1 reaches X (references and actions P on X);
    /// step 2 brings X along to Y (references P on Y, actions P on Y and P on X at full
    /// weight: X is kept where step 1 put it while Y's errors decrease). The ACTION MANAGER
    /// does not know which pair is useful: every (X, Y) is a target list to train.
    pub fn carry() -> Self {
        Self {
            name: "carry".into(),
            binding: Binding::SharedSet {
                slots: vec![SlotRequirement::Mature, SlotRequirement::Tried],
                min_basics: 2,
            },
            id: bracketed("carry"),
            steps: vec![reach_set(0), carry_set(0, 1)],
        }
    }

    /// "Approach and carry" (IV-E.2, three targets): the carry of X to Y preceded by reaching a
    /// third object Z on which P is mature too: `approach_carry[P]` on (Z, X, Y): 1. references and
    /// actions P on Z ("reach Z"; t_R x `complex_steps.approach_threshold_factor`: an approach
    /// point needs only to be reached, not faced exactly); 2. references and actions P on X ("reach
    /// X"; t_R x `complex_steps.reach_threshold_factor`, angular references at
    /// `complex_steps.reach_angle_weight`); 3. references P on Y, actions P on Y and P on X ("go to
    /// Y keeping X where step 2 put it"). A carry alone cannot get to the far side of X first; Z is
    /// the perceived point to approach it from. Each (Z, X, Y) is a target list to train.
    pub fn approach_carry() -> Self {
        let parameter = |p| Some(Scalar::Parameter(p));
        let approach = StepTemplate {
            threshold_factor: parameter(TemplateParameter::ApproachThresholdFactor),
            ..reach_set(0)
        };
        let mut reach = StepTemplate {
            threshold_factor: parameter(TemplateParameter::ReachThresholdFactor),
            ..reach_set(1)
        };
        for r in &mut reach.references {
            r.angular_weight = parameter(TemplateParameter::ReachAngleWeight);
        }
        Self {
            name: "approach_carry".into(),
            binding: Binding::SharedSet {
                slots: vec![
                    SlotRequirement::Mature,
                    SlotRequirement::Mature,
                    SlotRequirement::Tried,
                ],
                min_basics: 2,
            },
            id: bracketed("approach_carry"),
            steps: vec![approach, reach, carry_set(1, 2)],
        }
    }

    /// "Align, reach and carry" (IV-E.2, with references that relate two targets): for two
    /// objects X, Y on which a set P of at least two basic actions is mature,
    /// `align_carry[P]` on (X, Y): step 1 brings X and Y into the same direction (the
    /// relation "angle of X minus angle of Y", for P's angular properties: the robot
    /// stands on the line through Y and X, X nearer; the set on X fades in as it
    /// progresses. Its s_R sums the errors the basic actions recorded on the properties
    /// themselves, which are larger than the relation's usual error, so V_pl, and with it
    /// the set on X, starts high), step 2 reaches X keeping them aligned, step 3 carries
    /// X to Y as [`ComplexTemplate::carry`] does. No object of a task is named: which pair
    /// works is what training finds out.
    pub fn align_carry() -> Self {
        let fade_in = CoefficientFn {
            shape: Shape::Linear,
            scale: 0.5,
            start: 0.0,
        };
        Self {
            name: "align_carry".into(),
            binding: Binding::SharedSet {
                slots: vec![SlotRequirement::Mature, SlotRequirement::Mature],
                min_basics: 2,
            },
            id: bracketed("align_carry"),
            steps: vec![
                StepTemplate {
                    references: vec![aligned(0, 1)],
                    threshold_factor: None,
                    actions: vec![
                        weighted_aligned(0, 1, CoefficientFn::constant(1.0)),
                        weighted(0, 0, fade_in),
                    ],
                    keep_out: None,
                },
                StepTemplate {
                    actions: vec![
                        weighted(0, 0, CoefficientFn::constant(1.0)),
                        weighted_aligned(0, 1, CoefficientFn::constant(1.0)),
                    ],
                    ..reach_set(0)
                },
                carry_set(0, 1),
            ],
        }
    }

    /// "Aim, reach and carry" (IV-E.2, with a reference on a point that two targets
    /// define): for two objects X, Y on which a set P of at least two basic actions is
    /// mature, `aim_carry[P]` on (X, Y): step 1 reaches the aiming point, the point at the
    /// reach distance beyond X on the line from Y ([`SlotRelation::Beyond`], for P's
    /// properties of the polar pair `perception.polar`), keeping out of X's reach on the
    /// way (a [`KeepOutTemplate`] at the reach distance, so that the way there does not
    /// push X); step 2 reaches X; step 3 carries X to Y as [`ComplexTemplate::carry`] does.
    /// The reach distance is [`TemplateParameter::ReachDistance`], where step 2's "reach X"
    /// ends: step 1 ends where step 2 can start in line with Y. No object of a task is
    /// named: which pair works is what training finds out.
    pub fn aim_carry() -> Self {
        let reach = Scalar::Parameter(TemplateParameter::ReachDistance);
        let beyond = Some(SlotRelation::Beyond {
            other: 1,
            offset: reach,
        });
        Self {
            name: "aim_carry".into(),
            binding: Binding::SharedSet {
                slots: vec![SlotRequirement::Mature, SlotRequirement::Mature],
                min_basics: 2,
            },
            id: bracketed("aim_carry"),
            steps: vec![
                StepTemplate {
                    references: vec![ReferenceTemplate {
                        relation: beyond,
                        ..reference(0, 0)
                    }],
                    threshold_factor: None,
                    actions: vec![WeightedTemplate {
                        relation: beyond,
                        ..weighted(0, 0, CoefficientFn::constant(1.0))
                    }],
                    keep_out: Some(KeepOutTemplate {
                        slot: 0,
                        min: reach,
                    }),
                },
                reach_set(0),
                carry_set(0, 1),
            ],
        }
    }

    /// Checks that the template can be instantiated: at least one step, each with a
    /// reference and a weighted action, components and slots in range, finite
    /// non-negative constants.
    pub fn check(&self) -> Result<(), TemplateError> {
        let bad = |why: String| {
            Err(TemplateError::Invalid {
                name: self.name.clone(),
                why,
            })
        };
        if self.name.is_empty() {
            return bad("empty name".into());
        }
        match &self.binding {
            Binding::Sequence { length: 0, .. } => return bad("a sequence of length 0".into()),
            Binding::SharedSet { slots, .. } if slots.is_empty() => {
                return bad("no target slots".into())
            }
            Binding::SharedSet { min_basics: 0, .. } => return bad("min_basics 0".into()),
            _ => {}
        }
        if self.steps.is_empty() {
            return bad("no steps".into());
        }
        let (components, slots) = (self.binding.components(), self.binding.targets());
        let constant_ok = |s: &Scalar| match s {
            Scalar::Value(v) => v.is_finite() && *v >= 0.0,
            Scalar::Parameter(_) => true,
        };
        for (i, s) in self.steps.iter().enumerate() {
            if s.references.is_empty() || s.actions.is_empty() {
                return bad(format!("step {i} needs a reference and a weighted action"));
            }
            let terms = s
                .references
                .iter()
                .map(|r| (r.component, r.slot, r.relation.map(|x| x.other())))
                .chain(
                    s.actions
                        .iter()
                        .map(|a| (a.component, a.slot, a.relation.map(|x| x.other()))),
                );
            if let Some(k) = &s.keep_out {
                if k.slot >= slots {
                    return bad(format!(
                        "step {i} keeps out of target slot {} of {slots}",
                        k.slot
                    ));
                }
            }
            for (c, t, rel) in terms {
                if let Some(r) = rel {
                    if r >= slots || r == t {
                        return bad(format!(
                            "step {i} relates slot {t} to slot {r} of {slots} (another slot needed)"
                        ));
                    }
                }
                if c >= components {
                    return bad(format!("step {i} uses component {c} of {components}"));
                }
                if t >= slots {
                    return bad(format!("step {i} uses target slot {t} of {slots}"));
                }
            }
            let mut scalars = s
                .references
                .iter()
                .flat_map(|r| std::iter::once(&r.weight).chain(r.angular_weight.as_ref()))
                .chain(s.threshold_factor.as_ref())
                .chain(s.keep_out.as_ref().map(|k| &k.min))
                .chain(
                    s.references
                        .iter()
                        .filter_map(|r| r.relation.as_ref())
                        .chain(s.actions.iter().filter_map(|a| a.relation.as_ref()))
                        .filter_map(|x| match x {
                            SlotRelation::Beyond { offset, .. } => Some(offset),
                            SlotRelation::Difference { .. } => None,
                        }),
                );
            if !scalars.all(constant_ok) {
                return bad(format!("step {i} has a negative or non-finite constant"));
            }
        }
        Ok(())
    }

    /// Every way the template applies to `actions` (the ACTION MANAGER's knowledge units;
    /// only the basic ones are read), in a fixed order: the tuples of basic actions or of
    /// objects in id order, the first element varying slowest.
    pub fn bind(&self, actions: &BTreeMap<String, ManagedAction>) -> Vec<Instance> {
        let basics: Vec<(&ManagedAction, Control, &String)> = actions
            .values()
            .filter_map(|a| match &a.def {
                ActionDef::Basic { control, property } => Some((a, *control, property)),
                ActionDef::Complex { .. } => None,
            })
            .collect();
        match &self.binding {
            Binding::Sequence {
                length,
                distinct_properties,
            } => {
                let mature: Vec<_> = basics
                    .iter()
                    .filter(|(a, _, _)| a.mature)
                    .map(|(a, c, p)| {
                        let error = a
                            .stats
                            .values()
                            .map(|s| s.max_initial_error)
                            .fold(0.0, f64::max);
                        let bound = BoundBasic {
                            id: a.id.clone(),
                            control: *c,
                            property: (*p).clone(),
                            errors: vec![error],
                        };
                        (bound, a.mature_targets())
                    })
                    .collect();
                let ok = |cur: &[usize], i: usize| {
                    cur.iter().all(|&j| {
                        let (a, b) = (&mature[j].0, &mature[i].0);
                        a.id != b.id && !(*distinct_properties && a.property == b.property)
                    })
                };
                ordered_tuples(mature.len(), *length, &ok)
                    .into_iter()
                    // a common mature object
                    .filter(|tuple| match tuple.split_first() {
                        Some((&first, rest)) => mature[first]
                            .1
                            .iter()
                            .any(|t| rest.iter().all(|&j| mature[j].1.contains(t))),
                        None => false,
                    })
                    .map(|tuple| Instance {
                        components: tuple.iter().map(|&j| vec![mature[j].0.clone()]).collect(),
                        targets: None,
                    })
                    .collect()
            }
            Binding::SharedSet { slots, min_basics } => {
                let objects: Vec<&String> = basics
                    .iter()
                    .flat_map(|(a, _, _)| a.stats.keys())
                    .collect::<BTreeSet<_>>()
                    .into_iter()
                    .collect();
                let distinct = |cur: &[usize], i: usize| !cur.contains(&i);
                let mut out = Vec::new();
                for tuple in ordered_tuples(objects.len(), slots.len(), &distinct) {
                    let set: Vec<BoundBasic> = basics
                        .iter()
                        .filter_map(|(a, c, p)| {
                            let errors = tuple
                                .iter()
                                .zip(slots)
                                .map(|(&o, need)| {
                                    let st = a.stats.get(objects[o])?;
                                    (*need == SlotRequirement::Tried || st.mature)
                                        .then_some(st.max_initial_error)
                                })
                                .collect::<Option<Vec<f64>>>()?;
                            Some(BoundBasic {
                                id: a.id.clone(),
                                control: *c,
                                property: (*p).clone(),
                                errors,
                            })
                        })
                        .collect();
                    if set.len() >= *min_basics {
                        out.push(Instance {
                            components: vec![set],
                            targets: Some(tuple.iter().map(|&o| objects[o].clone()).collect()),
                        });
                    }
                }
                out
            }
        }
    }

    /// The id of the action of `inst`.
    pub fn action_id(&self, inst: &Instance) -> String {
        self.id
            .id(inst.components.iter().flatten().map(|b| b.id.as_str()))
    }

    /// The definition of the action of `inst` (from [`Self::bind`]), with the settings
    /// of `cfg`: thresholds as in [`StepTemplate`], coefficient functions Eq. (25).
    pub fn instantiate(&self, inst: &Instance, cfg: &AmafConfig) -> ActionDef {
        let basics = |c: usize| inst.components.get(c).into_iter().flatten();
        let steps = self
            .steps
            .iter()
            .map(|s| {
                // (reference, its basic action's recorded error on its target)
                let refs: Vec<(RefDef, f64)> = s
                    .references
                    .iter()
                    .flat_map(|r| {
                        basics(r.component)
                            .filter(move |b| r.relation.is_none_or(|x| x.takes(&b.property, cfg)))
                            .map(move |b| {
                                let weight = match r.angular_weight {
                                    Some(w) if cfg.is_angular(&b.property) => w,
                                    _ => r.weight,
                                };
                                let def = RefDef {
                                    control: b.control,
                                    property: b.property.clone(),
                                    target_index: r.slot,
                                    weight: weight.value(cfg),
                                    relation: r.relation.map(|x| x.relation(cfg)),
                                };
                                (def, b.errors.get(r.slot).copied().unwrap_or(0.0))
                            })
                    })
                    .collect();
                let t_sum: f64 = refs
                    .iter()
                    .map(|(r, _)| cfg.success_threshold(&r.property))
                    .sum();
                let e_sum: f64 = refs.iter().map(|(_, e)| *e).sum();
                let s_r = e_sum.max(PRECONDITION_MIN_FACTOR * t_sum);
                let (success_threshold, precondition_threshold) = match s.threshold_factor {
                    None => (t_sum, s_r),
                    Some(f) => {
                        let t_r = t_sum * f.value(cfg);
                        (t_r, s_r.max(t_r * (1.0 + PRECONDITION_MARGIN)))
                    }
                };
                let actions = s
                    .actions
                    .iter()
                    .flat_map(|w| {
                        basics(w.component)
                            .filter(move |b| w.relation.is_none_or(|x| x.takes(&b.property, cfg)))
                            .map(move |b| WeightedDef {
                                control: b.control,
                                property: b.property.clone(),
                                target_index: w.slot,
                                coefficient: w.coefficient,
                                relation: w.relation.map(|x| x.relation(cfg)),
                            })
                    })
                    .collect();
                let keep_out = s.keep_out.as_ref().and_then(|k| {
                    Some(KeepOut {
                        target_index: k.slot,
                        property: cfg.perception.polar.as_ref()?.distance.clone(),
                        min: k.min.value(cfg),
                    })
                });
                StepDef {
                    references: refs.into_iter().map(|(r, _)| r).collect(),
                    success_threshold,
                    precondition_threshold,
                    actions,
                    keep_out,
                }
            })
            .collect();
        ActionDef::Complex {
            targets: self.binding.targets(),
            steps,
        }
    }
}

/// A reference on every basic action of `component` on `slot`, weight 1.
fn reference(component: usize, slot: usize) -> ReferenceTemplate {
    ReferenceTemplate {
        component,
        slot,
        weight: Scalar::Value(1.0),
        angular_weight: None,
        relation: None,
    }
}

/// Weighted actions of every basic action of `component` on `slot`.
fn weighted(component: usize, slot: usize, coefficient: CoefficientFn) -> WeightedTemplate {
    WeightedTemplate {
        component,
        slot,
        coefficient,
        relation: None,
    }
}

/// "Line the object of `slot` up with the object of `other`": the bearing of `other`
/// from `slot`'s object (every angular basic action of component 0, as a relation).
fn aligned(slot: usize, other: usize) -> ReferenceTemplate {
    ReferenceTemplate {
        relation: Some(SlotRelation::Difference { other }),
        ..reference(0, slot)
    }
}

/// Weighted actions on the bearing of `other` from `slot`'s object ([`aligned`]).
fn weighted_aligned(slot: usize, other: usize, coefficient: CoefficientFn) -> WeightedTemplate {
    WeightedTemplate {
        relation: Some(SlotRelation::Difference { other }),
        ..weighted(0, slot, coefficient)
    }
}

/// "Reach the object of `slot`": references and actions the set (component 0) on it.
fn reach_set(slot: usize) -> StepTemplate {
    StepTemplate {
        references: vec![reference(0, slot)],
        threshold_factor: None,
        actions: vec![weighted(0, slot, CoefficientFn::constant(1.0))],
        keep_out: None,
    }
}

/// "Carry the object of `from` to the object of `to`": references the set (component 0)
/// on `to`, actions the set on `to` and on `from`, at full weight.
fn carry_set(from: usize, to: usize) -> StepTemplate {
    StepTemplate {
        references: vec![reference(0, to)],
        threshold_factor: None,
        actions: vec![
            weighted(0, to, CoefficientFn::constant(1.0)),
            weighted(0, from, CoefficientFn::constant(1.0)),
        ],
        keep_out: None,
    }
}

/// `name[<basic id>+<basic id>...]`.
fn bracketed(name: &str) -> IdPattern {
    IdPattern {
        prefix: format!("{name}["),
        separator: "+".into(),
        suffix: "]".into(),
    }
}

/// A standard complex-action template, by its name (`curriculum.complex_templates`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StandardTemplate {
    /// [`ComplexTemplate::then`].
    Then,
    /// [`ComplexTemplate::carry`].
    Carry,
    /// [`ComplexTemplate::approach_carry`].
    ApproachCarry,
    /// [`ComplexTemplate::align_carry`].
    AlignCarry,
    /// [`ComplexTemplate::aim_carry`].
    AimCarry,
}

impl StandardTemplate {
    /// Every standard template, in the order of [`TemplateSet::standard`].
    pub const ALL: [StandardTemplate; 5] = [
        StandardTemplate::Then,
        StandardTemplate::Carry,
        StandardTemplate::ApproachCarry,
        StandardTemplate::AlignCarry,
        StandardTemplate::AimCarry,
    ];

    /// The template.
    pub fn template(self) -> ComplexTemplate {
        match self {
            StandardTemplate::Then => ComplexTemplate::then(),
            StandardTemplate::Carry => ComplexTemplate::carry(),
            StandardTemplate::ApproachCarry => ComplexTemplate::approach_carry(),
            StandardTemplate::AlignCarry => ComplexTemplate::align_carry(),
            StandardTemplate::AimCarry => ComplexTemplate::aim_carry(),
        }
    }
}

/// The templates the ACTION MANAGER instantiates, in order; names are unique and every
/// template passes [`ComplexTemplate::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct TemplateSet {
    templates: Vec<ComplexTemplate>,
}

impl TemplateSet {
    /// The set `templates`, checked.
    pub fn new(templates: Vec<ComplexTemplate>) -> Result<Self, TemplateError> {
        let mut set = Self {
            templates: Vec::new(),
        };
        for t in templates {
            set.push(t)?;
        }
        Ok(set)
    }

    /// This implementation's templates: [`ComplexTemplate::then`],
    /// [`ComplexTemplate::carry`], [`ComplexTemplate::approach_carry`],
    /// [`ComplexTemplate::align_carry`].
    pub fn standard() -> Self {
        Self::of(&StandardTemplate::ALL)
    }

    /// The standard templates `names`, in that order (a repeated name once, at its first
    /// place): the set `curriculum.complex_templates` configures.
    pub fn of(names: &[StandardTemplate]) -> Self {
        let mut templates: Vec<ComplexTemplate> = Vec::with_capacity(names.len());
        for n in names {
            let t = n.template();
            if !templates.iter().any(|u| u.name == t.name) {
                templates.push(t);
            }
        }
        Self { templates }
    }

    /// Adds `template` after the others, if it passes [`ComplexTemplate::check`] and its
    /// name is new.
    pub fn push(&mut self, template: ComplexTemplate) -> Result<(), TemplateError> {
        template.check()?;
        if self.templates.iter().any(|t| t.name == template.name) {
            return Err(TemplateError::Duplicate(template.name));
        }
        self.templates.push(template);
        Ok(())
    }

    /// The templates, in order.
    pub fn templates(&self) -> &[ComplexTemplate] {
        &self.templates
    }
}

impl Default for TemplateSet {
    /// [`TemplateSet::standard`].
    fn default() -> Self {
        Self::standard()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::manager::TargetStats;

    /// Success thresholds 0.25 (angle) and 0.5 (distance), exact in binary; `angle`
    /// angular.
    fn cfg() -> AmafConfig {
        let mut c = AmafConfig::default();
        c.basic_actions.success_threshold =
            [("angle".to_string(), 0.25), ("distance".to_string(), 0.5)].into();
        c.perception.angular_properties = vec!["angle".into()];
        c
    }

    /// The basic action <control, property> with (object, largest initial error, mature)
    /// per target; mature if it is mature on one.
    fn basic(
        control: Control,
        property: &str,
        on: &[(&str, f64, bool)],
    ) -> (String, ManagedAction) {
        let id = ActionDef::basic_id(&control, property);
        let stats: BTreeMap<String, TargetStats> = on
            .iter()
            .map(|(o, e, m)| {
                let st = TargetStats {
                    trials: 1,
                    max_initial_error: *e,
                    mature: *m,
                    ..Default::default()
                };
                (o.to_string(), st)
            })
            .collect();
        let a = ManagedAction {
            id: id.clone(),
            def: ActionDef::Basic {
                control,
                property: property.into(),
            },
            mature: stats.values().any(|s| s.mature),
            stats,
            score: 0.0,
        };
        (id, a)
    }

    fn r(c: Control, p: &str, t: usize, w: f64) -> RefDef {
        RefDef {
            control: c,
            property: p.into(),
            target_index: t,
            weight: w,
            relation: None,
        }
    }

    fn w(c: Control, p: &str, t: usize, cf: CoefficientFn) -> WeightedDef {
        WeightedDef {
            control: c,
            property: p.into(),
            target_index: t,
            coefficient: cf,
            relation: None,
        }
    }

    fn one() -> CoefficientFn {
        CoefficientFn::constant(1.0)
    }

    const D: Control = Control::Decrease;

    /// (A, B) on objects "a", "b", "c": A and B different properties mature on "a"; an
    /// `increase_angle` mature on "a" (same property as `decrease_angle`); a basic mature
    /// only on "c" (no common mature object).
    fn sequence_catalog() -> BTreeMap<String, ManagedAction> {
        [
            basic(D, "angle", &[("a", 3.0, true), ("b", 5.0, false)]),
            basic(D, "distance", &[("a", 0.25, true)]),
            basic(D, "speed", &[("c", 1.0, true)]),
            basic(Control::Increase, "angle", &[("a", 2.0, true)]),
            basic(D, "height", &[("a", 9.0, false)]),
        ]
        .into_iter()
        .collect()
    }

    #[test]
    fn then_binds_pairs_with_a_common_mature_object() {
        let t = ComplexTemplate::then();
        let ids: Vec<String> = t
            .bind(&sequence_catalog())
            .iter()
            .map(|i| t.action_id(i))
            .collect();
        assert_eq!(
            ids,
            [
                "decrease_angle_then_decrease_distance",
                "decrease_distance_then_decrease_angle",
                "decrease_distance_then_increase_angle",
                "increase_angle_then_decrease_distance",
            ]
        );
    }

    #[test]
    fn then_instantiates_the_expected_definition() {
        let (t, cfg) = (ComplexTemplate::then(), cfg());
        let inst = t.bind(&sequence_catalog()).remove(0);
        assert_eq!(inst.targets, None, "one target, not bound");
        let linear = CoefficientFn {
            shape: Shape::Linear,
            scale: 1.0,
            start: 0.0,
        };
        let expected = ActionDef::Complex {
            targets: 1,
            steps: vec![
                StepDef {
                    references: vec![r(D, "angle", 0, 1.0)],
                    success_threshold: 0.25,
                    // the largest initial error of A on any object (5 on b)
                    precondition_threshold: 5.0,
                    actions: vec![w(D, "angle", 0, one()), w(D, "distance", 0, linear)],
                    keep_out: None,
                },
                StepDef {
                    references: vec![r(D, "distance", 0, 1.0)],
                    success_threshold: 0.5,
                    // B's error 0.25 is below 2 t_R
                    precondition_threshold: 1.0,
                    actions: vec![
                        w(D, "distance", 0, one()),
                        w(D, "angle", 0, CoefficientFn::constant(0.5)),
                    ],
                    keep_out: None,
                },
            ],
        };
        assert_eq!(t.instantiate(&inst, &cfg), expected);
    }

    /// Objects x, y, z: angle and distance mature on x and z, tried on y; `speed` mature
    /// on x only.
    fn set_catalog() -> BTreeMap<String, ManagedAction> {
        [
            basic(
                D,
                "angle",
                &[("x", 0.5, true), ("y", 1.0, false), ("z", 2.0, true)],
            ),
            basic(
                D,
                "distance",
                &[("x", 0.5, true), ("y", 0.5, false), ("z", 4.0, true)],
            ),
            basic(D, "speed", &[("x", 7.0, true)]),
        ]
        .into_iter()
        .collect()
    }

    fn targets(t: &ComplexTemplate, actions: &BTreeMap<String, ManagedAction>) -> Vec<String> {
        t.bind(actions)
            .iter()
            .map(|i| i.targets.clone().unwrap_or_default().join(","))
            .collect()
    }

    #[test]
    fn carry_binds_and_instantiates_the_expected_definition() {
        let (t, cfg) = (ComplexTemplate::carry(), cfg());
        let actions = set_catalog();
        // P = {angle, distance}: mature on the first object, tried on the second
        assert_eq!(targets(&t, &actions), ["x,y", "x,z", "z,x", "z,y"]);
        let inst = t.bind(&actions).remove(0);
        assert_eq!(
            t.action_id(&inst),
            "carry[decrease_angle+decrease_distance]"
        );
        let p = |slot: usize| vec![r(D, "angle", slot, 1.0), r(D, "distance", slot, 1.0)];
        let a = |slot: usize| vec![w(D, "angle", slot, one()), w(D, "distance", slot, one())];
        let expected = ActionDef::Complex {
            targets: 2,
            steps: vec![
                StepDef {
                    references: p(0),
                    success_threshold: 0.75,
                    // errors on x: 0.5 + 0.5 < 2 t_R
                    precondition_threshold: 1.5,
                    actions: a(0),
                    keep_out: None,
                },
                StepDef {
                    references: p(1),
                    success_threshold: 0.75,
                    // errors on y: 1 + 0.5
                    precondition_threshold: 1.5,
                    actions: [a(1), a(0)].concat(),
                    keep_out: None,
                },
            ],
        };
        assert_eq!(t.instantiate(&inst, &cfg), expected);
        let on_z = t.bind(&actions).remove(1);
        let ActionDef::Complex { steps, .. } = t.instantiate(&on_z, &cfg) else {
            panic!("not complex");
        };
        assert_eq!(steps[1].precondition_threshold, 6.0, "errors on z: 2 + 4");
    }

    #[test]
    fn approach_carry_reads_its_settings() {
        let t = ComplexTemplate::approach_carry();
        let actions = set_catalog();
        assert_eq!(targets(&t, &actions), ["x,z,y", "z,x,y"]);
        let cfg = {
            let mut c = cfg();
            c.complex_steps.approach_threshold_factor = 3.0;
            c.complex_steps.reach_threshold_factor = 2.0;
            c.complex_steps.reach_angle_weight = 0.25;
            c
        };
        let inst = t.bind(&actions).remove(0);
        assert_eq!(
            t.action_id(&inst),
            "approach_carry[decrease_angle+decrease_distance]"
        );
        let a = |slot: usize| vec![w(D, "angle", slot, one()), w(D, "distance", slot, one())];
        let expected = ActionDef::Complex {
            targets: 3,
            steps: vec![
                StepDef {
                    references: vec![r(D, "angle", 0, 1.0), r(D, "distance", 0, 1.0)],
                    success_threshold: 2.25,
                    // above the errors on x (1) and 2 T (1.5): kept above t_R
                    precondition_threshold: 2.25 * (1.0 + PRECONDITION_MARGIN),
                    actions: a(0),
                    keep_out: None,
                },
                StepDef {
                    references: vec![r(D, "angle", 1, 0.25), r(D, "distance", 1, 1.0)],
                    success_threshold: 1.5,
                    // errors on z: 2 + 4
                    precondition_threshold: 6.0,
                    actions: a(1),
                    keep_out: None,
                },
                StepDef {
                    references: vec![r(D, "angle", 2, 1.0), r(D, "distance", 2, 1.0)],
                    success_threshold: 0.75,
                    precondition_threshold: 1.5,
                    actions: [a(2), a(1)].concat(),
                    keep_out: None,
                },
            ],
        };
        let def = t.instantiate(&inst, &cfg);
        assert_eq!(def, expected);
        assert!(def.check("approach_carry").is_ok());
    }

    #[test]
    fn aim_carry_goes_to_the_point_beyond_x_keeping_out_of_its_reach() {
        let t = ComplexTemplate::aim_carry();
        assert!(t.check().is_ok());
        let actions = set_catalog();
        let inst = t.bind(&actions).remove(0);
        assert_eq!(
            t.action_id(&inst),
            "aim_carry[decrease_angle+decrease_distance]"
        );
        let def = t.instantiate(&inst, &cfg());
        let ActionDef::Complex { targets, steps } = &def else {
            panic!("complex")
        };
        assert_eq!((*targets, steps.len()), (2, 3));
        // step 1: angle and distance of the point 0.5 m (the reach distance) beyond
        // target 0 on the line from target 1, out of target 0's reach on the way
        let beyond = Some(Relation::Beyond {
            other: 1,
            offset_m: 0.5,
        });
        assert_eq!(
            steps[0]
                .references
                .iter()
                .map(|r| (r.property.as_str(), r.relation))
                .collect::<Vec<_>>(),
            vec![("angle", beyond), ("distance", beyond)]
        );
        assert_eq!(
            steps[0]
                .actions
                .iter()
                .map(|a| (a.property.as_str(), a.relation))
                .collect::<Vec<_>>(),
            vec![("angle", beyond), ("distance", beyond)]
        );
        assert_eq!(steps[0].success_threshold, 0.75);
        assert_eq!(
            steps[0].keep_out,
            Some(KeepOut {
                target_index: 0,
                property: "distance".into(),
                min: 0.5,
            })
        );
        // step 2 reaches X, step 3 carries it; neither relates nor keeps out
        for s in &steps[1..] {
            assert!(s.references.iter().all(|r| r.relation.is_none()));
            assert!(s.actions.iter().all(|a| a.relation.is_none()));
            assert!(s.keep_out.is_none());
        }
        assert!(def.check("aim_carry").is_ok());
        // without a polar pair the relation has nothing to relate: the ACTION MANAGER
        // gets a definition it refuses
        let mut no_polar = cfg();
        no_polar.perception.polar = None;
        assert!(t.instantiate(&inst, &no_polar).check("aim_carry").is_err());
    }

    #[test]
    fn align_carry_relates_the_two_targets() {
        let t = ComplexTemplate::align_carry();
        let actions = set_catalog();
        let inst = t.bind(&actions).remove(0);
        assert_eq!(
            t.action_id(&inst),
            "align_carry[decrease_angle+decrease_distance]"
        );
        let def = t.instantiate(&inst, &cfg());
        let ActionDef::Complex { targets, steps } = &def else {
            panic!("complex")
        };
        assert_eq!(*targets, 2);
        assert_eq!(steps.len(), 3);
        // step 1: the bearing of target 1 from target 0, angular properties only
        let rel = RefDef {
            relation: Some(Relation::Difference { other: 1 }),
            ..r(D, "angle", 0, 1.0)
        };
        assert_eq!(steps[0].references, vec![rel]);
        assert_eq!(steps[0].success_threshold, 0.25);
        assert_eq!(
            steps[0].actions[0].relation,
            Some(Relation::Difference { other: 1 })
        );
        assert_eq!(steps[0].actions[0].property, "angle");
        assert!(steps[0].actions[1..].iter().all(|a| a.relation.is_none()));
        // step 2 keeps the relation among its actions; step 3 is the carry
        assert!(steps[1].references.iter().all(|r| r.relation.is_none()));
        assert!(steps[1]
            .actions
            .iter()
            .any(|a| a.relation.is_some_and(|x| x.other() == 1)));
        assert!(steps[2].uses().iter().all(|(_, _, t)| *t < 2));
        assert!(def.check("align_carry").is_ok());
        assert_eq!(steps[0].uses().len(), 6);
    }

    /// A longer sequence, declared as data: three basic actions on pairwise different
    /// properties, mature on a common object.
    #[test]
    fn a_declared_sequence_of_three() {
        let t = ComplexTemplate {
            name: "three".into(),
            binding: Binding::Sequence {
                length: 3,
                distinct_properties: true,
            },
            id: IdPattern {
                prefix: "seq(".into(),
                separator: ",".into(),
                suffix: ")".into(),
            },
            steps: (0..3)
                .map(|c| StepTemplate {
                    references: vec![reference(c, 0)],
                    threshold_factor: None,
                    actions: vec![weighted(c, 0, one())],
                    keep_out: None,
                })
                .collect(),
        };
        assert!(t.check().is_ok());
        let mut actions = sequence_catalog();
        let (id, speed) = basic(D, "speed", &[("a", 1.0, true)]);
        actions.insert(id, speed);
        let ids: Vec<String> = t.bind(&actions).iter().map(|i| t.action_id(i)).collect();
        // {angle (decrease or increase), distance, speed} in every order: 2 x 3! lists
        assert_eq!(ids.len(), 12);
        assert_eq!(
            ids[0],
            "seq(decrease_angle,decrease_distance,decrease_speed)"
        );
        assert!(!ids.iter().any(|i| i.contains("height")), "not mature");
        let ActionDef::Complex { targets, steps } = t.instantiate(&t.bind(&actions)[0], &cfg())
        else {
            panic!("not complex");
        };
        assert_eq!((targets, steps.len()), (1, 3));
        assert_eq!(steps[2].references, [r(D, "speed", 0, 1.0)]);
    }

    #[test]
    fn declarations_are_checked() {
        for t in TemplateSet::standard().templates() {
            assert_eq!(t.check(), Ok(()), "{}", t.name);
        }
        let bad_component = ComplexTemplate {
            name: "bad".into(),
            steps: vec![StepTemplate {
                references: vec![reference(1, 0)],
                threshold_factor: None,
                actions: vec![weighted(0, 0, one())],
                keep_out: None,
            }],
            ..ComplexTemplate::carry()
        };
        assert!(bad_component.check().is_err(), "a set has one component");
        let mut bad_slot = ComplexTemplate::carry();
        bad_slot.steps[1].actions[0].slot = 2;
        assert!(bad_slot.check().is_err());
        let mut negative = ComplexTemplate::then();
        negative.steps[0].threshold_factor = Some(Scalar::Value(-1.0));
        assert!(negative.check().is_err());
        let mut no_steps = ComplexTemplate::then();
        no_steps.steps.clear();
        assert!(no_steps.check().is_err());
        let mut set = TemplateSet::standard();
        assert_eq!(
            set.push(ComplexTemplate::carry()),
            Err(TemplateError::Duplicate("carry".into()))
        );
        assert!(set.push(bad_slot).is_err());
        assert_eq!(set.templates().len(), 5);
        assert!(TemplateSet::new(vec![]).is_ok_and(|s| s.templates().is_empty()));
    }

    /// `curriculum.complex_templates` names the standard templates by their own names; a
    /// set of some of them keeps the order given, each once.
    #[test]
    fn standard_templates_by_name() {
        for n in StandardTemplate::ALL {
            assert_eq!(
                serde_json::to_string(&n).unwrap(),
                format!("\"{}\"", n.template().name)
            );
        }
        assert_eq!(
            TemplateSet::of(&StandardTemplate::ALL),
            TemplateSet::standard()
        );
        let names = |s: &TemplateSet| -> Vec<String> {
            s.templates().iter().map(|t| t.name.clone()).collect()
        };
        use StandardTemplate::*;
        let some = TemplateSet::of(&[AlignCarry, Then, AlignCarry]);
        assert_eq!(names(&some), ["align_carry", "then"]);
        assert!(TemplateSet::of(&[]).templates().is_empty());
    }

    /// Templates are plain data: they survive a JSON round trip.
    #[test]
    fn templates_are_data() {
        for t in TemplateSet::standard().templates() {
            let json = serde_json::to_string(t).expect("serialises");
            let back: ComplexTemplate = serde_json::from_str(&json).expect("parses");
            assert_eq!(&back, t);
        }
    }
}
