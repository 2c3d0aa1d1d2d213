//! The strategy's raw state o (Eq. (2), (14)): a configured list of (object, property) pairs
//! read from a Perception, each divided by its scale (the reading guide: "normalise each
//! dimension by a configured scale"). No default: the task names them (Sec. V's are in
//! eslas_ctf).

use eslas_msgs::Perception;
use thiserror::Error;

/// Error reading a state from a Perception.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StateError {
    /// A configured (object, property) pair is not in the perception.
    #[error("perception tick {tick}: `{object}.{property}` missing")]
    Missing {
        /// Tick of the perception.
        tick: u64,
        /// Object id.
        object: String,
        /// Property id.
        property: String,
    },
    /// A value is NaN or infinite.
    #[error("perception tick {tick}: `{object}.{property}` = {value} is not finite")]
    NotFinite {
        /// Tick of the perception.
        tick: u64,
        /// Object id.
        object: String,
        /// Property id.
        property: String,
        /// The value.
        value: f64,
    },
    /// An entry of the configuration is not `object.property`.
    #[error("state dimension `{0}` is not `object.property`")]
    BadName(String),
    /// Dimension and scale lists differ in length, or a scale is not > 0.
    #[error("state: {0}")]
    BadScales(String),
}

/// One state dimension: `object.property` divided by `scale`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateDim {
    /// Object id, e.g. `robot`.
    pub object: String,
    /// Property id, e.g. `angle`.
    pub property: String,
    /// Scale the raw value is divided by.
    pub scale: f64,
}

/// The configured state space.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpec {
    dims: Vec<StateDim>,
}

impl StateSpec {
    /// From `object.property` names and scales.
    pub fn new(names: &[String], scales: &[f64]) -> Result<Self, StateError> {
        if names.len() != scales.len() {
            return Err(StateError::BadScales(format!(
                "{} dimensions but {} scales",
                names.len(),
                scales.len()
            )));
        }
        let mut dims = Vec::with_capacity(names.len());
        for (n, s) in names.iter().zip(scales) {
            let (o, p) = n
                .split_once('.')
                .filter(|(o, p)| !o.is_empty() && !p.is_empty())
                .ok_or_else(|| StateError::BadName(n.clone()))?;
            if !(s.is_finite() && *s > 0.0) {
                return Err(StateError::BadScales(format!(
                    "scale {s} of `{n}` is not > 0"
                )));
            }
            dims.push(StateDim {
                object: o.to_string(),
                property: p.to_string(),
                scale: *s,
            });
        }
        Ok(Self { dims })
    }

    /// Number of dimensions d.
    pub fn len(&self) -> usize {
        self.dims.len()
    }

    /// True when there are no dimensions.
    pub fn is_empty(&self) -> bool {
        self.dims.is_empty()
    }

    /// The dimensions.
    pub fn dims(&self) -> &[StateDim] {
        &self.dims
    }

    /// The scaled state o / scale read from a perception (the o of Eq. (2)).
    pub fn read(&self, p: &Perception) -> Result<Vec<f64>, StateError> {
        let mut out = Vec::with_capacity(self.dims.len());
        for d in &self.dims {
            let v = p
                .get(&d.object, &d.property)
                .ok_or_else(|| StateError::Missing {
                    tick: p.tick,
                    object: d.object.clone(),
                    property: d.property.clone(),
                })?;
            if !v.is_finite() {
                return Err(StateError::NotFinite {
                    tick: p.tick,
                    object: d.object.clone(),
                    property: d.property.clone(),
                    value: v,
                });
            }
            out.push(v / d.scale);
        }
        Ok(out)
    }

    /// Raw (unscaled) values of a scaled state.
    pub fn unscale(&self, scaled: &[f64]) -> Vec<f64> {
        scaled
            .iter()
            .zip(&self.dims)
            .map(|(v, d)| v * d.scale)
            .collect()
    }
}

/// Euclidean distance of two scaled states: d(o_t1, o_t2) of the state heuristic.
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::PerceptionTuple;

    fn spec() -> StateSpec {
        StateSpec::new(&["goal.angle".into(), "goal.distance".into()], &[2.0, 10.0]).unwrap()
    }

    #[test]
    fn reads_and_scales() {
        let p = Perception {
            tick: 3,
            tuples: vec![
                PerceptionTuple::new("goal", "distance", 5.0),
                PerceptionTuple::new("goal", "angle", 1.0),
            ],
            ..Default::default()
        };
        assert_eq!(spec().read(&p).unwrap(), vec![0.5, 0.5]);
        assert_eq!(spec().unscale(&[0.5, 0.5]), vec![1.0, 5.0]);
    }

    #[test]
    fn missing_and_nan_are_errors_naming_the_pair() {
        let p = Perception {
            tick: 7,
            tuples: vec![PerceptionTuple::new("goal", "angle", f64::NAN)],
            ..Default::default()
        };
        let e = spec().read(&p).unwrap_err();
        assert!(matches!(e, StateError::NotFinite { .. }));
        assert!(e.to_string().contains("goal.angle"));
        let p = Perception {
            tick: 7,
            tuples: vec![PerceptionTuple::new("goal", "angle", 0.0)],
            ..Default::default()
        };
        assert!(spec()
            .read(&p)
            .unwrap_err()
            .to_string()
            .contains("goal.distance"));
    }

    #[test]
    fn bad_specs() {
        assert!(StateSpec::new(&["goal".into()], &[1.0]).is_err());
        assert!(StateSpec::new(&["a.b".into()], &[0.0]).is_err());
        assert!(StateSpec::new(&["a.b".into()], &[]).is_err());
    }

    #[test]
    fn euclidean_distance() {
        assert!((distance(&[0.0, 0.0], &[3.0, 4.0]) - 5.0).abs() < 1e-12);
    }
}
