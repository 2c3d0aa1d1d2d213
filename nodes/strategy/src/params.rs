//! [`StrategyConfig`] from ROS 2 parameters with the project's one loader
//! ([`eslas_runtime::config`]): every field is the parameter of the same name, nested
//! structs with dots (`commitment.max_s`), enums by their snake_case names, `off` for
//! what can be off. The node and the in-process experiment runner read the node set's
//! parameter file through this one function, so both run the same strategy.

use crate::config::StrategyConfig;
use eslas_runtime::config::{self as loader, ConfigError};
use eslas_runtime::params::ParamSource;
use eslas_runtime::Parameters;

/// The defaults of [`StrategyConfig`] overridden by every parameter named like one of its
/// fields, checked ([`StrategyConfig::validate`]). Errors name the parameter, its file and
/// line, and what is allowed; names that are no field stay unread
/// ([`Parameters::unused`]).
pub fn config_from_parameters(p: &Parameters) -> Result<StrategyConfig, ConfigError> {
    let cfg: StrategyConfig = loader::load_effective(p)?;
    cfg.validate()
        .map_err(|e| loader::locate(p, e.violation()))?;
    Ok(cfg)
}

/// A parameter's value and where it was set, for a check across layers.
#[derive(Debug, Clone, PartialEq)]
pub struct Sourced<T> {
    /// The value.
    pub value: T,
    /// Where it was set (file and line, command line or default).
    pub at: ParamSource,
}

impl<T> Sourced<T> {
    /// `value`, set at `at`.
    pub fn new(value: T, at: ParamSource) -> Self {
        Self { value, at }
    }
}

/// The check across layers: a committed `train` (the strategy's
/// `commitment.train.max_s`, `None` when `train` is not committed) must outlast the skill
/// layer's longest training trial, `trials.max_ticks` ticks of the simulator's `dt_s`
/// seconds, or every trial that long is cut short and counted as a failure. The error
/// names the three parameters (with their nodes) and where each was set. The node and
/// eslas_experiment's loader both call it with the values they read.
pub fn check_training_commitment(
    train_max_s: Option<Sourced<f64>>,
    amaf_max_ticks: Sourced<u64>,
    dt_s: Sourced<f64>,
) -> Result<(), ConfigError> {
    let Some(train) = train_max_s else {
        return Ok(());
    };
    let longest_s = amaf_max_ticks.value as f64 * dt_s.value;
    if train.value > longest_s {
        return Ok(());
    }
    Err(ConfigError::Conflict {
        params: vec![
            ("eslas_strategy: commitment.train.max_s".into(), train.at),
            ("eslas_amaf: trials.max_ticks".into(), amaf_max_ticks.at),
            ("eslas_sim: dt_s".into(), dt_s.at),
        ],
        reason: format!(
            "the training commitment {} s must exceed AMAF's longest trial, \
             trials.max_ticks x dt_s = {} x {} s = {longest_s} s",
            train.value, amaf_max_ticks.value, dt_s.value
        ),
    })
}

/// [`check_training_commitment`] of `cfg` (read from `strategy`) against the `eslas_amaf`
/// and `eslas_sim` parameters: `Ok(false)` without a check when either section lacks its
/// parameter (`trials.max_ticks`, `dt_s`), `Ok(true)` when checked and passed. A
/// parameter of the wrong type is an error naming it.
pub fn check_training_commitment_of(
    cfg: &StrategyConfig,
    strategy: &Parameters,
    amaf: &Parameters,
    sim: &Parameters,
) -> Result<bool, ConfigError> {
    if !(amaf.contains("trials.max_ticks") && sim.contains("dt_s")) {
        return Ok(false);
    }
    let ticks = amaf.get_u64("trials.max_ticks", 0)?;
    let dt_s = sim.get_f64("dt_s", 0.0)?;
    check_training_commitment(
        cfg.train_commitment_s()
            .map(|v| Sourced::new(v, loader::source_of(strategy, "commitment.train.max_s"))),
        Sourced::new(ticks, loader::source_of(amaf, "trials.max_ticks")),
        Sourced::new(dt_s, loader::source_of(sim, "dt_s")),
    )?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "eslas_strategy:
  ros__parameters:
    lockstep: true
    seed: 9
    theta_tv: 0.05
    state_dims: [\"goal.angle\", \"goal.distance\"]
    state_scales: [1, 2.0]
    commitment:
      max_s: 30.0
      lapse_restarts: false
      train:
        max_s: 45.0
    train_offer: until_skill
";

    fn load(text: &str) -> Result<StrategyConfig, ConfigError> {
        let p = Parameters::from_yaml_str("s.yaml", text, "/eslas_strategy").unwrap();
        config_from_parameters(&p)
    }

    fn error_with(from: &str, to: &str) -> String {
        let text = FILE.replace(from, to);
        assert_ne!(text, FILE, "{from}");
        load(&text).unwrap_err().to_string()
    }

    /// Asserts that [`error_with`]`(from, to)` contains every one of `parts`.
    #[track_caller]
    fn assert_error(from: &str, to: &str, parts: &[&str]) {
        eslas_runtime::test_support::assert_contains(&error_with(from, to), parts);
    }

    #[test]
    fn parameters_override_fields_and_keep_defaults() {
        let p = Parameters::from_yaml_str("s.yaml", FILE, "/eslas_strategy").unwrap();
        let c = config_from_parameters(&p).unwrap();
        assert_eq!(c.theta_tv, 0.05);
        assert_eq!(c.seed, 9);
        assert_eq!(c.state_dims, vec!["goal.angle", "goal.distance"]);
        assert_eq!(c.state_scales, vec![1.0, 2.0]);
        assert_eq!(c.beta_per_s, StrategyConfig::default().beta_per_s);
        assert_eq!(c.train_offer, crate::TrainOffer::UntilSkill);
        // every field of the commitment: (max_s, lapse_restarts, train.max_s)
        let commitment = c
            .commitment
            .as_ref()
            .map(|m| (m.max_s, m.lapse_restarts, m.train.as_ref().map(|t| t.max_s)));
        assert_eq!(commitment, Some((30.0, false, Some(45.0))));
        assert_eq!(c.train_commitment_s(), Some(45.0));
        // the node's own names are not the layer's: they stay for the node (or a warning)
        assert_eq!(p.unused(), vec!["lockstep"]);
        let c = load(&FILE.replace("      train:\n        max_s: 45.0\n", "      train: off\n"))
            .unwrap();
        assert_eq!(c.commitment.and_then(|c| c.train), None);
        let c = load(&FILE.replace("      max_s: 30.0\n      lapse_restarts: false\n      train:\n        max_s: 45.0\n", "").replace("    commitment:\n", "    commitment: off\n")).unwrap();
        assert_eq!(c.commitment, None);
    }

    #[test]
    fn wrong_types_and_ranges_name_the_parameter_its_line_and_what_is_allowed() {
        let e = error_with("theta_tv: 0.05", "theta_tv: x");
        assert_eq!(
            e,
            "parameter 'theta_tv' (s.yaml:5): found string \"x\"; allowed: a double"
        );
        assert_error("seed: 9", "seed: -1", &["'seed' (s.yaml:4)", "0.."]);
        assert_error(
            "train_offer: until_skill",
            "train_offer: bogus",
            &["'train_offer' (s.yaml:13)", "'always', 'until_skill'"],
        );
        assert_error(
            "        max_s: 45.0",
            "        max_s: -45.0",
            &["'commitment.train.max_s' (s.yaml:12)", "> 0"],
        );
        assert_error(
            "lapse_restarts: false",
            "lapse_restarts: 0",
            &["'commitment.lapse_restarts' (s.yaml:10)", "a bool"],
        );
        assert_error(
            "state_scales: [1, 2.0]",
            "state_scales: [1]",
            &["'state_scales' (s.yaml:7)"],
        );
    }

    fn at(line: usize) -> ParamSource {
        ParamSource {
            origin: "f.yaml".into(),
            line,
        }
    }

    #[test]
    fn the_training_commitment_must_exceed_the_longest_trial() {
        let check = |train: Option<f64>, ticks: u64, dt_s: f64| {
            check_training_commitment(
                train.map(|v| Sourced::new(v, at(3))),
                Sourced::new(ticks, at(7)),
                Sourced::new(dt_s, at(1)),
            )
        };
        check(Some(45.0), 400, 0.1).unwrap();
        check(None, 400, 0.1).unwrap();
        let e = check(Some(40.0), 400, 0.1).unwrap_err().to_string();
        assert_eq!(
            e,
            "parameters 'eslas_strategy: commitment.train.max_s' (f.yaml:3) and \
             'eslas_amaf: trials.max_ticks' (f.yaml:7) and 'eslas_sim: dt_s' (f.yaml:1): \
             the training commitment 40 s must exceed AMAF's longest trial, \
             trials.max_ticks x dt_s = 400 x 0.1 s = 40 s"
        );
        assert!(check(Some(45.0), 400, 0.2).is_err());
    }

    #[test]
    fn the_check_reads_the_other_sections_and_skips_an_absent_one() {
        let text = format!(
            "{FILE}eslas_amaf:\n  ros__parameters:\n    trials:\n      max_ticks: 500\n\
             eslas_sim:\n  ros__parameters:\n    dt_s: 0.1\n"
        );
        let of = |node| Parameters::from_yaml_str("s.yaml", &text, node).unwrap();
        let (strategy, amaf, sim) = (of("/eslas_strategy"), of("/eslas_amaf"), of("/eslas_sim"));
        let cfg = config_from_parameters(&strategy).unwrap();
        let e = check_training_commitment_of(&cfg, &strategy, &amaf, &sim)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'eslas_strategy: commitment.train.max_s' (s.yaml:12)")
                && e.contains("'eslas_amaf: trials.max_ticks' (s.yaml:17)")
                && e.contains("'eslas_sim: dt_s' (s.yaml:20)"),
            "{e}"
        );
        // no eslas_sim section (or no dt_s in it): nothing to check
        let none = Parameters::from_yaml_str("s.yaml", FILE, "/eslas_sim").unwrap();
        assert!(!check_training_commitment_of(&cfg, &strategy, &amaf, &none).unwrap());
        let text = text.replace("max_ticks: 500", "max_ticks: 400");
        let amaf = Parameters::from_yaml_str("s.yaml", &text, "/eslas_amaf").unwrap();
        assert!(check_training_commitment_of(&cfg, &strategy, &amaf, &sim).unwrap());
        // a wrong type is named
        let text = text.replace("max_ticks: 400", "max_ticks: long");
        let amaf = Parameters::from_yaml_str("s.yaml", &text, "/eslas_amaf").unwrap();
        let e = check_training_commitment_of(&cfg, &strategy, &amaf, &sim)
            .unwrap_err()
            .to_string();
        assert!(e.contains("trials.max_ticks"), "{e}");
    }

    #[test]
    fn an_unknown_name_is_unused_not_an_error() {
        let text = FILE.replace("    seed: 9\n", "    seed: 9\n    theta_tvv: 0.5\n");
        let p = Parameters::from_yaml_str("s.yaml", &text, "/eslas_strategy").unwrap();
        config_from_parameters(&p).unwrap();
        assert_eq!(p.unused(), vec!["lockstep", "theta_tvv"]);
    }
}
