//! [`StrategyConfig`] from ROS 2 parameters: every field of the configuration can be set
//! by a parameter of the same name (the node and the in-process experiment runner read
//! config/ctf.yaml through this one function, so both run the same strategy).

use crate::config::StrategyConfig;
use eslas_runtime::Parameters;
use serde_json::Value;

/// The defaults of [`StrategyConfig`] overridden by every parameter named like one of its
/// fields (`theta_tv`, `state_dims`, `exploration`, ...). Errors name the parameter.
pub fn config_from_parameters(p: &Parameters) -> Result<StrategyConfig, String> {
    let defaults = serde_json::to_value(StrategyConfig::default()).map_err(|e| e.to_string())?;
    let Value::Object(mut fields) = defaults else {
        return Err("strategy configuration does not serialise as a map".into());
    };
    for (name, slot) in fields.iter_mut() {
        if !p.contains(name) {
            continue;
        }
        let e = |x: eslas_runtime::ParamError| x.to_string();
        *slot = match slot {
            Value::Bool(b) => Value::from(p.get_bool(name, *b).map_err(e)?),
            Value::Number(n) if n.is_u64() || n.is_i64() => {
                let v = p.get_i64(name, n.as_i64().unwrap_or(0)).map_err(e)?;
                if v < 0 {
                    return Err(format!("parameter '{name}' must be >= 0, found {v}"));
                }
                Value::from(v)
            }
            Value::Number(n) => Value::from(p.get_f64(name, n.as_f64().unwrap_or(0.0)).map_err(e)?),
            Value::String(s) => Value::from(p.get_string(name, s).map_err(e)?),
            Value::Array(a) if a.first().is_some_and(Value::is_string) => {
                Value::from(p.get_string_list(name, &[]).map_err(e)?)
            }
            Value::Array(_) => Value::from(p.get_f64_list(name, &[]).map_err(e)?),
            other => {
                return Err(format!(
                    "parameter '{name}': cannot set a field of shape {other}"
                ))
            }
        };
    }
    let cfg: StrategyConfig = serde_json::from_value(Value::Object(fields))
        .map_err(|e| format!("strategy parameters: {e}"))?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_runtime::ParamValue;

    #[test]
    fn parameters_override_fields_and_keep_defaults() {
        let p = Parameters::from_pairs(vec![
            ("theta_tv".into(), ParamValue::Double(0.05)),
            ("seed".into(), ParamValue::Integer(9)),
            (
                "state_dims".into(),
                ParamValue::StringArray(vec!["goal.angle".into(), "goal.distance".into()]),
            ),
            (
                "state_scales".into(),
                ParamValue::DoubleArray(vec![1.0, 2.0]),
            ),
            ("lockstep".into(), ParamValue::Bool(true)),
        ]);
        let c = config_from_parameters(&p).unwrap();
        assert_eq!(c.theta_tv, 0.05);
        assert_eq!(c.seed, 9);
        assert_eq!(c.state_dims, vec!["goal.angle", "goal.distance"]);
        assert_eq!(c.state_scales, vec![1.0, 2.0]);
        assert_eq!(c.beta_per_s, StrategyConfig::default().beta_per_s);
    }

    #[test]
    fn wrong_types_name_the_parameter() {
        let p = Parameters::from_pairs(vec![("theta_tv".into(), ParamValue::String("x".into()))]);
        assert!(config_from_parameters(&p).unwrap_err().contains("theta_tv"));
        let p = Parameters::from_pairs(vec![("seed".into(), ParamValue::Integer(-1))]);
        assert!(config_from_parameters(&p).unwrap_err().contains("seed"));
        let p = Parameters::from_pairs(vec![(
            "exploration".into(),
            ParamValue::String("bogus".into()),
        )]);
        assert!(config_from_parameters(&p).is_err());
    }
}
