//! The drive configuration from ROS 2 parameters ([`eslas_runtime::Parameters`], the
//! DDS-free part of the runtime), as the node and the in-process experiment read it.

use eslas_runtime::yaml::MarkedYaml;
use eslas_runtime::Parameters;

use crate::config::{ConfigError, MotivationConfig, ParamValue};

/// The drive configuration from the node's ROS 2 parameters (see [`crate::config`]); only
/// the parameters it names are read (and so marked used).
pub fn config_from_parameters(params: &Parameters) -> Result<MotivationConfig, ConfigError> {
    MotivationConfig::from_lookup(|name| params.get(name).map(|p| param_from_runtime(&p.value)))
}

/// The runtime's parameter value as the config reader's; an empty YAML list (untyped) is
/// an empty `string[]`.
pub fn param_from_runtime(v: &eslas_runtime::ParamValue) -> ParamValue {
    use eslas_runtime::ParamValue as R;
    match v {
        R::Bool(b) => ParamValue::Bool(*b),
        R::Integer(i) => ParamValue::Integer(*i),
        R::Double(d) => ParamValue::Double(*d),
        R::String(s) => ParamValue::String(s.clone()),
        R::BoolArray(a) => ParamValue::BoolArray(a.clone()),
        R::IntegerArray(a) => ParamValue::IntegerArray(a.clone()),
        R::DoubleArray(a) => ParamValue::DoubleArray(a.clone()),
        R::StringArray(a) => ParamValue::StringArray(a.clone()),
        R::Other(MarkedYaml::Seq { items, .. }) if items.is_empty() => {
            ParamValue::StringArray(Vec::new())
        }
        other => ParamValue::Unsupported(other.type_name().to_string()),
    }
}
