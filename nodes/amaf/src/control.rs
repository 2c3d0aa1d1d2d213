//! Controls f_c(iv, av) -> R+ (paper IV-E.1).
//!
//! A control turns the value `iv` a property had when the action started and its current
//! value `av` into an error; fixing `iv` gives the error function f_e of a basic action.

use serde::{Deserialize, Serialize};

/// A control f_c (IV-E.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Control {
    /// "decrease": f_c(iv, av) = |av| (the control of the paper's Sec. V task).
    Decrease,
    /// "increase": f_c(iv, av) = 1 / (1 + |av|), inversely proportional to the magnitude,
    /// so minimising it increases |av| (IV-E.1, "inversely proportional").
    Increase,
    /// "change by delta": f_c(iv, av) = |iv + delta - av| (IV-E.1).
    ChangeBy(f64),
}

impl Control {
    /// The control's id as used in action ids and messages.
    pub fn id(&self) -> String {
        match self {
            Control::Decrease => "decrease".to_string(),
            Control::Increase => "increase".to_string(),
            Control::ChangeBy(_) => "change_by".to_string(),
        }
    }

    /// Parses a control id; `delta` is used for `change_by`. `None` for an unknown id.
    pub fn parse(s: &str, delta: f64) -> Option<Self> {
        match s {
            "decrease" => Some(Control::Decrease),
            "increase" => Some(Control::Increase),
            "change_by" | "change" => Some(Control::ChangeBy(delta)),
            _ => None,
        }
    }

    /// f_c(iv, av) >= 0. `angular` wraps the difference of `change_by` to (-pi, pi].
    pub fn error(&self, iv: f64, av: f64, angular: bool) -> f64 {
        match self {
            Control::Decrease => av.abs(),
            Control::Increase => 1.0 / (1.0 + av.abs()),
            Control::ChangeBy(d) => {
                let diff = iv + d - av;
                if angular {
                    wrap_angle(diff).abs()
                } else {
                    diff.abs()
                }
            }
        }
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !a.is_finite() {
        return a;
    }
    let mut x = a % TAU;
    if x > PI {
        x -= TAU;
    } else if x <= -PI {
        x += TAU;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controls_compute_their_errors() {
        assert_eq!(Control::Decrease.error(5.0, -2.0, false), 2.0);
        assert_eq!(Control::Decrease.error(5.0, 0.0, false), 0.0);
        // increase: error falls as |av| grows
        let c = Control::Increase;
        assert!(c.error(0.0, 3.0, false) < c.error(0.0, 1.0, false));
        assert_eq!(c.error(0.0, 0.0, false), 1.0);
        // change by delta: zero exactly at iv + delta
        let c = Control::ChangeBy(0.5);
        assert_eq!(c.error(1.0, 1.5, false), 0.0);
        assert!((c.error(1.0, 1.0, false) - 0.5).abs() < 1e-12);
        assert!((c.error(1.0, 2.5, false) - 1.0).abs() < 1e-12);
        // angular wrap: iv = 3.0, delta 0.5 -> target 3.5 = -2.78 rad
        let c = Control::ChangeBy(0.5);
        assert!(c.error(3.0, 3.5 - std::f64::consts::TAU, true) < 1e-12);
    }

    #[test]
    fn wrap() {
        assert!((wrap_angle(3.5) - (3.5 - std::f64::consts::TAU)).abs() < 1e-12);
        assert!((wrap_angle(-3.5) - (-3.5 + std::f64::consts::TAU)).abs() < 1e-12);
        assert_eq!(wrap_angle(0.3), 0.3);
    }
}
