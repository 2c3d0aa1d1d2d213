//! The strategy layer's CTF state (paper Sec. V).

use eslas_strategy::StrategyConfig;

/// The state o (Sec. V): (alpha_g, d_g, alpha_q, d_q).
pub const STATE_DIMS: [&str; 4] = [
    "goal.angle",
    "goal.distance",
    "puck0.angle",
    "puck0.distance",
];

/// Each state dimension's scale (rad, m): an angle of pi weighs as much as 10 m.
pub const STATE_SCALES: [f64; 4] = [std::f64::consts::PI, 10.0, std::f64::consts::PI, 10.0];

/// The strategy layer's defaults with the CTF state.
pub fn config() -> StrategyConfig {
    StrategyConfig {
        state_dims: STATE_DIMS.iter().map(|s| s.to_string()).collect(),
        state_scales: STATE_SCALES.to_vec(),
        ..StrategyConfig::default()
    }
}
