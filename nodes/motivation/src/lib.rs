//! ESLAS motivation layer (paper III-A): drives, well-being and reward.
//!
//! The designer "programs" ESLAS through drives (Fig. 2, 3). Each drive mu_i >= 0 (Eq. 1)
//! measures how far one of the designer's objectives is from accomplished and is moved by an excitation
//! expression over perceived properties and internal state ([`expression`]). Every tick
//! [`MotivationCore::process`] turns a [`eslas_msgs::Perception`] into a
//! [`eslas_msgs::Motivation`]: each drive's mu, threshold mu_theta, d(mu)/dt and the reward
//! -d(mu)/dt split by Eq. (4) into a lump sum r or a rate rho ([`split_reward`]), the
//! selected drive (largest max(0, mu_i - mu_theta_i), [`select_drive`]) and the well-being
//! (the norm of mu, Fig. 2, [`wellbeing`]).
//!
//! The layer knows no task: a task's drives come from its parameters
//! ([`MotivationConfig::from_parameters`]) or from a task crate.
//! The library has no DDS, no wall clock and no threads; the node binary
//! `eslas_motivation` wraps it ([`node`], feature `node`, default on; without it the
//! crate builds without DDS).

#![warn(missing_docs)]

pub mod config;
pub mod core;
pub mod driver;
pub mod expression;
#[cfg(feature = "node")]
pub mod node;
pub mod reward;

pub use crate::config::{
    ConfigError, DriveConfig, DriveMode, MissingPolicy, MotivationConfig, DEFAULT_RHO_THETA,
};
pub use crate::core::{MotivationCore, MotivationWarning};
pub use crate::expression::{Expression, ExpressionError};
pub use crate::reward::{select_drive, split_reward, wellbeing};
