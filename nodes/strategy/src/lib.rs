//! ESLAS strategy layer (paper III-B): adaptive regions and SMDP reinforcement learning
//! with prioritized sweeping.
//!
//! The library core has no DDS, no wall clock and no threads; it is deterministic for a
//! seed. Entry point: [`StrategyCore::process`]. Modules, one per item of the paper:
//!
//! | module | paper |
//! |---|---|
//! | [`config`] | every threshold of III-B as a parameter (defaults: Sec. V) |
//! | [`state`] | the state o: configured (object, property) pairs, scaled |
//! | [`interaction`] | interactions (Eq. (14)) and the heuristics that end them |
//! | [`regions`] | regions by nearest neighbour over stored states (k-d tree) |
//! | [`model`] | the SMDP model: n, gamma-hat (Eq. (12)), lambda, sigma_r, sigma_rho, R-hat (Eq. (13)), P |
//! | [`values`] | V and pi by Eq. (9), (10), prioritized sweeping |
//! | [`heuristics`] | transition (Eq. (15)-(18)), failure (Eq. (19)), reward (Eq. (20)), simplification (Eq. (21)-(23)) |
//! | [`exploration`] | optimism (Moore & Atkeson), decaying epsilon-greedy, or an optimistic prior |
//! | [`strategy`] | one drive's strategy: experience + regions + model + values, kept consistent |
//! | [`core`] | [`StrategyCore`]: messages in, messages out |
//! | [`persist`] | versioned, atomic save and restore |
//! | [`inspect`] | text table (and PNG) of regions and policy of a saved state |
//! | `node` | the ROS 2 node (feature `node`, default on; without it no DDS) |

#![warn(missing_docs)]

pub mod config;
pub mod core;
pub mod exploration;
pub mod heuristics;
pub mod inspect;
pub mod interaction;
pub mod model;
#[cfg(feature = "node")]
pub mod node;
pub mod params;
pub mod persist;
pub mod regions;
pub mod state;
pub mod strategy;
pub mod values;

pub use crate::config::{
    ConfigError, Epsilon, ExplorationKind, Merge, Optimism, Split, StrategyConfig, TieOrder,
    TrainOffer,
};
pub use crate::core::{
    ActionDef, CoreError, StrategyCore, StrategyInput, StrategyOutput, StrategyWarning,
};

pub use crate::persist::{load, load_or_new, save, PersistError};
pub use crate::strategy::{Adaptation, AdaptationCounts, AdaptationEvent, Strategy};
