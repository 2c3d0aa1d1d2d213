//! Capture-The-Flag (CTF) task knowledge for ESLAS (paper Sec. V): what the general layers
//! (motivation, strategy, AMAF) must not know about the task.
//!
//! - [`push`]: the one push controller, shared by the handcrafted skills and the oracle.
//! - [`oracle`]: that controller on ground truth, with the walls and several pucks (the
//!   experiment's `oracle` condition), and its delivery rate over seeds.

#![warn(missing_docs)]

pub mod oracle;
pub mod push;
