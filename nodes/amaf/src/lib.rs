//! ESLAS skill layer, AMAF (paper III-C, IV): learned basic and complex actions.
//!
//! The library core [`AmafCore`] has no DDS, no wall clock (except the optional
//! wall-time budget of free-running mode) and no threads; it is deterministic for a seed.
//! The node binary `eslas_amaf` moves its messages over DDS ([`node`], feature `node`,
//! default on; without it the crate builds without DDS).
//!
//! Modules, by the paper's names (IV-F):
//! - [`core`]: one tick through the modules, phase by phase;
//! - [`command`]: command tracking (the assignment, suspended actions) and status;
//! - [`interpreter`]: ACTION INTERPRETER (abstract action -> error function, status);
//! - [`policy`]: the decision policy (ERROR MINIMIZER decisions held, ineffective
//!   outputs blocked, exploration);
//! - [`learner`]: the learning modules' pass (inline, or on a worker thread);
//! - [`skills`]: the [`SkillSet`] trait and the learned skills;
//! - [`manager`]: ACTION MANAGER (creates and scores actions, decides maturity);
//! - [`prediction`]: PREDICTION MODEL MANAGER (models <P, M, p, f>, [`regress`] algorithms);
//! - [`minimizer`]: ERROR MINIMIZER (anytime search);
//! - [`behavior`]: BEHAVIOR MODEL MANAGER and BEHAVIOR EXECUTOR;
//! - [`log`]: CENTRAL LOG SYSTEM;
//! - [`action`], [`control`]: definitions, Eq. (24)-(26), controls f_c;
//! - [`template`]: complex-action templates, the ACTION MANAGER's declarations;
//! - [`persist`]: persistence; [`fig16`]: Fig. 16's rendering.
//!
//! A task brings its own skill set (e.g. the handcrafted skills of the paper's "manual"
//! condition, in the task's crate) through [`SkillSet`] and [`AmafCore::with_skill_set`];
//! its node binary runs `node::AmafNode` with it (`node::TaskSkills`).

#![warn(missing_docs)]

pub mod action;
pub mod behavior;
pub mod command;
pub mod config;
pub mod control;
pub mod core;
pub mod fig16;
pub mod interpreter;
pub mod learner;
pub mod log;
pub mod manager;
pub mod minimizer;
#[cfg(feature = "node")]
pub mod node;
pub mod persist;
pub mod policy;
pub mod prediction;
pub mod regress;
pub mod skills;
pub mod template;

pub use crate::config::{AmafConfig, SkillSource};
pub use crate::core::{AmafCore, AmafError, AmafOutput, BudgetMode, DecisionStats, Knowledge};
pub use crate::skills::{SkillContext, SkillSet};
