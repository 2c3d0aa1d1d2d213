//! Loading every layer's configuration from the node set's ROS 2 parameter file
//! (config/ctf.yaml), so that the in-process run uses exactly what the nodes use.

use crate::pipeline::LayerConfigs;
use std::path::Path;

/// Error loading the layer configurations.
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

/// [`load_layer_configs`], and the parameters of the motivation, strategy and AMAF sections
/// that neither the layer's configuration nor its node reads, as "section: parameter 'name' is
/// not used" lines. The nodes log these at start-up (`Node::warn_unused_params`); the
/// in-process tools print them, so a typo or a parameter the binary does not know yet (an
/// old build) is not silently ignored.
pub fn load_layer_configs_checked(
    path: &Path,
) -> Result<(LayerConfigs, Vec<String>), ConfigLoadError> {
    let p = path.display().to_string();
    let e = |layer: &'static str, m: &dyn std::fmt::Display| ConfigLoadError {
        path: p.clone(),
        layer,
        message: m.to_string(),
    };
    let text = std::fs::read_to_string(path).map_err(|x| e("file", &x))?;
    let world = eslas_sim::WorldConfig::from_ros_yaml(&text).map_err(|x| e("eslas_sim", &x))?;
    let mot_params = eslas_runtime::Parameters::from_yaml_str(&p, &text, "/eslas_motivation")
        .map_err(|x| e("eslas_motivation", &x))?;
    let motivation = eslas_motivation::driver::config_from_parameters(&mot_params)
        .map_err(|x| e("eslas_motivation", &x))?;
    // `lockstep` as the file says: EslasCores::new runs AMAF in lockstep whatever it is.
    let (amaf, amaf_unknown) = eslas_amaf::AmafConfig::from_yaml_str_checked(&text, "eslas_amaf")
        .map_err(|x| e("eslas_amaf", &x))?;
    let strat_params = eslas_runtime::Parameters::from_yaml_str(&p, &text, "/eslas_strategy")
        .map_err(|x| e("eslas_strategy", &x))?;
    let strategy = eslas_strategy::params::config_from_parameters(&strat_params)
        .map_err(|x| e("eslas_strategy", &x))?;
    // the names each node reads itself, besides its layer's configuration
    let mut unused = unused_lines("eslas_motivation", &mot_params, &["lockstep"]);
    unused.extend(unused_lines(
        "eslas_strategy",
        &strat_params,
        &["lockstep", "state_file", "save_period_s"],
    ));
    unused.extend(
        amaf_unknown
            .into_iter()
            .map(|n| format!("eslas_amaf: parameter '{n}' is not used")),
    );
    let cfg = LayerConfigs {
        world,
        motivation,
        strategy,
        amaf,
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

    #[test]
    fn a_misspelt_parameter_is_named() {
        assert_eq!(
            unused_with("    train_optimism_visits:", "    train_optimism_visit:"),
            ["eslas_strategy: parameter 'train_optimism_visit' is not used"]
        );
        assert_eq!(
            unused_with("    explore_ticks:", "    explore_tick:"),
            ["eslas_amaf: parameter 'explore_tick' is not used"]
        );
    }
}
