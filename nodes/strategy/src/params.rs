//! [`StrategyConfig`] from ROS 2 parameters with the project's one loader
//! ([`eslas_runtime::config`]): every field is the parameter of the same name, nested
//! structs with dots (`commitment.max_s`), enums by their snake_case names, `off` for
//! what can be off. The node and the in-process experiment runner read the node set's
//! parameter file through this one function, so both run the same strategy.

use crate::config::StrategyConfig;
use eslas_runtime::config::{self as loader, ConfigError};
use eslas_runtime::Parameters;

/// The defaults of [`StrategyConfig`] overridden by every parameter named like one of its
/// fields, checked ([`StrategyConfig::validate`]). Errors name the parameter, its file and
/// line, and what is allowed; names that are no field stay unread
/// ([`Parameters::unused`]).
pub fn config_from_parameters(p: &Parameters) -> Result<StrategyConfig, ConfigError> {
    let cfg: StrategyConfig = loader::load(p)?;
    cfg.validate()
        .map_err(|e| loader::locate(p, e.violation()))?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Commitment, TrainCommitment};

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
        assert_eq!(
            c.commitment,
            Some(Commitment {
                max_s: 30.0,
                lapse_restarts: false,
                train: Some(TrainCommitment { max_s: 45.0 }),
            })
        );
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
        let e = error_with("seed: 9", "seed: -1");
        assert!(e.contains("'seed' (s.yaml:4)") && e.contains("0.."), "{e}");
        let e = error_with("train_offer: until_skill", "train_offer: bogus");
        assert!(
            e.contains("'train_offer' (s.yaml:13)") && e.contains("'always', 'until_skill'"),
            "{e}"
        );
        let e = error_with("        max_s: 45.0", "        max_s: -45.0");
        assert!(
            e.contains("'commitment.train.max_s' (s.yaml:12)") && e.contains("> 0"),
            "{e}"
        );
        let e = error_with("lapse_restarts: false", "lapse_restarts: 0");
        assert!(
            e.contains("'commitment.lapse_restarts' (s.yaml:10)") && e.contains("a bool"),
            "{e}"
        );
        let e = error_with("state_scales: [1, 2.0]", "state_scales: [1]");
        assert!(e.contains("'state_scales' (s.yaml:7)"), "{e}");
    }

    #[test]
    fn an_unknown_name_is_unused_not_an_error() {
        let text = FILE.replace("    seed: 9\n", "    seed: 9\n    theta_tvv: 0.5\n");
        let p = Parameters::from_yaml_str("s.yaml", &text, "/eslas_strategy").unwrap();
        config_from_parameters(&p).unwrap();
        assert_eq!(p.unused(), vec!["lockstep", "theta_tvv"]);
    }
}
