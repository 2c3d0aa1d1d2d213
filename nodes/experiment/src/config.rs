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
