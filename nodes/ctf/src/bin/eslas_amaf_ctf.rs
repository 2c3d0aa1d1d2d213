//! Node `eslas_amaf` for the Capture-The-Flag task: the AMAF skill layer
//! ([`eslas_amaf::node::AmafNode`]) with the CTF task's skill set. With `skills: learned`
//! it is the generic `eslas_amaf`; with `skills: handcrafted` (the paper's "manual"
//! condition) it serves [`eslas_ctf::handcrafted::HandcraftedSkills`], configured by the
//! `handcrafted.*` parameters of the same section.
//!
//! The node name is `eslas_amaf`, so its parameter section (`eslas_amaf` of
//! `config/ctf.yaml`), topics and behaviour are those of the generic binary (see its docs:
//! `nodes/amaf/src/bin/eslas_amaf.rs`). A bad parameter, AMAF's or `handcrafted.*`, stops
//! the node at start-up (exit code 1) with an error naming it, its file and line.

#![warn(missing_docs)]

#[tokio::main(flavor = "current_thread")] // why: eslas_runtime::run_node's doc
async fn main() -> std::process::ExitCode {
    eslas_runtime::layer_node::run::<
        eslas_amaf::node::AmafNode<eslas_ctf::handcrafted::AmafSection>,
    >()
    .await
}
