//! The drive configuration from ROS 2 parameters ([`eslas_runtime::Parameters`], the
//! DDS-free part of the runtime), as the node and the in-process experiment read it.

use eslas_runtime::config::ConfigError;
use eslas_runtime::Parameters;

use crate::config::MotivationConfig;

/// The drive configuration from the node's ROS 2 parameters
/// ([`MotivationConfig::from_parameters`]); only the parameters it declares are read (and
/// so marked used).
pub fn config_from_parameters(params: &Parameters) -> Result<MotivationConfig, ConfigError> {
    MotivationConfig::from_parameters(params)
}
