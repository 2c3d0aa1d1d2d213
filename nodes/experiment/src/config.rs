//! Loading every layer's configuration from the node set's ROS 2 parameter file
//! (config/ctf.yaml), so that the in-process run uses exactly what the nodes use.

use crate::pipeline::LayerConfigs;
use eslas_strategy::params::{check_training_commitment, Sourced};
use std::path::Path;

/// Error loading the layer configurations (the message names the parameter, its file and
/// line, and what is allowed).
#[derive(Debug, thiserror::Error)]
#[error("{path}: {layer}: {message}")]
pub struct ConfigLoadError {
    /// The parameter file.
    pub path: String,
    /// The layer whose section failed.
    pub layer: &'static str,
    /// What went wrong.
    pub message: String,
}

/// Reads `path` (ROS 2 parameter YAML) into the four layer configurations; sections that
/// are missing keep their defaults.
pub fn load_layer_configs(path: &Path) -> Result<LayerConfigs, ConfigLoadError> {
    load_layer_configs_checked(path).map(|(cfg, _)| cfg)
}

/// [`load_layer_configs`], and the parameters of the sim, motivation, strategy and AMAF sections
/// that neither the layer's configuration nor its node reads, as "section: parameter 'name' is
/// not used" lines. The nodes log these at start-up (`Node::warn_unused_params`); the
/// in-process tools print them, so a typo or a parameter the binary does not know yet (an
/// old build) is not silently ignored.
pub fn load_layer_configs_checked(
    path: &Path,
) -> Result<(LayerConfigs, Vec<String>), ConfigLoadError> {
    load_layer_configs_layered(&[path])
}

/// [`load_layer_configs_checked`] of several parameter files applied in order, as ROS 2
/// applies several `--params-file`: a parameter a later file sets replaces the earlier
/// value (config/variants/*.yaml set only what their world changes, on top of
/// config/ctf.yaml). Errors name the file of the offending parameter.
pub fn load_layer_configs_layered(
    paths: &[&Path],
) -> Result<(LayerConfigs, Vec<String>), ConfigLoadError> {
    let p = paths
        .iter()
        .map(|x| x.display().to_string())
        .collect::<Vec<_>>()
        .join(" + ");
    let e = |layer: &'static str, m: &dyn std::fmt::Display| ConfigLoadError {
        path: p.clone(),
        layer,
        message: m.to_string(),
    };
    let mut rules = Vec::with_capacity(paths.len());
    for path in paths {
        let file = eslas_runtime::params::ParamFile::load(path).map_err(|x| e("file", &x))?;
        rules.push(eslas_runtime::params::ParamRule::File(file));
    }
    let section =
        |node: &str| eslas_runtime::Parameters::resolve(&rules, &format!("/{node}"), node);
    let sim_params = section("eslas_sim");
    let world =
        eslas_sim::WorldConfig::from_parameters(&sim_params).map_err(|x| e("eslas_sim", &x))?;
    // the node's own settings: checked as the node checks them, and not "unused"
    eslas_sim::SimNodeConfig::from_parameters(&sim_params).map_err(|x| e("eslas_sim", &x))?;
    let mot_params = section("eslas_motivation");
    let motivation = eslas_motivation::driver::config_from_parameters(&mot_params)
        .map_err(|x| e("eslas_motivation", &x))?;
    // `lockstep` as the file says: EslasCores::new runs AMAF in lockstep whatever it is.
    let amaf_params = section("eslas_amaf");
    let amaf =
        eslas_amaf::AmafConfig::from_parameters(&amaf_params).map_err(|x| e("eslas_amaf", &x))?;
    // the task's part of the section: the handcrafted skills' `handcrafted.*`
    let handcrafted = eslas_ctf::handcrafted::AmafSection::load(&amaf_params)
        .map_err(|x| e("eslas_amaf", &x))?
        .handcrafted;
    let strat_params = section("eslas_strategy");
    let strategy = eslas_strategy::params::config_from_parameters(&strat_params)
        .map_err(|x| e("eslas_strategy", &x))?;
    // the names each node reads itself, besides its layer's configuration
    let mut unused = unused_lines("eslas_sim", &sim_params, &[]);
    unused.extend(unused_lines("eslas_motivation", &mot_params, &["lockstep"]));
    unused.extend(unused_lines(
        "eslas_strategy",
        &strat_params,
        &["lockstep", "state_file", "save_period_s"],
    ));
    unused.extend(unused_lines("eslas_amaf", &amaf_params, &[]));
    // The check across layers (the strategy node makes it too).
    check_training_commitment(
        strategy.train_commitment_s().map(|v| {
            Sourced::new(
                v,
                eslas_runtime::config::source_of(&strat_params, "commitment.train.max_s"),
            )
        }),
        Sourced::new(
            amaf.trials.max_ticks,
            eslas_runtime::config::source_of(&amaf_params, "trials.max_ticks"),
        ),
        Sourced::new(
            world.dt_s,
            eslas_runtime::config::source_of(&sim_params, "dt_s"),
        ),
    )
    .map_err(|x| e("eslas_strategy", &x))?;
    let cfg = LayerConfigs {
        world,
        motivation,
        strategy,
        amaf,
        handcrafted,
    };
    Ok((cfg, unused))
}

/// The parameters of `params` never read, other than `use_sim_time` and `node_level`.
fn unused_lines(
    section: &str,
    params: &eslas_runtime::Parameters,
    node_level: &[&str],
) -> Vec<String> {
    params
        .unused()
        .into_iter()
        .filter(|n| n != "use_sim_time" && !node_level.contains(&n.as_str()))
        .map(|n| format!("{section}: parameter '{n}' is not used"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctf_yaml() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/ctf.yaml")
    }

    #[test]
    fn the_node_sets_file_has_no_unused_parameters() {
        assert_eq!(
            load_layer_configs_checked(&ctf_yaml()).unwrap().1,
            Vec::<String>::new()
        );
    }

    /// The unused-parameter lines of config/ctf.yaml with `from` replaced by `to`.
    fn unused_with(from: &str, to: &str) -> Vec<String> {
        let text = std::fs::read_to_string(ctf_yaml())
            .unwrap()
            .replace(from, to);
        let path = std::env::temp_dir().join(format!(
            "eslas_unused_{}_{}.yaml",
            std::process::id(),
            to.trim().trim_end_matches(':')
        ));
        std::fs::write(&path, text).unwrap();
        let unused = load_layer_configs_checked(&path).unwrap().1;
        let _ = std::fs::remove_file(&path);
        unused
    }

    /// The load error of config/ctf.yaml with `from` replaced by `to`.
    fn error_with(from: &str, to: &str) -> String {
        let text = std::fs::read_to_string(ctf_yaml()).unwrap();
        assert!(text.contains(from), "{from}");
        let path = std::env::temp_dir().join(format!(
            "eslas_error_{}_{}.yaml",
            std::process::id(),
            to.len()
        ));
        std::fs::write(&path, text.replace(from, to)).unwrap();
        let e = load_layer_configs(&path).unwrap_err().to_string();
        let _ = std::fs::remove_file(&path);
        e
    }

    #[test]
    fn the_training_commitment_must_exceed_amafs_longest_trial() {
        let e = error_with("        max_s: 45.0 ", "        max_s: 40.0 ");
        assert!(
            e.contains("'eslas_strategy: commitment.train.max_s' (")
                && e.contains("'eslas_amaf: trials.max_ticks' (")
                && e.contains("'eslas_sim: dt_s' (")
                && e.contains("400 x 0.1 s = 40 s"),
            "{e}"
        );
        let line = |needle: &str| {
            std::fs::read_to_string(ctf_yaml())
                .unwrap()
                .lines()
                .position(|l| l.trim_start().starts_with(needle))
                .unwrap()
                + 1
        };
        assert!(
            e.contains(&format!(".yaml:{})", line("max_ticks: 400"))),
            "{e}"
        );
        assert!(e.contains(&format!(".yaml:{})", line("dt_s:"))), "{e}");
        // a longer AMAF trial or a longer tick makes the file's 45 s too short as well
        assert!(error_with("      max_ticks: 400 ", "      max_ticks: 450 ").contains("45 s"));
        // the file as it is passes; without a training commitment there is nothing to check
        load_layer_configs_checked(&ctf_yaml()).unwrap();
        let text = std::fs::read_to_string(ctf_yaml())
            .unwrap()
            .replace("      max_ticks: 400 ", "      max_ticks: 450 ")
            .replace(
                "      train:                   #",
                "      train: off               #",
            )
            .replace("        max_s: 45.0 ", "        # ");
        let path = std::env::temp_dir().join(format!("eslas_no_train_{}.yaml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let loaded = load_layer_configs(&path);
        let _ = std::fs::remove_file(&path);
        let cfg = loaded.unwrap();
        assert_eq!(cfg.amaf.trials.max_ticks, 450);
        assert_eq!(cfg.strategy.train_commitment_s(), None);
    }

    #[test]
    fn a_bad_strategy_or_motivation_parameter_stops_the_load() {
        let e = error_with("    theta_tv: 0.2 ", "    theta_tv: high ");
        assert!(
            e.contains("eslas_strategy") && e.contains("'theta_tv'") && e.contains("a double"),
            "{e}"
        );
        let e = error_with("        threshold: 0.0 ", "        threshold: -1.0 ");
        assert!(
            e.contains("eslas_motivation") && e.contains("'drive.capture_flag.threshold'"),
            "{e}"
        );
    }

    #[test]
    fn a_bad_sim_parameter_stops_the_load() {
        let e = error_with(
            "    robot_start_random: false",
            "    robot_start_random: no",
        );
        assert!(
            e.contains("eslas_sim") && e.contains("'robot_start_random'") && e.contains("a bool"),
            "{e}"
        );
        let e = error_with("    dt_s: 0.1 ", "    dt_s: -0.1 ");
        assert!(e.contains("'dt_s'") && e.contains("> 0"), "{e}");
    }

    #[test]
    fn a_misspelt_parameter_is_named() {
        assert_eq!(
            unused_with("    puck_count:", "    puck_counts:"),
            ["eslas_sim: parameter 'puck_counts' is not used"]
        );
        assert_eq!(
            unused_with("      train_visits:", "      train_visit:"),
            ["eslas_strategy: parameter 'optimism.train_visit' is not used"]
        );
        assert_eq!(
            unused_with("      duration_ticks:", "      duration_tick:"),
            ["eslas_amaf: parameter 'exploration.duration_tick' is not used"]
        );
        assert_eq!(
            unused_with("        ticks: 150", "        tick: 150"),
            ["eslas_amaf: parameter 'handcrafted.stall.tick' is not used"]
        );
    }

    #[test]
    fn a_bad_handcrafted_parameter_stops_the_load() {
        let e = error_with("        ticks: 150", "        ticks: 0");
        assert!(
            e.contains("eslas_amaf")
                && e.contains("'handcrafted.stall.ticks'")
                && e.contains(".yaml:")
                && e.contains(">= 1"),
            "{e}"
        );
    }
}
