//! Node `eslas_amaf` (paper III-C, IV): the AMAF skill layer on DDS.
//!
//! Subscribes `perception` (Perception), `strategy_state` (StrategyState), `skill_command`
//! (SkillCommand); publishes `motor_effort` (MotorEffort), `skill_status` (SkillStatus),
//! `skill_catalog` (SkillCatalog, latched).
//!
//! Lockstep mode (`lockstep: true`): tick k is answered once Perception k and
//! StrategyState k are there, plus SkillCommand k when `StrategyState.command_tick == k`
//! (docs/interfaces.md); the ERROR MINIMIZER budget is counted in model evaluations, so a
//! seed reproduces the in-process run. Free-running: every perception is answered with
//! the latest command; the budget is wall time from the perception's arrival, and the
//! learning pass (model fitting) runs on a worker thread, so ticks go on being answered
//! while it runs.
//!
//! Parameters: section `eslas_amaf` of the parameter file (`--params-file`;
//! [`eslas_amaf::AmafConfig`]). Skills: `learned` only; a task's handcrafted skill set runs
//! in the task's binary (`AmafNode<Task>`, [`eslas_amaf::node::TaskSkills`]).
//! A bad parameter stops the node at start-up (exit code 1) with an error naming it.
//! Knowledge is restored from `persistence.path` (or its `.prev`: the newest checkpoint
//! every file of `knowledge_set` holds) at start (a corrupt file is set aside as
//! `<file>.corrupt-<UTC time>`, a mismatched set as `<file>.mismatch-<UTC time>`, and the
//! node refuses to start unless `start_fresh:=true`:
//! `eslas_runtime::layer_node::unusable_knowledge`), saved at every episode end
//! (`episode_clock`), in lockstep every `checkpoint_ticks` ticks (the same ticks as the
//! strategy), free-running every `persistence.interval_ticks`, and on shutdown
//! (`eslas_runtime::checkpoint`).
//!
//! The node is [`eslas_amaf::node::AmafNode`] on the layer-node driver
//! ([`eslas_runtime::layer_node`]).

#![warn(missing_docs)]

#[tokio::main(flavor = "current_thread")] // why: eslas_runtime::run_node's doc
async fn main() -> std::process::ExitCode {
    eslas_runtime::layer_node::run::<eslas_amaf::node::AmafNode>().await
}
