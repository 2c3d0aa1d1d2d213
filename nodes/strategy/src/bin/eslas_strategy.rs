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
//! Parameters (section `eslas_strategy` of `config/ctf.yaml`): `lockstep`,
//! `state_file` (path; empty = no persistence), `save_period_s` (sim seconds), and
//! every field of `StrategyConfig` by its name (`seed`, `theta_tv`, `theta_f`,
//! `beta_per_s`, `optimism_visits`, `train_optimism_visits`, `state_dims`, ...;
//! `eslas_strategy::params::config_from_parameters`); a field not set keeps its default,
//! and a parameter that is no field is reported as unused. A bad parameter stops the node
//! at start-up (exit code 1).
//! A state file that exists but cannot be loaded stops the node (it is never overwritten).
//!
//! The node is [`eslas_strategy::node::StrategyNode`] on the layer-node driver
//! ([`eslas_runtime::layer_node`]).

#[tokio::main(flavor = "current_thread")] // why: eslas_runtime::run_node's doc
async fn main() -> std::process::ExitCode {
    eslas_runtime::layer_node::run::<eslas_strategy::node::StrategyNode>().await
}
