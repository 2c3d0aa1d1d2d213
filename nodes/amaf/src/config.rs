//! AMAF configuration (paper IV-G): degrees of freedom, controls, modelling algorithms,
//! and the learning parameters this implementation adds.
//!
//! The configuration is typed and nested by concern; it is read from the node's ROS 2
//! parameters (`eslas_amaf: ros__parameters:` in `config/ctf.yaml`) by the project's one
//! loader, [`eslas_runtime::config`]: a nested struct field is a dotted name
//! (`search.horizon_ticks`), an enum is its snake_case name, an `Option` is off with the
//! string `off` or when none of its parameters is set, a `BTreeMap` is the names under its
//! prefix (`basic_actions.success_threshold.distance`). [`AmafConfig::from_parameters`]
//! reads and checks it; a bad value is a [`ConfigError`] naming the parameter, its file
//! and line, and what is allowed.

use std::collections::BTreeMap;

use crate::control::Control;
use crate::template::StandardTemplate;
use eslas_runtime::config::{self as loader, ConfigError, Violation};
use eslas_runtime::Parameters;
use serde::{Deserialize, Serialize};

/// Which skill set AMAF serves (paper V: "learning" vs "manual").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SkillSource {
    /// Skills learned by AMAF from scratch.
    #[default]
    Learned,
    /// A handcrafted skill set the task supplies (the paper's "manual" condition):
    /// `AmafCore::with_skill_set`; `AmafCore::new` refuses it.
    #[serde(alias = "manual")]
    Handcrafted,
}

/// A modelling algorithm for prediction and behaviour models (IV-G).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Algorithm {
    /// Regularised radial basis interpolation (Gaussian kernels plus a linear tail).
    #[serde(alias = "rbf")]
    RadialBasis,
    /// Polynomial approximation by least squares.
    #[serde(alias = "poly")]
    Polynomial,
}

impl Algorithm {
    /// Parameter name of the algorithm.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::RadialBasis => "radial_basis",
            Algorithm::Polynomial => "polynomial",
        }
    }
}

/// The kind of a control f_c (IV-E.1) as configured; [`BasicActions::controls`] gives the
/// [`Control`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlKind {
    /// [`Control::Decrease`].
    Decrease,
    /// [`Control::Increase`].
    Increase,
    /// [`Control::ChangeBy`] with [`BasicActions::change_by_delta`].
    #[serde(alias = "change")]
    ChangeBy,
}

/// What the perception offers AMAF (IV-B): which objects and properties it models.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PerceptionConfig {
    /// Only these objects are used (empty = all perceived).
    pub objects: Vec<String>,
    /// Only these properties get basic actions and prediction models (empty = all).
    pub properties: Vec<String>,
    /// Objects whose properties (e.g. the robot's own speed and turn rate) are added as
    /// inputs to the models of every other object's properties (a third subset P).
    pub context_objects: Vec<String>,
    /// Properties whose values are angles, in rad: differences are wrapped to (-pi, pi].
    pub angular_properties: Vec<String>,
    /// The two properties that place a perceived object in the robot's frame (polar
    /// coordinates), for relations that need a position (`Relation::Beyond`); `off`:
    /// none (templates with such relations make no actions).
    pub polar: Option<PolarPair>,
}

/// The polar coordinates of a perceived object in the robot's frame: at distance d (m)
/// in direction a (rad), its position is d (cos a, sin a).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolarPair {
    /// The angle property a, rad (one of `angular_properties`).
    pub angle: String,
    /// The distance property d, m (not an angular property).
    pub distance: String,
}

impl PolarPair {
    /// (angle, distance) property names.
    pub fn names(&self) -> (&str, &str) {
        (&self.angle, &self.distance)
    }

    /// Whether `property` is one of the pair.
    pub fn contains(&self, property: &str) -> bool {
        self.angle == property || self.distance == property
    }
}

impl Default for PerceptionConfig {
    fn default() -> Self {
        Self {
            objects: Vec::new(),
            properties: Vec::new(),
            context_objects: Vec::new(),
            angular_properties: vec!["angle".to_string()],
            polar: Some(PolarPair {
                angle: "angle".to_string(),
                distance: "distance".to_string(),
            }),
        }
    }
}

/// How basic actions are created (IV-E.1): their controls and success thresholds t_R.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BasicActions {
    /// Controls used to create basic actions (IV-E.1, IV-G); at least one.
    pub controls: Vec<ControlKind>,
    /// The delta of the `change_by` control, in the unit of the property it acts on.
    pub change_by_delta: f64,
    /// Success threshold t_R of the basic actions on a property, by property name, in the
    /// property's unit; each > 0.
    pub success_threshold: BTreeMap<String, f64>,
    /// t_R of a property not in `success_threshold`, in its unit; > 0.
    pub default_success_threshold: f64,
}

impl Default for BasicActions {
    fn default() -> Self {
        Self {
            controls: vec![ControlKind::Decrease],
            change_by_delta: 1.0,
            success_threshold: BTreeMap::from([
                ("angle".to_string(), 0.1),
                ("distance".to_string(), 0.6),
            ]),
            default_success_threshold: 0.1,
        }
    }
}

impl BasicActions {
    /// The configured controls f_c, `change_by` with its delta.
    pub fn controls(&self) -> Vec<Control> {
        self.controls
            .iter()
            .map(|k| match k {
                ControlKind::Decrease => Control::Decrease,
                ControlKind::Increase => Control::Increase,
                ControlKind::ChangeBy => Control::ChangeBy(self.change_by_delta),
            })
            .collect()
    }
}

/// The prediction and behaviour models (IV-F, IV-G): algorithms and fitting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ModelsConfig {
    /// Modelling algorithms (IV-G); the best is chosen by prediction quality. At least one.
    pub algorithms: Vec<Algorithm>,
    /// Transitions kept in the CENTRAL LOG for model fitting; >= 10.
    pub transition_window: usize,
    /// At most this many samples per model fit (evenly subsampled); >= 10.
    pub max_fit_samples: usize,
    /// Samples needed before a model is fitted; >= 10.
    pub min_fit_samples: usize,
    /// Share of the most recent samples held out to score models; in [0, 1].
    pub holdout_fraction: f64,
    /// Trimmed refit: samples with a residual over this many robust standard deviations
    /// (1.4826 x median absolute residual) of the first fit are left out of a second fit;
    /// > 0, `off` = a single fit.
    pub trim_mad: Option<f64>,
    /// Radial basis: number of centres; >= 1.
    pub rbf_centers: usize,
    /// Radial basis: kernel widths in standardised input units, one model variant per
    /// width (the scoring picks the best); at least one, each > 0.
    pub rbf_widths: Vec<f64>,
    /// Ridge regularisation of the least-squares fits (dimensionless); > 0.
    pub ridge: f64,
    /// Polynomial degree; 1 to 5.
    pub poly_degree: usize,
}

impl Default for ModelsConfig {
    fn default() -> Self {
        Self {
            algorithms: vec![Algorithm::RadialBasis, Algorithm::Polynomial],
            transition_window: 4000,
            max_fit_samples: 2000,
            min_fit_samples: 200,
            holdout_fraction: 0.2,
            trim_mad: None,
            rbf_centers: 64,
            rbf_widths: vec![1.0, 3.0],
            ridge: 1e-6,
            poly_degree: 3,
        }
    }
}

/// Holding a search's output (`search.decision_hold`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DecisionHold {
    /// Ticks the ERROR MINIMIZER holds the output of a search before the next search,
    /// while the running step stays the same and the output is not ineffective (its
    /// rollouts assume the output held over the horizon); >= 1.
    pub ticks: u64,
    /// AMAF's age, in ticks, from which outputs are held; `off` = from the start.
    pub from_age_ticks: Option<u64>,
}

impl Default for DecisionHold {
    fn default() -> Self {
        Self {
            ticks: 1,
            from_age_ticks: None,
        }
    }
}

/// The ERROR MINIMIZER's lookahead (`search.lookahead`): when no output held over
/// `search.horizon_ticks` is predicted to decrease the step error (a local minimum of the
/// greedy search: the target behind an obstacle, a pose that needs going round), it
/// searches plans of two outputs in sequence over a longer horizon, and follows the best
/// plan until the error falls below its value when the lookahead began.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Lookahead {
    /// Horizon of a plan, ticks; > `search.horizon_ticks`.
    pub horizon_ticks: usize,
    /// Lockstep budget of one lookahead search at the default deadline, in model
    /// evaluations (free-running: the decision's deadline); >= 1.
    pub budget_evals: u64,
    /// Relative decrease of the step error a prediction must show to count as progress
    /// (0.02 = 2 %); in [0, 1).
    pub min_gain: f64,
}

impl Default for Lookahead {
    fn default() -> Self {
        Self {
            horizon_ticks: 80,
            budget_evals: 20_000,
            min_gain: 0.02,
        }
    }
}

/// The ineffective-output detector (`search.ineffective_output`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IneffectiveOutput {
    /// Ticks an output must be held without its predicted effect before the ERROR
    /// MINIMIZER treats it as ineffective for the running action; >= 1.
    pub window_ticks: u64,
    /// Radius around an ineffective output in which outputs are predicted to change
    /// nothing, in output units (effort %, of [-100, 100]); >= 0.
    pub radius_pct: f64,
}

impl Default for IneffectiveOutput {
    fn default() -> Self {
        Self {
            window_ticks: 10,
            radius_pct: 30.0,
        }
    }
}

/// The ERROR MINIMIZER's search (IV-D).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SearchConfig {
    /// Prediction horizon, ticks (the output is held over the horizon); >= 1.
    pub horizon_ticks: usize,
    /// Lockstep budget per decision at the default deadline, in model evaluations; >= 1.
    pub budget_evals: u64,
    /// Default deadline per decision, s (IV-D); > 0.
    pub default_deadline_s: f64,
    /// Relative penalty on switching the output away from the previous one
    /// (dimensionless, 0 = none); >= 0.
    pub switch_penalty: f64,
    /// Holding a search's output for some ticks; `off` = a search every tick.
    pub decision_hold: Option<DecisionHold>,
    /// Avoiding outputs held without their predicted effect; `off` = never.
    pub ineffective_output: Option<IneffectiveOutput>,
    /// Looking further ahead at a local minimum of the greedy search; `off` = never.
    pub lookahead: Option<Lookahead>,
    /// Cost of a step's keep-out (`KeepOut`): this weight x the depth below its minimum
    /// (in the kept property's unit), summed over a rollout's predicted ticks and divided
    /// by its horizon, is added to the step error. Step errors are of the order of their
    /// success thresholds, so a large weight makes the keep-out a constraint; 0 = keep-outs
    /// off. >= 0.
    pub keep_out_weight: f64,
}

impl Default for SearchConfig {
    fn default() -> Self {
        Self {
            horizon_ticks: 10,
            budget_evals: 800,
            default_deadline_s: 0.001,
            switch_penalty: 0.05,
            decision_hold: None,
            ineffective_output: None,
            lookahead: None,
            keep_out_weight: 1000.0,
        }
    }
}

/// Random exploration (IV-H).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Exploration {
    /// Ticks of pure random exploration before learned actions are trained; >= 0.
    pub duration_ticks: u64,
    /// Ticks a random exploration output is held so its effect is observable; >= 1.
    pub hold_ticks: u64,
    /// Probability per trial decision of an exploration burst during training; in [0, 1].
    pub burst_probability: f64,
}

impl Default for Exploration {
    fn default() -> Self {
        Self {
            duration_ticks: 1200,
            hold_ticks: 10,
            burst_probability: 0.1,
        }
    }
}

/// When the learning modules run (IV-H), inline and deterministic.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LearnSchedule {
    /// The ACTION MANAGER runs every this many ticks, the model fits (PREDICTION and
    /// BEHAVIOR MODEL MANAGERs) on the schedule of [`AmafConfig::learn_interval_at`], a
    /// multiple of it; >= 1.
    pub interval_ticks: u64,
    /// The interval of the model fits doubles every this many ticks of AMAF's age (each
    /// refit over the sliding window changes the models less as experience grows); >= 1,
    /// `off` = a fixed interval.
    pub doubling_ticks: Option<u64>,
    /// ... up to this many ticks (never below `interval_ticks`); >= 1, `off` = no cap
    /// besides the doubling.
    pub max_interval_ticks: Option<u64>,
    /// Every this many model fits is a full one (every input subset and algorithm
    /// refitted, the rankings rebuilt); the fits in between refit only each property's
    /// best-ranked model, the one the ERROR MINIMIZER uses (1 = every fit is full;
    /// `PredictionModelManager::learn_with`); >= 1.
    pub full_fit_every: u64,
}

impl Default for LearnSchedule {
    fn default() -> Self {
        Self {
            interval_ticks: 100,
            doubling_ticks: None,
            max_interval_ticks: None,
            full_fit_every: 1,
        }
    }
}

/// One trial, an action execution (IV-E.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Trials {
    /// A trial fails after this many ticks; >= 1.
    pub max_ticks: u64,
    /// A trial fails when its error has not improved by `failure_min_improvement` within
    /// this many ticks; >= 1.
    pub failure_window_ticks: u64,
    /// Relative improvement of the best error that counts as progress (dimensionless); in
    /// [0, 1].
    pub failure_min_improvement: f64,
}

impl Default for Trials {
    fn default() -> Self {
        Self {
            max_ticks: 400,
            failure_window_ticks: 100,
            failure_min_improvement: 0.02,
        }
    }
}

/// When an action on a target list is mature (IV-E.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Maturity {
    /// Trials considered (the most recent); >= 1.
    pub window_trials: usize,
    /// Trials needed before maturity; >= 1.
    pub min_trials: usize,
    /// Success rate over the window needed for maturity; in [0, 1].
    pub success_rate: f64,
    /// Withdrawal (the ACTION MANAGER's score falls, paper IV-F): a mature (action,
    /// target list) whose success rate over a full window of `window_trials` trials falls
    /// below this loses its maturity (it leaves the SkillCatalog and is trained again);
    /// in [0, `success_rate`), the gap is the hysteresis (maturity comes back only at
    /// `success_rate`); `off` = maturity is never withdrawn.
    pub withdraw_below: Option<f64>,
}

impl Default for Maturity {
    fn default() -> Self {
        Self {
            window_trials: 10,
            min_trials: 6,
            success_rate: 0.8,
            withdraw_below: Some(0.5),
        }
    }
}

/// Retiring an (action, target list) that keeps failing (`curriculum.retirement`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Retirement {
    /// Consecutive failed trials after which an (action, target list) is retired: its
    /// training interest is scaled by `interest_factor` once per this many failures in a
    /// row, until it succeeds again (`ActionManager::interest`). For a complex action only
    /// failures with all its component basic actions mature count. >= 1.
    pub after_failures: u64,
    /// Training interest factor of a retired (action, target list) (1 = no effect); in
    /// [0, 1].
    pub interest_factor: f64,
}

impl Default for Retirement {
    fn default() -> Self {
        Self {
            after_failures: 4,
            interest_factor: 0.1,
        }
    }
}

/// What the ACTION MANAGER trains next (IV-H, `ActionManager::interest`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Curriculum {
    /// The complex-action templates the ACTION MANAGER creates complex actions from
    /// (IV-E.2), in this order (`crate::template::StandardTemplate`: `then`, `carry`,
    /// `approach_carry`, `align_carry`, `aim_carry`); `[]` = no complex actions. Read when the core
    /// starts and when it restores a knowledge file (templates are not persisted).
    pub complex_templates: Vec<StandardTemplate>,
    /// Training interest factor of a complex action while one of its component basic
    /// actions is not mature on its target (1 = no curriculum); in [0, 1].
    pub complex_prerequisite_factor: f64,
    /// Training interest of an untried (action, target list) of a complex action (an
    /// untried basic one has 2); > 0.
    pub untried_complex_interest: f64,
    /// Breadth-first order of complex target lists: a complex (action, target list) tried
    /// but never successful ranks at `untried_complex_interest / (1 + trials)`, below the
    /// untried ones, instead of the unreliable score.
    pub complex_breadth_first: bool,
    /// The success rate that ranks the unreliable (not mature) target lists among
    /// themselves.
    pub unreliable_rank_rate: RankRate,
    /// Retiring target lists that keep failing; `off` = never retire.
    pub retirement: Option<Retirement>,
}

/// The success rate of a target list that ranks it among the unreliable ones
/// (`ActionManager::interest`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RankRate {
    /// The rate over its last `maturity.window_trials` trials (the one maturity reads).
    Recent,
    /// The larger of that and the rate over all its trials: a list that succeeded keeps
    /// its rank above lists that never did after its successes leave the window.
    RecentOrLifetime,
}

impl Default for Curriculum {
    fn default() -> Self {
        Self {
            complex_templates: StandardTemplate::ALL.to_vec(),
            complex_prerequisite_factor: 0.2,
            untried_complex_interest: 2.0,
            complex_breadth_first: false,
            unreliable_rank_rate: RankRate::Recent,
            retirement: Some(Retirement::default()),
        }
    }
}

/// What a carry step does after losing what it carries ([`CarryLost::then`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AfterCarryLost {
    /// Go back to the step before, the one that reaches the carried target.
    #[default]
    StepBack,
    /// Restart the action from its first step (an approach carry goes back to its
    /// approach).
    Restart,
    /// End the action in FAILURE at once: a training trial gives its time to the next
    /// list, a command hands the choice back to the strategy layer.
    Fail,
}

/// A carry step ("carry X to Y" after "reach X") that lost the carried target X
/// (`RunningAction::update`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarryLost {
    /// X counts as lost when its reference error exceeds this multiple of the success
    /// threshold of the step that reached it (dimensionless); >= 1.
    pub factor: f64,
    /// What the action does then.
    pub then: AfterCarryLost,
}

impl Default for CarryLost {
    fn default() -> Self {
        Self {
            factor: 2.0,
            then: AfterCarryLost::StepBack,
        }
    }
}

/// The world took the carried target away at the end of a carry
/// (`complex_steps.carry_consumed`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CarryConsumed {
    /// A carry step that is an action's last step ends in SUCCESS when the carried target
    /// (the one the step before reached) jumps: its `property` changes by more than this
    /// between two updates, faster than the robot can move (without the rule a carry whose
    /// success consumes the carried target can never succeed, since that moves what it
    /// keeps). In the unit
    /// of `property` (m for `distance`); > 0.
    pub jump: f64,
    /// The property of the carried target that is watched.
    pub property: String,
}

impl Default for CarryConsumed {
    fn default() -> Self {
        Self {
            jump: 0.3,
            property: "distance".to_string(),
        }
    }
}

/// How the steps of complex actions run (IV-E.2, `RunningAction::update`), and commanded
/// ones resume.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ComplexSteps {
    /// Success threshold of an `approach_carry`'s first step (reach the approach point)
    /// as a multiple of the sum of its properties' thresholds (1 = the same threshold as
    /// its other steps). Read when the action is created. > 0.
    pub approach_threshold_factor: f64,
    /// Success threshold of an `approach_carry`'s second step ("reach X", the step before
    /// the carry) as a multiple of the sum of its properties' thresholds (1 = the same
    /// threshold as its other steps). Read when the action is created. > 0.
    pub reach_threshold_factor: f64,
    /// Weight of the angular references (`perception.angular_properties`) in an
    /// `approach_carry`'s second step ("reach X"; 1 = the weight of its other
    /// references). Below 1 the step ends on the position more than on the heading: at a
    /// point the robot nearly stands on, its angle to it is ill-conditioned. Read when the
    /// action is created. In [0, 1].
    pub reach_angle_weight: f64,
    /// What a carry step does when it lost what it carries; `off` = it keeps carrying.
    pub carried_target_lost: Option<CarryLost>,
    /// A last carry step succeeds when the world takes the carried target away; `off` =
    /// never.
    pub carry_consumed: Option<CarryConsumed>,
    /// A commanded complex action replaced by another command before it finished, and
    /// commanded again (same id, same targets) within this many ticks, resumes at the
    /// step it had reached instead of starting over at step 1 (`AmafCore`'s command
    /// handling; training trials always start at step 1); `off` = always start over.
    pub resume_window_ticks: Option<u64>,
}

impl Default for ComplexSteps {
    fn default() -> Self {
        Self {
            approach_threshold_factor: 1.0,
            reach_threshold_factor: 1.0,
            reach_angle_weight: 1.0,
            carried_target_lost: None,
            carry_consumed: None,
            resume_window_ticks: None,
        }
    }
}

/// Behaviour models (IV-F): when the search is skipped for a learned output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BehaviorModels {
    /// A behaviour model is trusted (search skipped) when its score reaches this; in
    /// [0, 1].
    pub trust_score: f64,
    /// A trusted behaviour model is still validated by a full search every this many
    /// decisions; >= 1.
    pub validate_every_decisions: u64,
    /// A behaviour output counts as good when it achieves at least (1 - this) of the best
    /// predicted error decrease found by the search (dimensionless); > 0.
    pub tolerance: f64,
}

impl Default for BehaviorModels {
    fn default() -> Self {
        Self {
            trust_score: 0.9,
            validate_every_decisions: 10,
            tolerance: 0.2,
        }
    }
}

/// Saving and restoring AMAF's knowledge (`persist`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Persistence {
    /// The knowledge file (restored at start, saved on shutdown); `off` = none.
    pub path: Option<String>,
    /// Also save every this many ticks; >= 1, `off` = only on shutdown.
    pub interval_ticks: Option<u64>,
}

/// Everything AMAF can be configured with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AmafConfig {
    /// Seed of the ChaCha8 random stream.
    pub seed: u64,
    /// Degrees of freedom n: length of every MotorEffort (IV-C, IV-G); 1 to 16.
    pub dof: usize,
    /// Lockstep mode: the ERROR MINIMIZER budget is counted in model evaluations.
    pub lockstep: bool,
    /// Learned or handcrafted skills.
    pub skills: SkillSource,
    /// Which objects and properties are modelled.
    pub perception: PerceptionConfig,
    /// Controls and success thresholds of the basic actions.
    pub basic_actions: BasicActions,
    /// Prediction and behaviour model fitting.
    pub models: ModelsConfig,
    /// The ERROR MINIMIZER's search.
    pub search: SearchConfig,
    /// Random exploration.
    pub exploration: Exploration,
    /// When the learning modules run.
    pub learning: LearnSchedule,
    /// Trial length and failure.
    pub trials: Trials,
    /// Maturity of an action on a target list.
    pub maturity: Maturity,
    /// What is trained next.
    pub curriculum: Curriculum,
    /// How complex actions' steps run.
    pub complex_steps: ComplexSteps,
    /// Behaviour models.
    pub behavior_models: BehaviorModels,
    /// Knowledge file.
    pub persistence: Persistence,
}

impl Default for AmafConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            dof: 2,
            lockstep: true,
            skills: SkillSource::Learned,
            perception: PerceptionConfig::default(),
            basic_actions: BasicActions::default(),
            models: ModelsConfig::default(),
            search: SearchConfig::default(),
            exploration: Exploration::default(),
            learning: LearnSchedule::default(),
            trials: Trials::default(),
            maturity: Maturity::default(),
            curriculum: Curriculum::default(),
            complex_steps: ComplexSteps::default(),
            behavior_models: BehaviorModels::default(),
            persistence: Persistence::default(),
        }
    }
}

fn finite(name: &str, x: f64, allowed: &str, ok: bool) -> Result<(), Violation> {
    if x.is_finite() && ok {
        Ok(())
    } else {
        Err(Violation::new(name, x, allowed))
    }
}

fn positive(name: &str, x: f64) -> Result<(), Violation> {
    finite(name, x, "a double > 0", x > 0.0)
}

fn non_negative(name: &str, x: f64) -> Result<(), Violation> {
    finite(name, x, "a double >= 0", x >= 0.0)
}

fn unit(name: &str, x: f64) -> Result<(), Violation> {
    finite(name, x, "a double in [0, 1]", (0.0..=1.0).contains(&x))
}

fn at_least<T: Into<u64> + Copy>(name: &str, x: T, min: u64) -> Result<(), Violation> {
    if x.into() >= min {
        Ok(())
    } else {
        Err(Violation::new(
            name,
            x.into(),
            format!("an integer >= {min}"),
        ))
    }
}

fn at_least_usize(name: &str, x: usize, min: usize) -> Result<(), Violation> {
    if x >= min {
        Ok(())
    } else {
        Err(Violation::new(name, x, format!("an integer >= {min}")))
    }
}

fn in_range(name: &str, x: usize, lo: usize, hi: usize) -> Result<(), Violation> {
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(Violation::new(
            name,
            x,
            format!("an integer in {lo}..={hi}"),
        ))
    }
}

fn non_empty<T>(name: &str, v: &[T], what: &str) -> Result<(), Violation> {
    if v.is_empty() {
        Err(Violation::new(name, "an empty list", what))
    } else {
        Ok(())
    }
}

impl AmafConfig {
    /// The defaults overridden by every parameter named like one of the fields (dotted
    /// names for the nested ones), checked ([`AmafConfig::validate`]). Errors name the
    /// parameter, its file and line, and what is allowed; names that are no field stay
    /// unread ([`Parameters::unused`]), which the node reports as warnings.
    pub fn from_parameters(params: &Parameters) -> Result<Self, ConfigError> {
        let cfg: AmafConfig = loader::load_effective(params)?;
        cfg.validate().map_err(|v| loader::locate(params, v))?;
        Ok(cfg)
    }

    /// [`AmafConfig::from_parameters`] of the parameters a ROS 2 parameter file's text
    /// gives the node `/eslas_amaf` (its own section after `/**`); `path` names the file in
    /// errors.
    pub fn from_yaml_str(path: &str, text: &str) -> Result<Self, ConfigError> {
        Self::from_parameters(&Parameters::from_yaml_str(path, text, "/eslas_amaf")?)
    }

    /// Checks the ranges and relations the types do not express: the first value out of
    /// range, named by its parameter (relative to AMAF's parameters).
    pub fn validate(&self) -> Result<(), Violation> {
        in_range("dof", self.dof, 1, 16)?;
        let b = &self.basic_actions;
        non_empty(
            "basic_actions.controls",
            &b.controls,
            "at least one control",
        )?;
        finite(
            "basic_actions.change_by_delta",
            b.change_by_delta,
            "a finite double",
            true,
        )?;
        for (property, t) in &b.success_threshold {
            positive(&format!("basic_actions.success_threshold.{property}"), *t)?;
        }
        positive(
            "basic_actions.default_success_threshold",
            b.default_success_threshold,
        )?;
        let m = &self.models;
        non_empty("models.algorithms", &m.algorithms, "at least one algorithm")?;
        at_least_usize("models.transition_window", m.transition_window, 10)?;
        at_least_usize("models.max_fit_samples", m.max_fit_samples, 10)?;
        at_least_usize("models.min_fit_samples", m.min_fit_samples, 10)?;
        unit("models.holdout_fraction", m.holdout_fraction)?;
        if let Some(t) = m.trim_mad {
            finite("models.trim_mad", t, "a double > 0, or 'off'", t > 0.0)?;
        }
        at_least_usize("models.rbf_centers", m.rbf_centers, 1)?;
        non_empty("models.rbf_widths", &m.rbf_widths, "at least one width")?;
        for w in &m.rbf_widths {
            finite("models.rbf_widths", *w, "widths > 0", *w > 0.0)?;
        }
        positive("models.ridge", m.ridge)?;
        in_range("models.poly_degree", m.poly_degree, 1, 5)?;
        let s = &self.search;
        at_least_usize("search.horizon_ticks", s.horizon_ticks, 1)?;
        at_least("search.budget_evals", s.budget_evals, 1)?;
        positive("search.default_deadline_s", s.default_deadline_s)?;
        non_negative("search.switch_penalty", s.switch_penalty)?;
        non_negative("search.keep_out_weight", s.keep_out_weight)?;
        if let Some(pp) = &self.perception.polar {
            if !self.is_angular(&pp.angle) {
                return Err(Violation::new(
                    "perception.polar.angle",
                    format!("'{}'", pp.angle),
                    "one of perception.angular_properties",
                ));
            }
            if self.is_angular(&pp.distance) {
                return Err(Violation::new(
                    "perception.polar.distance",
                    format!("'{}'", pp.distance),
                    "a property that is not in perception.angular_properties",
                ));
            }
        }
        if let Some(l) = &s.lookahead {
            at_least_usize(
                "search.lookahead.horizon_ticks",
                l.horizon_ticks,
                s.horizon_ticks + 1,
            )?;
            at_least("search.lookahead.budget_evals", l.budget_evals, 1)?;
            finite(
                "search.lookahead.min_gain",
                l.min_gain,
                "a double in [0, 1)",
                (0.0..1.0).contains(&l.min_gain),
            )?;
        }
        if let Some(h) = &s.decision_hold {
            at_least("search.decision_hold.ticks", h.ticks, 1)?;
        }
        if let Some(i) = &s.ineffective_output {
            at_least("search.ineffective_output.window_ticks", i.window_ticks, 1)?;
            non_negative("search.ineffective_output.radius_pct", i.radius_pct)?;
        }
        at_least("exploration.hold_ticks", self.exploration.hold_ticks, 1)?;
        unit(
            "exploration.burst_probability",
            self.exploration.burst_probability,
        )?;
        let l = &self.learning;
        at_least("learning.interval_ticks", l.interval_ticks, 1)?;
        if let Some(d) = l.doubling_ticks {
            at_least("learning.doubling_ticks", d, 1)?;
        }
        if let Some(d) = l.max_interval_ticks {
            at_least("learning.max_interval_ticks", d, 1)?;
        }
        at_least("learning.full_fit_every", l.full_fit_every, 1)?;
        let t = &self.trials;
        at_least("trials.max_ticks", t.max_ticks, 1)?;
        at_least("trials.failure_window_ticks", t.failure_window_ticks, 1)?;
        unit("trials.failure_min_improvement", t.failure_min_improvement)?;
        let mt = &self.maturity;
        at_least_usize("maturity.window_trials", mt.window_trials, 1)?;
        at_least_usize("maturity.min_trials", mt.min_trials, 1)?;
        unit("maturity.success_rate", mt.success_rate)?;
        if let Some(w) = mt.withdraw_below {
            finite(
                "maturity.withdraw_below",
                w,
                "a double in [0, maturity.success_rate) or off",
                w >= 0.0 && w < mt.success_rate,
            )?;
        }
        let c = &self.curriculum;
        if let Some(t) = c
            .complex_templates
            .iter()
            .enumerate()
            .find_map(|(i, t)| c.complex_templates[..i].contains(t).then_some(t))
        {
            return Err(Violation {
                name: "curriculum.complex_templates".into(),
                found: format!("{} twice", t.template().name),
                allowed: "each template at most once".into(),
            });
        }
        unit(
            "curriculum.complex_prerequisite_factor",
            c.complex_prerequisite_factor,
        )?;
        positive(
            "curriculum.untried_complex_interest",
            c.untried_complex_interest,
        )?;
        if let Some(r) = &c.retirement {
            at_least("curriculum.retirement.after_failures", r.after_failures, 1)?;
            unit("curriculum.retirement.interest_factor", r.interest_factor)?;
        }
        let cs = &self.complex_steps;
        positive(
            "complex_steps.approach_threshold_factor",
            cs.approach_threshold_factor,
        )?;
        positive(
            "complex_steps.reach_threshold_factor",
            cs.reach_threshold_factor,
        )?;
        unit("complex_steps.reach_angle_weight", cs.reach_angle_weight)?;
        if let Some(l) = &cs.carried_target_lost {
            finite(
                "complex_steps.carried_target_lost.factor",
                l.factor,
                "a double >= 1",
                l.factor >= 1.0,
            )?;
        }
        if let Some(j) = &cs.carry_consumed {
            positive("complex_steps.carry_consumed.jump", j.jump)?;
            if j.property.is_empty() {
                return Err(Violation::new(
                    "complex_steps.carry_consumed.property",
                    "an empty string",
                    "a property name",
                ));
            }
        }
        if let Some(w) = cs.resume_window_ticks {
            at_least("complex_steps.resume_window_ticks", w, 1)?;
        }
        let bm = &self.behavior_models;
        unit("behavior_models.trust_score", bm.trust_score)?;
        at_least(
            "behavior_models.validate_every_decisions",
            bm.validate_every_decisions,
            1,
        )?;
        positive("behavior_models.tolerance", bm.tolerance)?;
        if self.persistence.path.as_deref() == Some("") {
            return Err(Violation::new(
                "persistence.path",
                "an empty string",
                "a file path, or 'off'",
            ));
        }
        if let Some(i) = self.persistence.interval_ticks {
            at_least("persistence.interval_ticks", i, 1)?;
        }
        Ok(())
    }

    /// The success threshold t_R of the basic action on `property`.
    pub fn success_threshold(&self, property: &str) -> f64 {
        self.basic_actions
            .success_threshold
            .get(property)
            .copied()
            .unwrap_or(self.basic_actions.default_success_threshold)
    }

    /// The model-fit interval at `age_ticks`: `learning.interval_ticks` doubled once per
    /// `learning.doubling_ticks` of age (if on), capped at `learning.max_interval_ticks`
    /// (if on) and never below `learning.interval_ticks`. The models are fitted at every
    /// age that is a multiple of it.
    pub fn learn_interval_at(&self, age_ticks: u64) -> u64 {
        let l = &self.learning;
        let base = l.interval_ticks.max(1);
        let Some(doubling) = l.doubling_ticks.filter(|d| *d > 0) else {
            return base;
        };
        let doublings = (age_ticks / doubling).min(32) as u32;
        let grown = base.saturating_mul(1u64 << doublings);
        match l.max_interval_ticks {
            None => grown,
            Some(max) => grown.min(max.max(base)),
        }
    }

    /// Whether `property` is an angle (differences wrapped to (-pi, pi]).
    pub fn is_angular(&self, property: &str) -> bool {
        self.perception
            .angular_properties
            .iter()
            .any(|p| p == property)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(body: &str) -> Result<AmafConfig, ConfigError> {
        AmafConfig::from_yaml_str(
            "t.yaml",
            &format!("eslas_amaf:\n  ros__parameters:\n{body}"),
        )
    }

    #[test]
    fn nested_names_enums_options_and_maps_are_read() {
        let c = load(
            "    dof: 3\n    skills: handcrafted\n    basic_actions:\n      controls: [decrease, increase, change_by]\n      change_by_delta: 0.5\n      success_threshold:\n        distance: 1.0\n    search:\n      decision_hold:\n        ticks: 3\n    persistence:\n      path: /tmp/k.json\n",
        )
        .unwrap();
        assert_eq!((c.dof, c.skills), (3, SkillSource::Handcrafted));
        assert_eq!(
            c.basic_actions.controls(),
            [Control::Decrease, Control::Increase, Control::ChangeBy(0.5)]
        );
        assert_eq!(c.success_threshold("distance"), 1.0);
        assert_eq!(
            c.success_threshold("angle"),
            0.1,
            "the map replaces the default one"
        );
        assert_eq!(
            c.search.decision_hold,
            Some(DecisionHold {
                ticks: 3,
                from_age_ticks: None
            })
        );
        assert_eq!(c.persistence.path.as_deref(), Some("/tmp/k.json"));
        assert_eq!(c.curriculum.retirement, Some(Retirement::default()));
        let c = load("    curriculum:\n      retirement: off\n").unwrap();
        assert_eq!(c.curriculum.retirement, None);
    }

    #[test]
    fn every_range_check_names_its_parameter() {
        for (body, name) in [
            ("    dof: 17\n", "'dof'"),
            (
                "    models:\n      poly_degree: 6\n",
                "'models.poly_degree'",
            ),
            ("    models:\n      rbf_widths: []\n", "'models.rbf_widths'"),
            (
                "    search:\n      decision_hold:\n        ticks: 0\n",
                "'search.decision_hold.ticks'",
            ),
            (
                "    search:\n      horizon_ticks: 20\n      lookahead:\n        horizon_ticks: 20\n",
                "'search.lookahead.horizon_ticks'",
            ),
            (
                "    search:\n      lookahead:\n        min_gain: 1.0\n",
                "'search.lookahead.min_gain'",
            ),
            (
                "    learning:\n      doubling_ticks: 0\n",
                "'learning.doubling_ticks'",
            ),
            (
                "    complex_steps:\n      reach_angle_weight: 1.5\n",
                "'complex_steps.reach_angle_weight'",
            ),
            (
                "    complex_steps:\n      resume_window_ticks: 0\n",
                "'complex_steps.resume_window_ticks'",
            ),
            ("    persistence:\n      path: \"\"\n", "'persistence.path'"),
            (
                "    search:\n      keep_out_weight: -1.0\n",
                "'search.keep_out_weight'",
            ),
            (
                "    perception:\n      polar:\n        angle: distance\n        distance: distance\n",
                "'perception.polar.angle'",
            ),
            (
                "    perception:\n      polar:\n        angle: angle\n        distance: angle\n",
                "'perception.polar.distance'",
            ),
        ] {
            let e = load(body).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains("(t.yaml:"), "{body}: {e}");
        }
    }

    #[test]
    fn learn_interval_schedule_doubles_up_to_its_cap() {
        let mut c = AmafConfig::default();
        c.learning.doubling_ticks = Some(4000);
        c.learning.max_interval_ticks = Some(400);
        let at = |c: &AmafConfig, age: u64| c.learn_interval_at(age);
        assert_eq!((at(&c, 0), at(&c, 3999), at(&c, 4000)), (100, 100, 200));
        assert_eq!((at(&c, 8000), at(&c, u64::MAX)), (400, 400));
        assert_eq!(at(&AmafConfig::default(), 1_000_000), 100, "fixed");
        c.learning.max_interval_ticks = None;
        assert_eq!(at(&c, 12_000), 800, "uncapped");
        c.learning.max_interval_ticks = Some(50);
        assert_eq!(at(&c, 12_000), 100, "never below the base");
    }
}
