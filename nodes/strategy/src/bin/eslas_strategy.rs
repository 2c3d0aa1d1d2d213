//! Node `eslas_strategy` (paper III-B): subscribes `perception`, `motivation`,
//! `skill_status`, `skill_catalog` (latched); publishes `skill_command` and
//! `strategy_state`.
//!
//! Lockstep mode (`lockstep: true`, docs/interfaces.md tick protocol): tick k is answered
//! once, in order, when Perception k, Motivation k and (k > 0) SkillStatus k-1 are there,
//! plus a SkillCatalog of at least the version that status names; SkillCommand k (if
//! any) is published before StrategyState k. All tick topics use `Qos::Lockstep`.
//!
//! Free-running mode: every Perception is processed with the latest Motivation, the
//! latest SkillStatus (each used once) and the latest SkillCatalog.
//!
//! Parameters (the node's section of the parameter file): `lockstep`,
//! `state_file` (path; empty = no persistence), `save_period_s` (sim seconds), and
//! every field of `StrategyConfig` by its name (`seed`, `theta_tv`, `state_dims`,
//! `commitment.max_s`, ...; `eslas_strategy::params::config_from_parameters`); a field not
//! set keeps its default. A bad value stops the node at start-up (exit code 1) naming the
//! parameter, its file and line and what is allowed; a parameter that is no field is a
//! warning.
//! Persistence as every layer's (`eslas_runtime::checkpoint`): saved at every episode end
//! (`episode_clock`), in lockstep every `checkpoint_ticks` ticks (the same ticks as AMAF),
//! free-running every `save_period_s`, and on shutdown, with the checkpoint id in the file
//! and the previous one kept as `.prev`; restored from the newest checkpoint every file of
//! `knowledge_set` holds. A state file that cannot be loaded (or a set without a common
//! checkpoint) is set aside (`.corrupt-` / `.mismatch-<UTC time>`, never overwritten) and
//! stops the node unless `start_fresh:=true`.
//!
//! The node is [`eslas_strategy::node::StrategyNode`] on the layer-node driver
//! ([`eslas_runtime::layer_node`]).

#[tokio::main(flavor = "current_thread")] // why: eslas_runtime::run_node's doc
async fn main() -> std::process::ExitCode {
    eslas_runtime::layer_node::run::<eslas_strategy::node::StrategyNode>().await
}
