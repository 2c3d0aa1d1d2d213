//! The `eslas_msgs` interface package, field for field like `msgs/msg/*.msg`.
//! docs/interfaces.md documents every field and topic.

use crate::builtin_interfaces::Time;
use crate::std_types::ros_message;
use serde::{Deserialize, Serialize};

/// `eslas_msgs/msg/PerceptionTuple`: `<object id, property id, value>` (paper IV-B).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PerceptionTuple {
    /// Object id, e.g. `"puck0"`.
    pub object_id: String,
    /// Property id, e.g. `"angle"` (radians) or `"distance"` (metres).
    pub property_id: String,
    /// Value in SI units.
    pub value: f64,
}
ros_message!(
    PerceptionTuple,
    "eslas_msgs",
    "PerceptionTuple",
    include_str!("../msg/PerceptionTuple.msg")
);

impl PerceptionTuple {
    /// A tuple.
    pub fn new(object_id: impl Into<String>, property_id: impl Into<String>, value: f64) -> Self {
        Self {
            object_id: object_id.into(),
            property_id: property_id.into(),
            value,
        }
    }
}

/// `eslas_msgs/msg/Perception`: all tuples perceived at one tick.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Perception {
    /// Time of the observation.
    pub stamp: Time,
    /// Lockstep tick.
    pub tick: u64,
    /// The tuples.
    pub tuples: Vec<PerceptionTuple>,
}
ros_message!(
    Perception,
    "eslas_msgs",
    "Perception",
    include_str!("../msg/Perception.msg"),
    validate: crate::validate::perception
);

impl Perception {
    /// The value of `property` of `object`, if perceived.
    pub fn get(&self, object: &str, property: &str) -> Option<f64> {
        self.tuples
            .iter()
            .find(|t| t.object_id == object && t.property_id == property)
            .map(|t| t.value)
    }
}

/// `eslas_msgs/msg/MotorEffort`: one effort per actuator in [-100, 100] (paper IV-C).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct MotorEffort {
    /// Time of the decision.
    pub stamp: Time,
    /// Tick of the perception answered.
    pub tick: u64,
    /// Efforts, percent of each actuator's maximum.
    pub effort: Vec<f64>,
}
ros_message!(
    MotorEffort,
    "eslas_msgs",
    "MotorEffort",
    include_str!("../msg/MotorEffort.msg"),
    validate: crate::validate::motor_effort
);

/// `eslas_msgs/msg/DriveState`: one drive (Eq. 1, 4).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DriveState {
    /// Drive name.
    pub name: String,
    /// mu >= 0.
    pub mu: f64,
    /// mu_theta.
    pub threshold: f64,
    /// d(mu)/dt, 1/s.
    pub dmu_dt: f64,
    /// Lump-sum reward r of Eq. (4).
    pub reward_lump: f64,
    /// Reward rate rho of Eq. (4), per second.
    pub reward_rate: f64,
}
ros_message!(
    DriveState,
    "eslas_msgs",
    "DriveState",
    include_str!("../msg/DriveState.msg")
);

/// `eslas_msgs/msg/Motivation`: the motivation layer's output for one tick.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Motivation {
    /// Time.
    pub stamp: Time,
    /// Lockstep tick.
    pub tick: u64,
    /// Every drive.
    pub drives: Vec<DriveState>,
    /// Index of the selected drive, -1 if none.
    pub selected: i32,
    /// Name of the selected drive ("" if none).
    pub selected_name: String,
    /// Norm of the motivation vector (Fig. 2).
    pub wellbeing: f64,
}
ros_message!(
    Motivation,
    "eslas_msgs",
    "Motivation",
    include_str!("../msg/Motivation.msg"),
    validate: crate::validate::motivation
);

/// `eslas_msgs/msg/SkillCommand`: the strategy's choice (III-B, IV-D).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SkillCommand {
    /// Time.
    pub stamp: Time,
    /// Tick at which the command was issued.
    pub tick: u64,
    /// Sequence number, from 1.
    pub command_id: u64,
    /// Skill id, or [`SkillCommand::TRAIN`].
    pub skill_id: String,
    /// Target object ids.
    pub targets: Vec<String>,
    /// ERROR MINIMIZER deadline per decision, seconds (0 = node default).
    pub deadline_s: f64,
}
ros_message!(
    SkillCommand,
    "eslas_msgs",
    "SkillCommand",
    include_str!("../msg/SkillCommand.msg"),
    validate: crate::validate::skill_command
);

impl SkillCommand {
    /// The built-in action that lets AMAF train what it chooses.
    pub const TRAIN: &'static str = "train";
}

/// `eslas_msgs/msg/SkillStatus`: the running skill's status, every tick (IV-D).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SkillStatus {
    /// Time.
    pub stamp: Time,
    /// Tick of the perception this status belongs to.
    pub tick: u64,
    /// The command answered (0 = none).
    pub command_id: u64,
    /// Skill running.
    pub skill_id: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// One of the status constants.
    pub status: u8,
    /// Progress level V_pl in [0, 1] (Eq. 24).
    pub progress: f64,
    /// Current error.
    pub error: f64,
    /// Latest SkillCatalog version published.
    pub catalog_version: u32,
}
ros_message!(
    SkillStatus,
    "eslas_msgs",
    "SkillStatus",
    include_str!("../msg/SkillStatus.msg"),
    validate: crate::validate::skill_status
);

impl SkillStatus {
    /// The action was set and has not acted yet.
    pub const STARTING: u8 = 0;
    /// Executing; success condition not yet reached.
    pub const EXECUTION: u8 = 1;
    /// Success condition reached (progress level 1).
    pub const SUCCESS: u8 = 2;
    /// The action cannot be executed.
    pub const FAILURE: u8 = 3;

    /// The name of a status constant (`"STARTING"`...), `None` for an unknown value.
    pub fn status_name(status: u8) -> Option<&'static str> {
        match status {
            Self::STARTING => Some("STARTING"),
            Self::EXECUTION => Some("EXECUTION"),
            Self::SUCCESS => Some("SUCCESS"),
            Self::FAILURE => Some("FAILURE"),
            _ => None,
        }
    }
}

/// `eslas_msgs/msg/Reference`: `<c, p, t, w>` of a complex step (Fig. 9).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// Control id.
    pub control: String,
    /// Property id.
    pub property: String,
    /// Index into the target list.
    pub target_index: u32,
    /// Weight w.
    pub weight: f64,
    /// Index of the other target of a relation between two targets; `-1`: none.
    pub relative_to_index: i32,
    /// The relation ([`Reference::DIFFERENCE`] or [`Reference::BEYOND`]); empty without
    /// one.
    pub relation: String,
    /// Offset of the point of a [`Reference::BEYOND`] relation, m; 0 otherwise.
    pub beyond_m: f64,
}
impl Reference {
    /// `relation`: p of `target_index` minus p of `relative_to_index`.
    pub const DIFFERENCE: &'static str = "difference";
    /// `relation`: p of the point `beyond_m` beyond `target_index` on the line from
    /// `relative_to_index`.
    pub const BEYOND: &'static str = "beyond";
}
impl Default for Reference {
    fn default() -> Self {
        Self {
            control: String::new(),
            property: String::new(),
            target_index: 0,
            weight: 0.0,
            relative_to_index: -1,
            relation: String::new(),
            beyond_m: 0.0,
        }
    }
}
ros_message!(
    Reference,
    "eslas_msgs",
    "Reference",
    include_str!("../msg/Reference.msg")
);

/// `eslas_msgs/msg/WeightedAction`: `<c_a, p_a, t_a, cf_a>` of a complex step (Fig. 9, Eq. 25).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightedAction {
    /// Control id.
    pub control: String,
    /// Property id.
    pub property: String,
    /// Index into the target list.
    pub target_index: u32,
    /// Shape function id f_s.
    pub shape: String,
    /// Scale of the coefficient function.
    pub scale: f64,
    /// Start value of the coefficient function.
    pub start: f64,
    /// Index of the other target of a relation (as in [`Reference`]); `-1`: none.
    pub relative_to_index: i32,
    /// The relation, as in [`Reference::relation`].
    pub relation: String,
    /// Offset of the point of a `beyond` relation, m; 0 otherwise.
    pub beyond_m: f64,
}
impl Default for WeightedAction {
    fn default() -> Self {
        Self {
            control: String::new(),
            property: String::new(),
            target_index: 0,
            shape: String::new(),
            scale: 0.0,
            start: 0.0,
            relative_to_index: -1,
            relation: String::new(),
            beyond_m: 0.0,
        }
    }
}
ros_message!(
    WeightedAction,
    "eslas_msgs",
    "WeightedAction",
    include_str!("../msg/WeightedAction.msg")
);

/// `eslas_msgs/msg/ActionStep`: `<l_R, t_R, s_R, l_A>` (Eq. 24-26), and a keep-out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ActionStep {
    /// l_R.
    pub references: Vec<Reference>,
    /// t_R.
    pub success_threshold: f64,
    /// s_R.
    pub precondition_threshold: f64,
    /// l_A.
    pub actions: Vec<WeightedAction>,
    /// Target index of the keep-out; `-1`: none.
    pub keep_out_index: i32,
    /// The property the keep-out keeps at or above `keep_out_min`.
    pub keep_out_property: String,
    /// The keep-out's least value, in the property's unit.
    pub keep_out_min: f64,
}
impl Default for ActionStep {
    fn default() -> Self {
        Self {
            references: Vec::new(),
            success_threshold: 0.0,
            precondition_threshold: 0.0,
            actions: Vec::new(),
            keep_out_index: -1,
            keep_out_property: String::new(),
            keep_out_min: 0.0,
        }
    }
}
ros_message!(
    ActionStep,
    "eslas_msgs",
    "ActionStep",
    include_str!("../msg/ActionStep.msg")
);

/// `eslas_msgs/msg/SkillDefinition`: one mature skill (IV-D, IV-E).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SkillDefinition {
    /// Skill id.
    pub id: String,
    /// [`SkillDefinition::BASIC`] or [`SkillDefinition::COMPLEX`].
    pub kind: u8,
    /// Control (basic).
    pub control: String,
    /// Property (basic).
    pub property: String,
    /// Number of target objects.
    pub targets: u32,
    /// The objects it was trained on.
    pub default_targets: Vec<String>,
    /// Steps (complex).
    pub steps: Vec<ActionStep>,
    /// ACTION MANAGER score.
    pub score: f64,
}
ros_message!(
    SkillDefinition,
    "eslas_msgs",
    "SkillDefinition",
    include_str!("../msg/SkillDefinition.msg")
);

impl SkillDefinition {
    /// A basic action `<control, property>`.
    pub const BASIC: u8 = 0;
    /// A complex action of ordered steps.
    pub const COMPLEX: u8 = 1;
}

/// `eslas_msgs/msg/SkillCatalog`: every mature skill (transient-local).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SkillCatalog {
    /// Time.
    pub stamp: Time,
    /// Version, increases with every change.
    pub version: u32,
    /// The skills.
    pub skills: Vec<SkillDefinition>,
}
ros_message!(
    SkillCatalog,
    "eslas_msgs",
    "SkillCatalog",
    include_str!("../msg/SkillCatalog.msg"),
    validate: crate::validate::skill_catalog
);

/// `eslas_msgs/msg/StrategyState`: the strategy layer's state, every tick.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StrategyState {
    /// Time.
    pub stamp: Time,
    /// Lockstep tick.
    pub tick: u64,
    /// Drive followed.
    pub drive: String,
    /// Current region (-1 = none).
    pub region: i32,
    /// Number of regions.
    pub regions: u32,
    /// Number of stored interactions.
    pub experience: u32,
    /// V(region) under the followed drive (Eq. 9).
    pub value: f64,
    /// Action chosen.
    pub action: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// Latest command issued.
    pub command_id: u64,
    /// Tick it was issued at.
    pub command_tick: u64,
}
ros_message!(
    StrategyState,
    "eslas_msgs",
    "StrategyState",
    include_str!("../msg/StrategyState.msg"),
    validate: crate::validate::strategy_state
);

/// `eslas_msgs/msg/EpisodeEvent`: the end of one push episode.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeEvent {
    /// Time.
    pub stamp: Time,
    /// Tick at which it happened.
    pub tick: u64,
    /// Episode index from 0.
    pub episode: u32,
    /// One of the outcome constants.
    pub outcome: u8,
    /// Sim seconds since the episode began.
    pub duration_s: f64,
    /// The puck concerned.
    pub object_id: String,
}
ros_message!(
    EpisodeEvent,
    "eslas_msgs",
    "EpisodeEvent",
    include_str!("../msg/EpisodeEvent.msg"),
    validate: crate::validate::episode_event
);

impl EpisodeEvent {
    /// A puck reached the goal.
    pub const DELIVERED: u8 = 0;
    /// The episode timed out.
    pub const TIMEOUT: u8 = 1;
    /// The world was reset.
    pub const RESET: u8 = 2;

    /// The name of an outcome constant (`"DELIVERED"`...), `None` for an unknown value.
    pub fn outcome_name(outcome: u8) -> Option<&'static str> {
        match outcome {
            Self::DELIVERED => Some("DELIVERED"),
            Self::TIMEOUT => Some("TIMEOUT"),
            Self::RESET => Some("RESET"),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_names() {
        assert_eq!(
            SkillStatus::status_name(SkillStatus::FAILURE),
            Some("FAILURE")
        );
        assert_eq!(SkillStatus::status_name(9), None);
        assert_eq!(
            EpisodeEvent::outcome_name(EpisodeEvent::RESET),
            Some("RESET")
        );
        assert_eq!(EpisodeEvent::outcome_name(3), None);
    }

    #[test]
    fn perception_lookup() {
        let p = Perception {
            tuples: vec![
                PerceptionTuple::new("goal", "distance", 2.0),
                PerceptionTuple::new("goal", "angle", -0.5),
            ],
            ..Default::default()
        };
        assert_eq!(p.get("goal", "angle"), Some(-0.5));
        assert_eq!(p.get("puck0", "angle"), None);
    }
}
