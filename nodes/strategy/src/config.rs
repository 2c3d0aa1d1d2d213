//! Configuration of the strategy layer: every threshold of paper III-B as a parameter,
//! with serde defaults equal to the paper's values (Sec. V) where the paper gives one, and
//! a documented choice where it does not; the state (`state_dims`, `state_scales`) is the
//! task's and empty by default.
//!
//! Every field is one ROS 2 parameter of the node's section, a nested struct's fields
//! dotted (`commitment.max_s`), read by [`crate::params::config_from_parameters`].

use eslas_runtime::config::Violation;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The largest state dimension the region tree supports.
pub const MAX_STATE_DIMS: usize = 8;

/// Error in a [`StrategyConfig`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A parameter is out of its range.
    #[error("strategy config: parameter `{name}`: found {value}; allowed: {reason}")]
    Invalid {
        /// Parameter name.
        name: &'static str,
        /// Its value, printed.
        value: String,
        /// Why it is rejected.
        reason: &'static str,
    },
}

impl ConfigError {
    /// The parameter, the value found and what is allowed, for the loader
    /// ([`eslas_runtime::config::locate`] adds the file and line).
    pub fn violation(&self) -> Violation {
        match self {
            ConfigError::Invalid {
                name,
                value,
                reason,
            } => Violation::new(*name, value, *reason),
        }
    }
}

impl StrategyConfig {
    /// How long a committed `train` may run, seconds: `Some` when the training trials are
    /// committed (`commitment.train.max_s`). A check across layers compares it with the
    /// skill layer's longest trial.
    pub fn train_commitment_s(&self) -> Option<f64> {
        self.commitment.as_ref()?.train.as_ref().map(|t| t.max_s)
    }
}

fn invalid(name: &'static str, value: impl std::fmt::Display, reason: &'static str) -> ConfigError {
    ConfigError::Invalid {
        name,
        value: value.to_string(),
        reason,
    }
}

/// Exploration scheme (the paper leaves it open; see [`crate::exploration`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExplorationKind {
    /// Optimism in the face of uncertainty (Moore & Atkeson 1993): a pair (s, a) tried
    /// fewer than `optimism.visits` times is valued `optimism.value`.
    Optimism,
    /// Decaying epsilon-greedy with a seeded ChaCha8Rng.
    EpsilonGreedy,
    /// Both: optimistic values for untried pairs and decaying epsilon-greedy choices.
    OptimismEpsilon,
    /// Optimistic prior: the optimistic value is a prior worth `optimism.visits` visits,
    /// Q(s, a) = (n Q_model + n0 V_opt) / (n + n0), so optimism fades with every visit
    /// instead of ending at the n0-th, and a pair whose model is poor stops being tried
    /// before n0 visits while a good one keeps its value (sample-average optimistic
    /// initialisation, Sutton & Barto 2.6, on the SMDP model).
    OptimisticPrior,
}

/// When the built-in `train` action is in the action set A (the paper: A starts as
/// {train} and grows as skills mature; it does not say whether train stays).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainOffer {
    /// `train` stays in A next to every mature skill (explored and valued like any action).
    Always,
    /// `train` is in A only while the catalog offers no mature skill: with a complete
    /// skill set (the paper's "manual" condition) the strategy chooses among the skills.
    UntilSkill,
}

/// The order in which ties between equal Q values are broken (the paper leaves it open).
/// It matters most under optimism: every untried pair of a region has the same
/// optimistic value, so the tie order is the order in which a region's actions are tried.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TieOrder {
    /// `train` first, then the skills in the order they entered the catalog (basic
    /// skills mature first, so they come before the complex ones).
    Index,
    /// Skills on more target objects first (a skill that relates several objects, such
    /// as carrying an object to a place, does more of the task per decision), then
    /// `train`, then the one-target skills; catalog order within each group. Until a
    /// multi-target skill matures this is the `index` order.
    MultiTargetFirst,
}

/// Optimism in the face of uncertainty (Moore & Atkeson 1993; [`crate::exploration`]): a
/// pair (s, a) is untried while n(s, a) is below its bound, and an untried pair is valued
/// max(`value`, max_s |V(s)|) instead of its model's Q (with
/// [`ExplorationKind::OptimisticPrior`] the bound is the prior's weight n0 instead).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Optimism {
    /// The least value of an untried pair (the value used is max(this, max_s |V(s)|)).
    pub value: f64,
    /// The bound of a skill: (s, a) is untried while n(s, a) < this.
    pub visits: u32,
    /// The bound of the built-in `train` action: (s, train) is untried while n(s, train) <
    /// this (`train` is an exploration action itself: every trial is spent on AMAF's most
    /// interesting list, so its value in a region is learned from fewer visits).
    pub train_visits: u32,
    /// The bound of a skill on two or more target objects (a composed skill such as
    /// carrying an object to a place) (`off` or absent, the default: `visits`).
    pub multi_target_visits: Option<u32>,
    /// Untried pairs are optimistic in the backups too (true: Moore & Atkeson, optimism
    /// propagates to predecessors and draws the robot toward regions with untried pairs),
    /// or only in the decision where they are available (false: a backup uses the pairs'
    /// learned models, the untried pairs that have one included).
    pub in_backups: bool,
}

impl Default for Optimism {
    fn default() -> Self {
        Self {
            value: 100.0,
            visits: 10,
            train_visits: 10,
            multi_target_visits: None,
            in_backups: true,
        }
    }
}

/// Decaying epsilon-greedy choices (a seeded ChaCha8Rng; [`crate::exploration`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Epsilon {
    /// Epsilon at the first decision, a probability.
    pub start: f64,
    /// Epsilon is multiplied by this at every decision.
    pub decay: f64,
    /// The lower bound of epsilon, a probability.
    pub min: f64,
}

impl Default for Epsilon {
    fn default() -> Self {
        Self {
            start: 0.3,
            decay: 0.999,
            min: 0.01,
        }
    }
}

/// How a region is split (Eq. 15-20 say when, not how): the heuristic's points are cut by
/// the axis-aligned cut that best reproduces its two clusters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Split {
    /// The split is made only if the cut's balanced accuracy reaches this (a fraction in
    /// [0.5, 1]).
    pub min_accuracy: f64,
    /// Minimum number of points on each side of a split.
    pub min_points: usize,
    /// No split once this many regions exist.
    pub max_regions: usize,
}

impl Default for Split {
    fn default() -> Self {
        Self {
            min_accuracy: 0.75,
            min_points: 3,
            max_regions: 256,
        }
    }
}

/// When two regions are merged (Eq. 21-23), besides `p_deterministic`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Merge {
    /// Eq. (21) on exits only: P(s'|s, a) computed without the self-transitions s -> s
    /// (a region is left after a run of self-transitions; see `heuristics` docs).
    pub ignores_self_loops: bool,
    /// Minimum n(s, pi(s)) of both regions before a merge (Eq. 22, 23) is considered.
    pub min_visits: u32,
    /// Merges (Eq. 22, 23) also need |V(s') - V(s'')| <= this * max|V| (a guard, not in
    /// the paper, against merging what the transition heuristic would split again).
    pub value_tolerance: f64,
}

impl Default for Merge {
    fn default() -> Self {
        Self {
            ignores_self_loops: true,
            min_visits: 20,
            value_tolerance: 0.1,
        }
    }
}

/// Skill commitment: a running skill of the catalog is not preempted when an interaction
/// ends by theta_o, theta_r or theta_t; the policy chooses again when the skill reports
/// success or failure, leaves the catalog, or the followed drive changes, or when the
/// commitment lapses. The interactions it spans are recorded as usual.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Commitment {
    /// The commitment to a skill lasts at most this long, seconds (sim time since the
    /// command): then the policy chooses again at the next interaction end (a skill that
    /// neither succeeds nor fails is restarted or replaced). Default 60 s.
    pub max_s: f64,
    /// When the commitment lapses and the policy chooses the skill that is running, it is
    /// issued again as a new command (true: AMAF restarts it at its first step) or left
    /// running (false: the choice is only a new decision point; AMAF still ends a skill
    /// that takes longer than its `trials.max_ticks`, and a replaced skill is a new command
    /// either way). After the lapse the running skill is chosen again at every interaction
    /// end until a new command is issued. Default true.
    pub lapse_restarts: bool,
    /// Commitment to the built-in `train` action too (`commitment.train.*`; `off` or
    /// absent: `train` is not committed). Without it a training trial longer than an
    /// interaction is cut before it ends and never counts towards maturity, so a
    /// multi-step complex action cannot mature.
    pub train: Option<TrainCommitment>,
}

impl Default for Commitment {
    fn default() -> Self {
        Self {
            max_s: 60.0,
            lapse_restarts: true,
            train: None,
        }
    }
}

/// Commitment to `train`: a running `train` keeps control until AMAF reports the end of its
/// training trial (success or failure), or `max_s` passes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainCommitment {
    /// The commitment to `train` lasts at most this long, seconds (sim time since the
    /// command): set it above AMAF's longest trial (`trials.max_ticks` x the simulator's
    /// `dt_s`), so that a trial is not cut short (AMAF counts a cut trial as a failure).
    /// Default 60 s.
    pub max_s: f64,
}

impl Default for TrainCommitment {
    fn default() -> Self {
        Self { max_s: 60.0 }
    }
}

/// All parameters of the strategy layer. Field names follow the paper (theta_*).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StrategyConfig {
    /// The state: `object.property` names read from Perception (Sec. V: alpha_g, d_g,
    /// alpha_q, d_q).
    pub state_dims: Vec<String>,
    /// Per-dimension scale: each value is divided by its scale before any distance
    /// (state heuristic, nearest neighbour) is computed.
    pub state_scales: Vec<f64>,
    /// Continuous discount beta, 1/s (Sec. V: 0.1).
    pub beta_per_s: f64,
    /// theta_o: state distance (scaled Euclidean) that ends an interaction (Eq. 14 heuristics).
    pub theta_o: f64,
    /// theta_r: motivation change |m_t2 - m_t1| that ends an interaction.
    pub theta_r: f64,
    /// theta_t: elapsed sim time that ends an interaction, seconds.
    pub theta_t_s: f64,
    /// theta_M: memory horizon, interactions: the oldest interaction of a drive is forgotten
    /// once it has more (`off` or absent: unbounded, Sec. V).
    pub theta_m: Option<usize>,
    /// theta_TV: QVar threshold of the transition heuristic (Eq. 17, 18; Sec. V: 0.2).
    pub theta_tv: f64,
    /// Minimum n(s, pi(s)) before the transition heuristic may split s.
    pub transition_min_visits: u32,
    /// theta_f of the failure heuristic (Eq. 19; Sec. V: 0.01).
    pub theta_f: f64,
    /// Minimum number of success + failure outcomes of the greedy action before Eq. (19) is tested.
    pub failure_min_signals: u32,
    /// n: number of latest reward rates the reward heuristic considers (Sec. V: 20).
    pub reward_window: usize,
    /// theta_RV: high-variance threshold of the reward heuristic (Eq. 20; Sec. V: 0.01).
    pub theta_rv: f64,
    /// theta_l: minimum length of the low-variance run (Eq. 20; Sec. V "theta_t = 6").
    pub theta_l: usize,
    /// What "Var approx 0" of Eq. (20) means: a variance below this.
    pub reward_var_zero: f64,
    /// "Deterministic" in Eq. (21): P(s'|s, a) above this (Sec. V: 0.8).
    pub p_deterministic: f64,
    /// How a region is split (`split.*`), whichever heuristic asks for it.
    pub split: Split,
    /// When two regions are merged (`merge.*`, Eq. 21-23).
    pub merge: Merge,
    /// Prioritized sweeping: at most this many backups per event.
    pub max_backups: usize,
    /// Prioritized sweeping: priorities below this are not queued.
    pub sweep_epsilon: f64,
    /// Exploration scheme.
    pub exploration: ExplorationKind,
    /// The optimism of the `optimism*` schemes and the optimistic prior (`optimism.*`).
    pub optimism: Optimism,
    /// The epsilon-greedy choice of the `*epsilon*` schemes (`epsilon.*`).
    pub epsilon: Epsilon,
    /// Seed of the ChaCha8Rng.
    pub seed: u64,
    /// Targets sent with the built-in `train` action.
    pub train_targets: Vec<String>,
    /// When `train` is in the action set (see [`TrainOffer`]).
    pub train_offer: TrainOffer,
    /// Tie order of equal Q values (the order untried pairs are tried in).
    pub tie_order: TieOrder,
    /// Skill commitment (`commitment.*`; [`OFF`](eslas_runtime::config::OFF) or absent:
    /// none, the policy chooses at every interaction end).
    pub commitment: Option<Commitment>,
    /// A skill of the catalog that reports success within this many seconds of its
    /// command (sim time) is left out of the very next decision: an option whose
    /// termination condition already holds terminates at once (its initiation set
    /// excludes the states where it terminates, as in Sutton, Precup & Singh's options),
    /// and choosing it again changes nothing; without this a complete skill set can loop
    /// on a skill that succeeds at once. The interactions are still recorded; `train` is
    /// never left out; when every offered action would be left out, none is. Default
    /// 0.25 s: a status one or two ticks of 0.1 s after the command (`off`: no skill is
    /// left out).
    pub instant_success_s: Option<f64>,
    /// ERROR MINIMIZER deadline sent with every command, seconds (`off` or absent, the
    /// default: AMAF's own deadline, `SkillCommand.deadline_s` = 0).
    pub deadline_s: Option<f64>,
    /// Drives beyond this number are ignored (bad-input guard).
    pub max_drives: usize,
    /// Every drive's strategy learns from every interaction (the model is off-policy);
    /// when false only the followed drive's strategy learns.
    pub learn_all_drives: bool,
}

impl Default for StrategyConfig {
    fn default() -> Self {
        Self {
            state_dims: Vec::new(),
            state_scales: Vec::new(),
            beta_per_s: 0.1,
            theta_o: 0.1,
            theta_r: 0.5,
            theta_t_s: 2.0,
            theta_m: None,
            theta_tv: 0.2,
            transition_min_visits: 20,
            theta_f: 0.01,
            failure_min_signals: 6,
            reward_window: 20,
            theta_rv: 0.01,
            theta_l: 6,
            reward_var_zero: 1e-6,
            p_deterministic: 0.8,
            split: Split::default(),
            merge: Merge::default(),
            max_backups: 32,
            sweep_epsilon: 1e-6,
            exploration: ExplorationKind::Optimism,
            optimism: Optimism::default(),
            epsilon: Epsilon::default(),
            seed: 0,
            train_targets: Vec::new(),
            train_offer: TrainOffer::Always,
            tie_order: TieOrder::Index,
            commitment: None,
            instant_success_s: Some(0.25),
            deadline_s: None,
            max_drives: 16,
            learn_all_drives: true,
        }
    }
}

impl StrategyConfig {
    /// Check every parameter; the first problem found is returned.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.state_dims.is_empty() || self.state_dims.len() > MAX_STATE_DIMS {
            return Err(invalid(
                "state_dims",
                self.state_dims.len(),
                "1 to 8 dimensions",
            ));
        }
        for d in &self.state_dims {
            match d.split_once('.') {
                Some((o, p)) if !o.is_empty() && !p.is_empty() => {}
                _ => return Err(invalid("state_dims", d, "`object.property` entries")),
            }
        }
        if self.state_scales.len() != self.state_dims.len() {
            return Err(invalid(
                "state_scales",
                self.state_scales.len(),
                "one scale per state dimension",
            ));
        }
        if let Some(s) = self
            .state_scales
            .iter()
            .find(|s| !(s.is_finite() && **s > 0.0))
        {
            return Err(invalid("state_scales", s, "finite scales > 0"));
        }
        let pos = |name: &'static str, v: f64| -> Result<(), ConfigError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "a finite number > 0"))
            }
        };
        let nonneg = |name: &'static str, v: f64| -> Result<(), ConfigError> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "a finite number >= 0"))
            }
        };
        let pos_or_off = |name: &'static str, v: f64| -> Result<(), ConfigError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(name, v, "a finite number > 0, or off"))
            }
        };
        pos("beta_per_s", self.beta_per_s)?;
        pos("theta_o", self.theta_o)?;
        pos("theta_r", self.theta_r)?;
        pos("theta_t_s", self.theta_t_s)?;
        if let Some(c) = &self.commitment {
            pos("commitment.max_s", c.max_s)?;
            if let Some(t) = &c.train {
                pos("commitment.train.max_s", t.max_s)?;
            }
        }
        if let Some(v) = self.instant_success_s {
            pos_or_off("instant_success_s", v)?;
        }
        if self.theta_m == Some(0) {
            return Err(invalid("theta_m", 0, "an integer >= 1, or off (unbounded)"));
        }
        nonneg("theta_tv", self.theta_tv)?;
        if !(self.theta_f > 0.0 && self.theta_f < 0.5) {
            return Err(invalid(
                "theta_f",
                self.theta_f,
                "0 < theta_f < 1/2 (Eq. 19)",
            ));
        }
        if self.reward_window < 4 {
            return Err(invalid(
                "reward_window",
                self.reward_window,
                "at least 4 (reward rates)",
            ));
        }
        if self.theta_l < 2 || self.theta_l >= self.reward_window {
            return Err(invalid(
                "theta_l",
                self.theta_l,
                "2 <= theta_l < reward_window",
            ));
        }
        nonneg("theta_rv", self.theta_rv)?;
        nonneg("merge.value_tolerance", self.merge.value_tolerance)?;
        nonneg("reward_var_zero", self.reward_var_zero)?;
        if !(self.p_deterministic > 0.5 && self.p_deterministic <= 1.0) {
            return Err(invalid(
                "p_deterministic",
                self.p_deterministic,
                "0.5 < p <= 1",
            ));
        }
        if !(0.5..=1.0).contains(&self.split.min_accuracy) {
            return Err(invalid(
                "split.min_accuracy",
                self.split.min_accuracy,
                "a number in [0.5, 1]",
            ));
        }
        if self.split.min_points < 1 {
            return Err(invalid("split.min_points", self.split.min_points, ">= 1"));
        }
        if self.split.max_regions < 1 {
            return Err(invalid("split.max_regions", self.split.max_regions, ">= 1"));
        }
        if self.max_backups < 1 {
            return Err(invalid("max_backups", self.max_backups, ">= 1"));
        }
        nonneg("sweep_epsilon", self.sweep_epsilon)?;
        if !self.optimism.value.is_finite() {
            return Err(invalid(
                "optimism.value",
                self.optimism.value,
                "a finite number",
            ));
        }
        for (name, v) in [
            ("epsilon.start", self.epsilon.start),
            ("epsilon.decay", self.epsilon.decay),
            ("epsilon.min", self.epsilon.min),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(invalid(name, v, "a number in [0, 1]"));
            }
        }
        if let Some(v) = self.deadline_s {
            pos_or_off("deadline_s", v)?;
        }
        if self.max_drives < 1 {
            return Err(invalid("max_drives", self.max_drives, ">= 1"));
        }
        Ok(())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The defaults with a CTF-like 4-D state, for the unit tests (the task crate
    /// eslas_ctf holds the CTF state for non-test code).
    pub(crate) fn test_config() -> StrategyConfig {
        StrategyConfig {
            state_dims: [
                "goal.angle",
                "goal.distance",
                "puck0.angle",
                "puck0.distance",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            state_scales: vec![std::f64::consts::PI, 10.0, std::f64::consts::PI, 10.0],
            ..StrategyConfig::default()
        }
    }

    #[test]
    fn defaults_are_paper_values_and_valid() {
        assert!(StrategyConfig::default().state_dims.is_empty());
        let c = test_config();
        c.validate().unwrap();
        assert_eq!(c.beta_per_s, 0.1);
        assert_eq!(c.theta_tv, 0.2);
        assert_eq!(c.theta_f, 0.01);
        assert_eq!(c.reward_window, 20);
        assert_eq!(c.theta_rv, 0.01);
        assert_eq!(c.theta_l, 6);
        assert_eq!(c.p_deterministic, 0.8);
        assert_eq!(c.theta_m, None);
        assert_eq!(c.state_dims.len(), 4);
    }

    #[test]
    fn rejects_bad_values_naming_them() {
        let c = StrategyConfig {
            theta_f: 0.7,
            ..test_config()
        };
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("theta_f"), "{e}");
        let c = StrategyConfig {
            state_scales: vec![1.0],
            ..test_config()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("state_scales"));
        let c = StrategyConfig {
            beta_per_s: f64::NAN,
            ..test_config()
        };
        assert!(c.validate().unwrap_err().to_string().contains("beta_per_s"));
        let c = StrategyConfig {
            state_dims: vec!["goal".into()],
            state_scales: vec![1.0],
            ..test_config()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("object.property"));
    }

    #[test]
    fn serde_defaults_fill_missing_fields() {
        let c: StrategyConfig = serde_json::from_str(r#"{"theta_tv": 0.5}"#).unwrap();
        assert_eq!(c.theta_tv, 0.5);
        assert_eq!(c.beta_per_s, 0.1);
        // a JSON file (eslas_strategy_inspect --config) with a misspelt field is refused
        assert!(serde_json::from_str::<StrategyConfig>(r#"{"nope": 1}"#).is_err());
    }
}
