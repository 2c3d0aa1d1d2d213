//! Capture-The-Flag (CTF) task knowledge for ESLAS (paper Sec. V): everything the general
//! layers (motivation, strategy, AMAF) must not know about the task.
//!
//! - [`motivation`], [`strategy`]: the CTF drive and state, the defaults of code that builds
//!   the layers without `config/ctf.yaml` (the in-process runner, tests); the node set reads
//!   the same values from that file.
//! - [`push`]: the one push controller, shared by the handcrafted skills and the oracle.
//! - [`handcrafted`]: the handcrafted skill set of the paper's "manual" condition (an
//!   [`eslas_amaf::SkillSet`]; settings `handcrafted.*` of the `eslas_amaf` section), run
//!   by the experiment's `manual` condition and by the node binary `eslas_amaf_ctf`.
//! - [`oracle`]: that controller on ground truth, with the walls and several pucks (the
//!   experiment's `oracle` condition), and its delivery rate over seeds.

#![warn(missing_docs)]

pub mod handcrafted;
pub mod motivation;
pub mod oracle;
pub mod push;
pub mod strategy;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ctf_defaults_are_valid() {
        motivation::config().validate().unwrap();
        strategy::config().validate().unwrap();
    }
}
