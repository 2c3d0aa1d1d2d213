//! Capture-The-Flag (CTF) task knowledge for ESLAS (paper Sec. V): what the general layers
//! (motivation, strategy, AMAF) must not know about the task.
//!
//! - [`push`]: the one push controller, shared by the handcrafted skills and the oracle.

#![warn(missing_docs)]

pub mod push;
