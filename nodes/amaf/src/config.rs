//! AMAF configuration (paper IV-G): degrees of freedom, controls, modelling algorithms,
//! and the learning parameters this implementation adds.
//!
//! The configuration is a flat set of ROS 2 parameters (`eslas_amaf: ros__parameters:` in
//! `config/ctf.yaml`). [`AmafConfig::from_yaml_str`] reads that section; [`AmafConfig::set`]
//! applies one parameter (what the node does with `-p name:=value`).

use crate::control::Control;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A configuration error, naming the parameter at fault.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    /// The YAML text could not be parsed.
    #[error("config: YAML parse error: {0}")]
    Yaml(String),
    /// A parameter has the wrong type.
    #[error("config: parameter `{name}` must be {expected}")]
    Type {
        /// Parameter name.
        name: String,
        /// What was expected.
        expected: &'static str,
    },
    /// A parameter is out of its range.
    #[error("config: parameter `{name}` = {value} is out of range ({range})")]
    Range {
        /// Parameter name.
        name: String,
        /// The offending value, as text.
        value: String,
        /// The allowed range.
        range: String,
    },
    /// An unknown control name.
    #[error("config: unknown control `{0}` (known: decrease, increase, change_by)")]
    UnknownControl(String),
    /// An unknown modelling algorithm.
    #[error("config: unknown modelling algorithm `{0}` (known: radial_basis, polynomial)")]
    UnknownAlgorithm(String),
    /// Lists that must have the same length do not.
    #[error("config: `{0}` and `{1}` must have the same length")]
    Length(&'static str, &'static str),
}

/// One parameter value as read from a parameter file or the command line.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamValue {
    /// Boolean.
    Bool(bool),
    /// Integer.
    Int(i64),
    /// Floating point.
    Float(f64),
    /// String.
    Str(String),
    /// List of strings.
    StrList(Vec<String>),
    /// List of numbers.
    FloatList(Vec<f64>),
}

/// Which skill set AMAF serves (paper V: "learning" vs "manual").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SkillSource {
    /// Skills learned by AMAF from scratch.
    Learned,
    /// A handcrafted skill set the task supplies (the paper's "manual" condition):
    /// `AmafCore::with_skill_set`; `AmafCore::new` refuses it.
    Handcrafted,
}

/// A modelling algorithm for prediction and behaviour models (IV-G).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Algorithm {
    /// Regularised radial basis interpolation (Gaussian kernels plus a linear tail).
    RadialBasis,
    /// Polynomial approximation by least squares.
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
    fn parse(s: &str) -> Result<Self, ConfigError> {
        match s {
            "radial_basis" | "rbf" => Ok(Algorithm::RadialBasis),
            "polynomial" | "poly" => Ok(Algorithm::Polynomial),
            _ => Err(ConfigError::UnknownAlgorithm(s.to_string())),
        }
    }
}

/// Everything AMAF can be configured with.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AmafConfig {
    /// Seed of the ChaCha8 random stream.
    pub seed: u64,
    /// Degrees of freedom n: length of every MotorEffort (IV-C, IV-G). CTF: 2.
    pub dof: usize,
    /// Lockstep mode: the ERROR MINIMIZER budget is counted in model evaluations.
    pub lockstep: bool,
    /// Learned or handcrafted skills.
    pub skills: SkillSource,
    /// Controls used to create basic actions (IV-E.1, IV-G).
    pub controls: Vec<Control>,
    /// Modelling algorithms (IV-G); the best is chosen by prediction quality.
    pub algorithms: Vec<Algorithm>,
    /// Only these properties get basic actions and prediction models (empty = all).
    pub properties: Vec<String>,
    /// Only these objects are used (empty = all perceived).
    pub objects: Vec<String>,
    /// Objects whose properties (e.g. the robot's own speed and turn rate) are added as
    /// inputs to the models of every other object's properties (a third subset P).
    pub context_objects: Vec<String>,
    /// Properties whose values are angles: differences are wrapped to (-pi, pi].
    pub angular_properties: Vec<String>,
    /// Property names with a success threshold t_R of their basic action (same order as
    /// `success_threshold_values`).
    pub success_threshold_properties: Vec<String>,
    /// Success thresholds t_R of the basic actions, in the property's unit.
    pub success_threshold_values: Vec<f64>,
    /// t_R of a property not listed above.
    pub default_success_threshold: f64,
    /// Ticks of pure random exploration before learned actions are trained.
    pub explore_ticks: u64,
    /// Ticks a random exploration output is held so its effect is observable.
    pub explore_hold_ticks: u64,
    /// Probability per trial decision of an exploration burst during training.
    pub explore_probability: f64,
    /// The learning modules run every this many ticks (inline, deterministic): the ACTION
    /// MANAGER always, the model fits on the schedule of [`AmafConfig::learn_interval_at`].
    pub learn_interval_ticks: u64,
    /// The interval of the model fits (PREDICTION and BEHAVIOR MODEL MANAGERs) doubles
    /// every this many ticks of age (0 = fixed interval): a compute schedule, since each
    /// refit over the sliding window changes the models less as experience grows
    /// (nodes/experiment/README.md measures it).
    pub learn_interval_doubling_ticks: u64,
    /// ... up to this many ticks (0 = no cap besides the doubling).
    pub learn_interval_max_ticks: u64,
    /// Every this many model fits is a full one (every input subset and algorithm
    /// refitted, the rankings rebuilt); the fits in between refit only each property's
    /// best-ranked model, the one the ERROR MINIMIZER uses (1 = every fit is full;
    /// `PredictionModelManager::learn_with`).
    pub learn_full_every: u64,
    /// Transitions kept in the CENTRAL LOG for model fitting.
    pub transition_window: usize,
    /// At most this many samples per model fit (evenly subsampled).
    pub max_fit_samples: usize,
    /// Minimum samples before a model is fitted.
    pub model_min_samples: usize,
    /// Share of the most recent samples held out to score models.
    pub holdout_fraction: f64,
    /// Trimmed refit: samples with a residual over this many robust standard deviations
    /// (1.4826 x median absolute residual) of the first fit are left out of a second fit;
    /// 0 = a single fit.
    pub model_trim_mad: f64,
    /// Radial basis: number of centres.
    pub rbf_centers: usize,
    /// Radial basis: kernel widths in standardised input units; one model variant per width
    /// (the scoring picks the best).
    pub rbf_widths: Vec<f64>,
    /// Ridge regularisation of the least-squares fits.
    pub ridge: f64,
    /// Polynomial degree.
    pub poly_degree: usize,
    /// Prediction horizon of the ERROR MINIMIZER, ticks (output held over the horizon).
    pub horizon_ticks: usize,
    /// Relative penalty on switching the output away from the previous one (0 = none).
    pub switch_penalty: f64,
    /// Ticks the ERROR MINIMIZER holds the output of a search before the next search, while
    /// the running step stays the same and the output is not ineffective (0 = a search
    /// every tick). Its rollouts assume the output held over the horizon.
    pub decision_hold_ticks: u64,
    /// AMAF's age (ticks) from which `decision_hold_ticks` applies (0 = from the start).
    pub decision_hold_after_ticks: u64,
    /// Lockstep budget of the ERROR MINIMIZER per decision at the default deadline,
    /// counted in model evaluations.
    pub search_budget_evals: u64,
    /// Default ERROR MINIMIZER deadline per decision, seconds (IV-D).
    pub default_deadline_s: f64,
    /// A trial (one action execution) fails after this many ticks.
    pub max_action_ticks: u64,
    /// Failure when the error has not improved by `failure_min_improvement` within this
    /// many ticks.
    pub failure_window_ticks: u64,
    /// Relative improvement of the best error that counts as progress.
    pub failure_min_improvement: f64,
    /// Trials considered for maturity.
    pub maturity_window: usize,
    /// Minimum trials before maturity.
    pub maturity_min_trials: usize,
    /// Success rate over the window needed for maturity.
    pub maturity_success_rate: f64,
    /// Create complex actions from mature basic actions.
    pub complex_actions: bool,
    /// Ticks an output must be held without its predicted effect before the ERROR
    /// MINIMIZER treats it as ineffective for the running action (0 = never).
    pub ineffective_window_ticks: u64,
    /// Radius (in output units, of [-100, 100]) around an ineffective output in which
    /// outputs are predicted to change nothing.
    pub ineffective_radius: f64,
    /// Training interest factor of a complex action while one of its component basic
    /// actions is not mature on its target (1 = no curriculum; `ActionManager::interest`).
    pub complex_prerequisite_factor: f64,
    /// Training interest of an untried (action, target list) of a complex action (an
    /// untried basic one is 2; `ActionManager::interest`).
    pub untried_complex_interest: f64,
    /// Breadth-first order of complex target lists: a complex (action, target list) tried
    /// but never successful ranks at `untried_complex_interest / (1 + trials)`, below the
    /// untried ones, instead of the unreliable score (`ActionManager::interest`).
    pub complex_breadth_first: bool,
    /// Consecutive failed trials after which an (action, target list) is retired: its
    /// training interest is scaled by `retire_interest_factor` once per this many failures
    /// in a row, until it succeeds again (0 = never retire; `ActionManager::interest`).
    /// For a complex action only failures with all its component basic actions mature count.
    pub retire_after_failures: u64,
    /// A commanded complex action replaced by another command before it finished, and
    /// commanded again (same id, same targets) within this many ticks, resumes at the
    /// step it had reached instead of starting over at step 1 (0 = always start over;
    /// `AmafCore`'s command handling). Training trials always start at step 1.
    pub resume_window_ticks: u64,
    /// Success threshold of an `approach_carry`'s first step (reach the approach point)
    /// as a multiple of the sum of its properties' thresholds (1 = the same threshold as
    /// its other steps; `ActionManager`'s approach carry). Read when the action is created.
    pub approach_threshold_factor: f64,
    /// Success threshold of an `approach_carry`'s second step ("reach X", the step before
    /// the carry) as a multiple of the sum of its properties' thresholds (1 = the same
    /// threshold as its other steps). Read when the action is created. In CTF the triple
    /// that matures is (goal, approach point, puck): its second step reaches the approach
    /// point, where the angle to a point the robot nearly stands on swings with every
    /// move and the summed error hovers above its threshold (nodes/experiment/README.md).
    pub reach_threshold_factor: f64,
    /// Weight of the angular references (`angular_properties`) in an `approach_carry`'s
    /// second step ("reach X"; 1 = the weight of its other references). Below 1 the step
    /// ends on the position more than on the heading: at a point the robot nearly stands
    /// on, its angle to it is ill-conditioned. Read when the action is created. In [0, 1].
    pub reach_angle_weight: f64,
    /// A carry step ("carry X to Y" after "reach X") goes back to "reach X" when X's
    /// reference error exceeds this multiple of that step's success threshold (the robot
    /// lost the puck); 0 = never (`RunningAction::update`). 0 or >= 1.
    pub carry_regress_factor: f64,
    /// A carry step that is an action's last step ends in SUCCESS when the carried target
    /// (the one the step before reached) jumps: its `carry_consumed_property` changes by
    /// more than this between two updates, faster than the robot can move. The world took
    /// the carried object away at the end of the carry (in CTF a delivered puck respawns),
    /// so the carry did what it could; without the rule a carry that delivers can never
    /// succeed, since the delivery moves what it keeps (`RunningAction::update`). In the
    /// units of that property (metres for `distance`); 0 = off.
    pub carry_consumed_jump: f64,
    /// The property `carry_consumed_jump` watches on the carried target.
    pub carry_consumed_property: String,
    /// With `carry_regress_factor`: a carry that lost what it carries restarts the action
    /// from its first step (an approach carry goes back to its approach) instead of the
    /// step before.
    pub carry_regress_restart: bool,
    /// With `carry_regress_factor`: a carry that lost what it carries ends in FAILURE at
    /// once instead of going back (takes precedence over `carry_regress_restart`), so a
    /// training trial gives its time to the next list and a command hands the choice back
    /// to the strategy layer.
    pub carry_lost_fails: bool,
    /// Training interest factor of a retired (action, target list) (1 = no retirement).
    pub retire_interest_factor: f64,
    /// Behaviour model trusted (search skipped) when its score reaches this.
    pub behavior_trust_score: f64,
    /// A trusted behaviour model is still validated by a full search every this many decisions.
    pub behavior_validate_every: u64,
    /// A behaviour output counts as good when it achieves at least (1 - this) of the
    /// best predicted error decrease found by the search.
    pub behavior_tolerance: f64,
    /// Persistence file ("" = none).
    pub persist_path: String,
    /// Save every this many ticks (0 = only on shutdown).
    pub persist_interval_ticks: u64,
}

impl Default for AmafConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            dof: 2,
            lockstep: true,
            skills: SkillSource::Learned,
            controls: vec![Control::Decrease],
            algorithms: vec![Algorithm::RadialBasis, Algorithm::Polynomial],
            properties: Vec::new(),
            objects: Vec::new(),
            context_objects: Vec::new(),
            angular_properties: vec!["angle".to_string()],
            success_threshold_properties: vec!["angle".to_string(), "distance".to_string()],
            success_threshold_values: vec![0.1, 0.6],
            default_success_threshold: 0.1,
            explore_ticks: 1200,
            explore_hold_ticks: 10,
            explore_probability: 0.1,
            learn_interval_ticks: 100,
            learn_interval_doubling_ticks: 0,
            learn_interval_max_ticks: 0,
            learn_full_every: 1,
            transition_window: 4000,
            max_fit_samples: 2000,
            model_min_samples: 200,
            holdout_fraction: 0.2,
            model_trim_mad: 0.0,
            rbf_centers: 64,
            rbf_widths: vec![1.0, 3.0],
            ridge: 1e-6,
            poly_degree: 3,
            horizon_ticks: 10,
            switch_penalty: 0.05,
            search_budget_evals: 800,
            default_deadline_s: 0.001,
            max_action_ticks: 400,
            failure_window_ticks: 100,
            failure_min_improvement: 0.02,
            maturity_window: 10,
            maturity_min_trials: 6,
            maturity_success_rate: 0.8,
            complex_actions: true,
            complex_prerequisite_factor: 0.2,
            untried_complex_interest: 2.0,
            complex_breadth_first: false,
            retire_after_failures: 4,
            resume_window_ticks: 0,
            approach_threshold_factor: 1.0,
            reach_threshold_factor: 1.0,
            reach_angle_weight: 1.0,
            carry_regress_factor: 0.0,
            carry_consumed_jump: 0.0,
            carry_consumed_property: "distance".to_string(),
            carry_regress_restart: false,
            carry_lost_fails: false,
            decision_hold_ticks: 0,
            decision_hold_after_ticks: 0,
            retire_interest_factor: 0.1,
            ineffective_window_ticks: 0,
            ineffective_radius: 30.0,
            behavior_trust_score: 0.9,
            behavior_validate_every: 10,
            behavior_tolerance: 0.2,
            persist_path: String::new(),
            persist_interval_ticks: 0,
        }
    }
}

fn as_f64(name: &str, v: &ParamValue) -> Result<f64, ConfigError> {
    match v {
        ParamValue::Float(x) if x.is_finite() => Ok(*x),
        ParamValue::Int(i) => Ok(*i as f64),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "a finite number",
        }),
    }
}

fn as_u64(name: &str, v: &ParamValue) -> Result<u64, ConfigError> {
    match v {
        ParamValue::Int(i) if *i >= 0 => Ok(*i as u64),
        ParamValue::Int(i) => Err(ConfigError::Range {
            name: name.to_string(),
            value: i.to_string(),
            range: ">= 0".into(),
        }),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "an integer",
        }),
    }
}

fn as_bool(name: &str, v: &ParamValue) -> Result<bool, ConfigError> {
    match v {
        ParamValue::Bool(b) => Ok(*b),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "a boolean",
        }),
    }
}

fn as_str(name: &str, v: &ParamValue) -> Result<String, ConfigError> {
    match v {
        ParamValue::Str(s) => Ok(s.clone()),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "a string",
        }),
    }
}

fn as_str_list(name: &str, v: &ParamValue) -> Result<Vec<String>, ConfigError> {
    match v {
        ParamValue::StrList(l) => Ok(l.clone()),
        ParamValue::FloatList(l) if l.is_empty() => Ok(Vec::new()),
        ParamValue::Str(s) => Ok(vec![s.clone()]),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "a list of strings",
        }),
    }
}

fn as_f64_list(name: &str, v: &ParamValue) -> Result<Vec<f64>, ConfigError> {
    match v {
        ParamValue::FloatList(l) if l.iter().all(|x| x.is_finite()) => Ok(l.clone()),
        ParamValue::StrList(l) if l.is_empty() => Ok(Vec::new()),
        _ => Err(ConfigError::Type {
            name: name.to_string(),
            expected: "a list of finite numbers",
        }),
    }
}

fn positive(name: &str, x: f64) -> Result<f64, ConfigError> {
    if x > 0.0 {
        Ok(x)
    } else {
        Err(ConfigError::Range {
            name: name.to_string(),
            value: x.to_string(),
            range: "> 0".into(),
        })
    }
}

fn non_negative(name: &str, x: f64) -> Result<f64, ConfigError> {
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(ConfigError::Range {
            name: name.to_string(),
            value: x.to_string(),
            range: ">= 0".into(),
        })
    }
}

fn unit(name: &str, x: f64) -> Result<f64, ConfigError> {
    if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(ConfigError::Range {
            name: name.to_string(),
            value: x.to_string(),
            range: "[0, 1]".into(),
        })
    }
}

fn at_least(name: &str, x: u64, min: u64) -> Result<u64, ConfigError> {
    if x >= min {
        Ok(x)
    } else {
        Err(ConfigError::Range {
            name: name.to_string(),
            value: x.to_string(),
            range: format!(">= {min}"),
        })
    }
}

impl AmafConfig {
    /// Applies one parameter. Unknown names are ignored and reported as `Ok(false)`
    /// (the shared `/**` section carries parameters of other nodes).
    pub fn set(&mut self, name: &str, v: &ParamValue) -> Result<bool, ConfigError> {
        match name {
            "seed" => self.seed = as_u64(name, v)?,
            "dof" => {
                let d = as_u64(name, v)?;
                if !(1..=16).contains(&d) {
                    return Err(ConfigError::Range {
                        name: name.to_string(),
                        value: d.to_string(),
                        range: "1..=16".into(),
                    });
                }
                self.dof = d as usize;
            }
            "lockstep" => self.lockstep = as_bool(name, v)?,
            "skills" => {
                self.skills = match as_str(name, v)?.as_str() {
                    "learned" => SkillSource::Learned,
                    "handcrafted" | "manual" => SkillSource::Handcrafted,
                    other => {
                        return Err(ConfigError::Range {
                            name: name.to_string(),
                            value: other.to_string(),
                            range: "learned | handcrafted".into(),
                        })
                    }
                }
            }
            "controls" => {
                let delta = self.controls.iter().find_map(|c| match c {
                    Control::ChangeBy(d) => Some(*d),
                    _ => None,
                });
                self.controls = as_str_list(name, v)?
                    .iter()
                    .map(|s| Control::parse(s, delta.unwrap_or(1.0)))
                    .collect::<Result<_, _>>()?;
            }
            "control_delta" => {
                let d = as_f64(name, v)?;
                for c in &mut self.controls {
                    if let Control::ChangeBy(x) = c {
                        *x = d;
                    }
                }
            }
            "algorithms" => {
                let a: Vec<Algorithm> = as_str_list(name, v)?
                    .iter()
                    .map(|s| Algorithm::parse(s))
                    .collect::<Result<_, _>>()?;
                if a.is_empty() {
                    return Err(ConfigError::Range {
                        name: name.to_string(),
                        value: "[]".into(),
                        range: "non-empty".into(),
                    });
                }
                self.algorithms = a;
            }
            "properties" => self.properties = as_str_list(name, v)?,
            "objects" => self.objects = as_str_list(name, v)?,
            "context_objects" => self.context_objects = as_str_list(name, v)?,
            "angular_properties" => self.angular_properties = as_str_list(name, v)?,
            "success_threshold_properties" => {
                self.success_threshold_properties = as_str_list(name, v)?
            }
            "success_threshold_values" => {
                self.success_threshold_values = as_f64_list(name, v)?
                    .into_iter()
                    .map(|x| positive(name, x))
                    .collect::<Result<_, _>>()?
            }
            "default_success_threshold" => {
                self.default_success_threshold = positive(name, as_f64(name, v)?)?
            }
            "explore_ticks" => self.explore_ticks = as_u64(name, v)?,
            "explore_hold_ticks" => self.explore_hold_ticks = at_least(name, as_u64(name, v)?, 1)?,
            "explore_probability" => self.explore_probability = unit(name, as_f64(name, v)?)?,
            "learn_interval_ticks" => {
                self.learn_interval_ticks = at_least(name, as_u64(name, v)?, 1)?
            }
            "learn_interval_doubling_ticks" => {
                self.learn_interval_doubling_ticks = as_u64(name, v)?
            }
            "learn_interval_max_ticks" => self.learn_interval_max_ticks = as_u64(name, v)?,
            "learn_full_every" => self.learn_full_every = at_least(name, as_u64(name, v)?, 1)?,
            "transition_window" => {
                self.transition_window = at_least(name, as_u64(name, v)?, 10)? as usize
            }
            "max_fit_samples" => {
                self.max_fit_samples = at_least(name, as_u64(name, v)?, 10)? as usize
            }
            "model_min_samples" => {
                self.model_min_samples = at_least(name, as_u64(name, v)?, 10)? as usize
            }
            "holdout_fraction" => self.holdout_fraction = unit(name, as_f64(name, v)?)?,
            "model_trim_mad" => self.model_trim_mad = non_negative(name, as_f64(name, v)?)?,
            "rbf_centers" => self.rbf_centers = at_least(name, as_u64(name, v)?, 1)? as usize,
            "rbf_widths" | "rbf_width" => {
                let w: Vec<f64> = match v {
                    ParamValue::FloatList(_) => as_f64_list(name, v)?,
                    _ => vec![as_f64(name, v)?],
                };
                if w.is_empty() {
                    return Err(ConfigError::Range {
                        name: name.to_string(),
                        value: "[]".into(),
                        range: "non-empty".into(),
                    });
                }
                self.rbf_widths = w
                    .into_iter()
                    .map(|x| positive(name, x))
                    .collect::<Result<_, _>>()?;
            }
            "ridge" => self.ridge = positive(name, as_f64(name, v)?)?,
            "poly_degree" => {
                let d = as_u64(name, v)?;
                if !(1..=5).contains(&d) {
                    return Err(ConfigError::Range {
                        name: name.to_string(),
                        value: d.to_string(),
                        range: "1..=5".into(),
                    });
                }
                self.poly_degree = d as usize;
            }
            "horizon_ticks" => self.horizon_ticks = at_least(name, as_u64(name, v)?, 1)? as usize,
            "switch_penalty" => self.switch_penalty = non_negative(name, as_f64(name, v)?)?,
            "search_budget_evals" => {
                self.search_budget_evals = at_least(name, as_u64(name, v)?, 1)?
            }
            "default_deadline_s" => self.default_deadline_s = positive(name, as_f64(name, v)?)?,
            "max_action_ticks" => self.max_action_ticks = at_least(name, as_u64(name, v)?, 1)?,
            "failure_window_ticks" => {
                self.failure_window_ticks = at_least(name, as_u64(name, v)?, 1)?
            }
            "failure_min_improvement" => {
                self.failure_min_improvement = unit(name, as_f64(name, v)?)?
            }
            "maturity_window" => {
                self.maturity_window = at_least(name, as_u64(name, v)?, 1)? as usize
            }
            "maturity_min_trials" => {
                self.maturity_min_trials = at_least(name, as_u64(name, v)?, 1)? as usize
            }
            "maturity_success_rate" => self.maturity_success_rate = unit(name, as_f64(name, v)?)?,
            "complex_actions" => self.complex_actions = as_bool(name, v)?,
            "ineffective_window_ticks" => self.ineffective_window_ticks = as_u64(name, v)?,
            "ineffective_radius" => self.ineffective_radius = non_negative(name, as_f64(name, v)?)?,
            "complex_prerequisite_factor" => {
                self.complex_prerequisite_factor = unit(name, as_f64(name, v)?)?
            }
            "untried_complex_interest" => {
                self.untried_complex_interest = positive(name, as_f64(name, v)?)?
            }
            "complex_breadth_first" => self.complex_breadth_first = as_bool(name, v)?,
            "retire_after_failures" => self.retire_after_failures = as_u64(name, v)?,
            "resume_window_ticks" => self.resume_window_ticks = as_u64(name, v)?,
            "carry_regress_factor" => {
                let f = non_negative(name, as_f64(name, v)?)?;
                if f > 0.0 && f < 1.0 {
                    return Err(ConfigError::Range {
                        name: name.to_string(),
                        value: f.to_string(),
                        range: "0 (off) or >= 1".into(),
                    });
                }
                self.carry_regress_factor = f
            }
            "carry_consumed_jump" => {
                self.carry_consumed_jump = non_negative(name, as_f64(name, v)?)?
            }
            "carry_consumed_property" => self.carry_consumed_property = as_str(name, v)?,
            "carry_regress_restart" => self.carry_regress_restart = as_bool(name, v)?,
            "carry_lost_fails" => self.carry_lost_fails = as_bool(name, v)?,
            "approach_threshold_factor" => {
                self.approach_threshold_factor = positive(name, as_f64(name, v)?)?
            }
            "reach_threshold_factor" => {
                self.reach_threshold_factor = positive(name, as_f64(name, v)?)?
            }
            "reach_angle_weight" => self.reach_angle_weight = unit(name, as_f64(name, v)?)?,
            "decision_hold_ticks" => self.decision_hold_ticks = as_u64(name, v)?,
            "decision_hold_after_ticks" => self.decision_hold_after_ticks = as_u64(name, v)?,
            "retire_interest_factor" => self.retire_interest_factor = unit(name, as_f64(name, v)?)?,
            "behavior_trust_score" => self.behavior_trust_score = unit(name, as_f64(name, v)?)?,
            "behavior_validate_every" => {
                self.behavior_validate_every = at_least(name, as_u64(name, v)?, 1)?
            }
            "behavior_tolerance" => self.behavior_tolerance = positive(name, as_f64(name, v)?)?,
            "persist_path" => self.persist_path = as_str(name, v)?,
            "persist_interval_ticks" => self.persist_interval_ticks = as_u64(name, v)?,
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// Checks the cross-parameter constraints.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.success_threshold_properties.len() != self.success_threshold_values.len() {
            return Err(ConfigError::Length(
                "success_threshold_properties",
                "success_threshold_values",
            ));
        }
        if self.controls.is_empty() {
            return Err(ConfigError::Range {
                name: "controls".into(),
                value: "[]".into(),
                range: "non-empty".into(),
            });
        }
        Ok(())
    }

    /// The success threshold t_R of the basic action on `property`.
    pub fn success_threshold(&self, property: &str) -> f64 {
        self.success_threshold_properties
            .iter()
            .position(|p| p == property)
            .and_then(|i| self.success_threshold_values.get(i).copied())
            .unwrap_or(self.default_success_threshold)
    }

    /// The model-fit interval at `age_ticks`: `learn_interval_ticks` doubled once per
    /// `learn_interval_doubling_ticks` of age (if that is not 0), capped at
    /// `learn_interval_max_ticks` (if that is not 0) and never below `learn_interval_ticks`.
    /// The models are fitted at every age that is a multiple of it.
    pub fn learn_interval_at(&self, age_ticks: u64) -> u64 {
        let base = self.learn_interval_ticks.max(1);
        if self.learn_interval_doubling_ticks == 0 {
            return base;
        }
        let doublings = (age_ticks / self.learn_interval_doubling_ticks).min(32) as u32;
        let grown = base.saturating_mul(1u64 << doublings);
        if self.learn_interval_max_ticks == 0 {
            grown
        } else {
            grown.min(self.learn_interval_max_ticks.max(base))
        }
    }

    /// Whether `property` is an angle (differences wrapped to (-pi, pi]).
    pub fn is_angular(&self, property: &str) -> bool {
        self.angular_properties.iter().any(|p| p == property)
    }

    /// Reads the `node_name: ros__parameters:` section (and the shared `/**` section) of a
    /// ROS 2 parameter file.
    pub fn from_yaml_str(text: &str, node_name: &str) -> Result<Self, ConfigError> {
        Ok(Self::from_yaml_str_checked(text, node_name)?.0)
    }

    /// [`AmafConfig::from_yaml_str`], and the names of the parameters it does not know
    /// (`use_sim_time` left out), in file order: a misspelt name would otherwise be
    /// ignored in silence.
    pub fn from_yaml_str_checked(
        text: &str,
        node_name: &str,
    ) -> Result<(Self, Vec<String>), ConfigError> {
        let mut cfg = Self::default();
        let mut unknown = Vec::new();
        for (k, v) in yaml_params(text, node_name)? {
            if !cfg.set(&k, &v)? && k != "use_sim_time" {
                unknown.push(k);
            }
        }
        cfg.validate()?;
        Ok((cfg, unknown))
    }
}

/// The parameters of `node_name` (after those of `/**`) in a ROS 2 parameter file.
pub fn yaml_params(text: &str, node_name: &str) -> Result<Vec<(String, ParamValue)>, ConfigError> {
    use yaml_rust2::{Yaml, YamlLoader};
    let docs = YamlLoader::load_from_str(text).map_err(|e| ConfigError::Yaml(e.to_string()))?;
    let mut out = Vec::new();
    let Some(doc) = docs.first() else {
        return Ok(out);
    };
    for section in ["/**", node_name] {
        let params = &doc[section]["ros__parameters"];
        let Yaml::Hash(h) = params else { continue };
        for (k, v) in h {
            let Some(k) = k.as_str() else { continue };
            let pv = match v {
                Yaml::Boolean(b) => ParamValue::Bool(*b),
                Yaml::Integer(i) => ParamValue::Int(*i),
                Yaml::Real(_) => match v.as_f64() {
                    Some(x) => ParamValue::Float(x),
                    None => {
                        return Err(ConfigError::Type {
                            name: k.to_string(),
                            expected: "a number",
                        })
                    }
                },
                Yaml::String(s) => ParamValue::Str(s.clone()),
                Yaml::Array(a) => {
                    if a.iter().all(|x| matches!(x, Yaml::String(_))) {
                        ParamValue::StrList(
                            a.iter()
                                .filter_map(|x| x.as_str().map(str::to_string))
                                .collect(),
                        )
                    } else {
                        let mut l = Vec::new();
                        for x in a {
                            match x {
                                Yaml::Integer(i) => l.push(*i as f64),
                                Yaml::Real(_) => match x.as_f64() {
                                    Some(f) => l.push(f),
                                    None => {
                                        return Err(ConfigError::Type {
                                            name: k.to_string(),
                                            expected: "a list of numbers",
                                        })
                                    }
                                },
                                _ => {
                                    return Err(ConfigError::Type {
                                        name: k.to_string(),
                                        expected: "a homogeneous list",
                                    })
                                }
                            }
                        }
                        ParamValue::FloatList(l)
                    }
                }
                _ => continue,
            };
            out.push((k.to_string(), pv));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_yaml_section() {
        let y = "/**:\n  ros__parameters:\n    use_sim_time: true\neslas_amaf:\n  ros__parameters:\n    dof: 3\n    controls: [decrease, increase, change_by]\n    control_delta: 0.5\n    skills: handcrafted\n    success_threshold_values: [0.2, 1.0]\n";
        let c = AmafConfig::from_yaml_str(y, "eslas_amaf").unwrap();
        assert_eq!(c.dof, 3);
        assert_eq!(c.skills, SkillSource::Handcrafted);
        assert_eq!(
            c.controls,
            vec![Control::Decrease, Control::Increase, Control::ChangeBy(0.5)]
        );
        assert_eq!(c.success_threshold("distance"), 1.0);
    }

    #[test]
    fn unknown_names_are_returned() {
        let y = "/**:\n  ros__parameters:\n    use_sim_time: true\neslas_amaf:\n  ros__parameters:\n    dof: 3\n    explore_tick: 10\n    horizon_tick: 5\n";
        let (c, unknown) = AmafConfig::from_yaml_str_checked(y, "eslas_amaf").unwrap();
        assert_eq!(c.dof, 3);
        assert_eq!(unknown, ["explore_tick", "horizon_tick"]);
    }

    #[test]
    fn bad_values_are_named() {
        let e = AmafConfig::from_yaml_str(
            "eslas_amaf:\n  ros__parameters:\n    dof: 0\n",
            "eslas_amaf",
        )
        .unwrap_err();
        assert!(e.to_string().contains("dof"), "{e}");
        let e = AmafConfig::from_yaml_str(
            "eslas_amaf:\n  ros__parameters:\n    dof: two\n",
            "eslas_amaf",
        )
        .unwrap_err();
        assert!(e.to_string().contains("dof"), "{e}");
        let e = AmafConfig::from_yaml_str(
            "eslas_amaf:\n  ros__parameters:\n    controls: [shrink]\n",
            "eslas_amaf",
        )
        .unwrap_err();
        assert!(e.to_string().contains("shrink"), "{e}");
    }

    #[test]
    fn range_errors_state_the_bound() {
        let bad = |line: &str| {
            AmafConfig::from_yaml_str(
                &format!("eslas_amaf:\n  ros__parameters:\n    {line}\n"),
                "eslas_amaf",
            )
            .unwrap_err()
            .to_string()
        };
        let e = bad("max_fit_samples: 5");
        assert!(e.contains("max_fit_samples") && e.contains(">= 10"), "{e}");
        let e = bad("switch_penalty: -0.5");
        assert!(e.contains("switch_penalty") && e.contains(">= 0"), "{e}");
        let e = bad("model_trim_mad: .nan");
        assert!(e.contains("model_trim_mad"), "{e}");
    }

    /// `name: good` reads as `expect` (through `get`), the default is `default`, and each of
    /// `bad` is rejected with an error that names the parameter.
    fn read_and_reject(
        name: &str,
        get: fn(&AmafConfig) -> f64,
        good: &str,
        expect: f64,
        default: f64,
        bad: &[&str],
    ) {
        let yaml = |v: &str| format!("eslas_amaf:\n  ros__parameters:\n    {name}: {v}\n");
        let c = AmafConfig::from_yaml_str(&yaml(good), "eslas_amaf").unwrap();
        assert_eq!(get(&c), expect, "{name}");
        assert_eq!(get(&AmafConfig::default()), default, "{name}");
        for v in bad {
            let e = AmafConfig::from_yaml_str(&yaml(v), "eslas_amaf").unwrap_err();
            assert!(e.to_string().contains(name), "{name} {v}: {e}");
        }
    }

    #[test]
    fn step_factors_are_read_and_a_bad_one_named() {
        read_and_reject(
            "carry_regress_factor",
            |c| c.carry_regress_factor,
            "2.0",
            2.0,
            0.0,
            &["0.5", "-1", ".nan"],
        );
        read_and_reject(
            "carry_consumed_jump",
            |c| c.carry_consumed_jump,
            "0.3",
            0.3,
            0.0,
            &["-0.1", ".nan", "x"],
        );
        read_and_reject(
            "reach_threshold_factor",
            |c| c.reach_threshold_factor,
            "2",
            2.0,
            1.0,
            &["0", "-1", ".nan", "x"],
        );
        read_and_reject(
            "reach_angle_weight",
            |c| c.reach_angle_weight,
            "0.25",
            0.25,
            1.0,
            &["-0.1", "1.5", ".nan"],
        );
        read_and_reject(
            "approach_threshold_factor",
            |c| c.approach_threshold_factor,
            "1.5",
            1.5,
            1.0,
            &["0", "-1", ".nan"],
        );
    }

    #[test]
    fn decision_hold_is_read_and_a_negative_one_named() {
        let y = "eslas_amaf:\n  ros__parameters:\n    decision_hold_ticks: 3\n    decision_hold_after_ticks: 4000\n";
        let c = AmafConfig::from_yaml_str(y, "eslas_amaf").unwrap();
        assert_eq!(
            (c.decision_hold_ticks, c.decision_hold_after_ticks),
            (3, 4000)
        );
        let d = AmafConfig::default();
        assert_eq!((d.decision_hold_ticks, d.decision_hold_after_ticks), (0, 0));
        for p in ["decision_hold_ticks", "decision_hold_after_ticks"] {
            let y = format!("eslas_amaf:\n  ros__parameters:\n    {p}: -1\n");
            let e = AmafConfig::from_yaml_str(&y, "eslas_amaf").unwrap_err();
            assert!(e.to_string().contains(p), "{e}");
        }
    }

    #[test]
    fn learn_interval_schedule_doubles_up_to_its_cap() {
        let y = "eslas_amaf:\n  ros__parameters:\n    learn_interval_ticks: 100\n    learn_interval_doubling_ticks: 4000\n    learn_interval_max_ticks: 400\n";
        let c = AmafConfig::from_yaml_str(y, "eslas_amaf").unwrap();
        let at = |age: u64| c.learn_interval_at(age);
        assert_eq!((at(0), at(3999), at(4000), at(7999)), (100, 100, 200, 200));
        assert_eq!((at(8000), at(12_000), at(u64::MAX)), (400, 400, 400));
        let fixed = AmafConfig::default();
        assert_eq!(
            fixed.learn_interval_at(1_000_000),
            fixed.learn_interval_ticks
        );
        let uncapped = AmafConfig {
            learn_interval_max_ticks: 0,
            ..c.clone()
        };
        assert_eq!(uncapped.learn_interval_at(12_000), 800);
        let low_cap = AmafConfig {
            learn_interval_max_ticks: 50,
            ..c
        };
        assert_eq!(
            low_cap.learn_interval_at(12_000),
            100,
            "never below the base"
        );
        let e = AmafConfig::from_yaml_str(
            "eslas_amaf:\n  ros__parameters:\n    learn_interval_doubling_ticks: -1\n",
            "eslas_amaf",
        )
        .unwrap_err();
        assert!(
            e.to_string().contains("learn_interval_doubling_ticks"),
            "{e}"
        );
    }
}
