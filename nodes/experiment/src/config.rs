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

fn load_error(path: &str, layer: &'static str, m: &dyn std::fmt::Display) -> ConfigLoadError {
    ConfigLoadError {
        path: path.to_string(),
        layer,
        message: m.to_string(),
    }
}

/// The path as shown in errors, and the file's text.
fn read(path: &Path) -> Result<(String, String), ConfigLoadError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|x| load_error(&p, "file", &x))?;
    Ok((p, text))
}

/// Reads `path` (ROS 2 parameter YAML) into the four layer configurations; sections that
/// are missing keep their defaults.
pub fn load_layer_configs(path: &Path) -> Result<LayerConfigs, ConfigLoadError> {
    let (p, text) = read(path)?;
    let e = |layer: &'static str, m: &dyn std::fmt::Display| load_error(&p, layer, m);
    let world = eslas_sim::WorldConfig::from_ros_yaml(&text).map_err(|x| e("eslas_sim", &x))?;
    let mot_params = eslas_runtime::Parameters::from_yaml_str(&p, &text, "/eslas_motivation")
        .map_err(|x| e("eslas_motivation", &x))?;
    let motivation = eslas_motivation::driver::config_from_parameters(&mot_params)
        .map_err(|x| e("eslas_motivation", &x))?;
    // `lockstep` as the file says: EslasCores::new runs AMAF in lockstep whatever it is.
    let amaf = eslas_amaf::AmafConfig::from_yaml_str(&text, "eslas_amaf")
        .map_err(|x| e("eslas_amaf", &x))?;
    let strat_params = eslas_runtime::Parameters::from_yaml_str(&p, &text, "/eslas_strategy")
        .map_err(|x| e("eslas_strategy", &x))?;
    let strategy = eslas_strategy::params::config_from_parameters(&strat_params)
        .map_err(|x| e("eslas_strategy", &x))?;
    Ok(LayerConfigs {
        world,
        motivation,
        strategy,
        amaf,
    })
}

/// Parameters of the motivation and strategy sections of `path` that neither the layer's
/// configuration nor its node reads, as "section: parameter 'name' is not used" lines.
/// The nodes log these at start-up (`Node::warn_unused_params`); the in-process tools
/// print them, so a typo or a parameter the binary does not know yet (an old build) is
/// not silently ignored.
pub fn unused_parameters(path: &Path) -> Result<Vec<String>, ConfigLoadError> {
    let (p, text) = read(path)?;
    let e = |layer: &'static str, m: &dyn std::fmt::Display| load_error(&p, layer, m);
    let mut out = Vec::new();
    // (section, the names its node reads itself besides the layer configuration)
    let sections: [(&'static str, &[&str]); 2] = [
        ("eslas_motivation", &["lockstep"]),
        (
            "eslas_strategy",
            &["lockstep", "state_file", "save_period_s"],
        ),
    ];
    for (section, node_level) in sections {
        let params = eslas_runtime::Parameters::from_yaml_str(&p, &text, &format!("/{section}"))
            .map_err(|x| e(section, &x))?;
        let read = if section == "eslas_strategy" {
            eslas_strategy::params::config_from_parameters(&params).map(|_| ())
        } else {
            eslas_motivation::driver::config_from_parameters(&params)
                .map(|_| ())
                .map_err(|x| x.to_string())
        };
        read.map_err(|x| e(section, &x))?;
        out.extend(
            params
                .unused()
                .into_iter()
                .filter(|n| n != "use_sim_time" && !node_level.contains(&n.as_str()))
                .map(|n| format!("{section}: parameter '{n}' is not used")),
        );
    }
    Ok(out)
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
            unused_parameters(&ctf_yaml()).unwrap(),
            Vec::<String>::new()
        );
    }

    #[test]
    fn a_misspelt_parameter_is_named() {
        let text = std::fs::read_to_string(ctf_yaml())
            .unwrap()
            .replace("    train_optimism_visits:", "    train_optimism_visit:");
        let path = std::env::temp_dir().join(format!("eslas_unused_{}.yaml", std::process::id()));
        std::fs::write(&path, text).unwrap();
        let unused = unused_parameters(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(
            unused,
            vec!["eslas_strategy: parameter 'train_optimism_visit' is not used".to_string()]
        );
    }
}
