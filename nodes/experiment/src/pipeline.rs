//! The four layer cores composed in one process, in exactly the order the lockstep tick
//! protocol runs them over DDS (docs/interfaces.md), and the experiment loop of every
//! evaluation condition.

use crate::smdp_q::{SmdpQ, SmdpQConfig, SmdpQError};
use crate::summary::{ExperimentResult, PushRecord, SeriesPoint};
use eslas_amaf::config::SkillSource;
use eslas_amaf::{AmafConfig, AmafCore, AmafOutput};
use eslas_ctf::handcrafted::{HandcraftedConfig, HandcraftedSkills};
use eslas_ctf::oracle::Oracle;
use eslas_motivation::{MotivationConfig, MotivationCore};
use eslas_msgs::{
    EpisodeEvent, Motivation, MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus,
};
use eslas_sim::{World, WorldConfig};
use eslas_strategy::{StrategyConfig, StrategyCore, StrategyInput, StrategyOutput, TrainOffer};
use serde::{Deserialize, Serialize};

/// An evaluation condition (paper Sec. V plus two references of ours).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// Full ESLAS: strategy layer + skills learned by AMAF, from the perception of the
    /// configuration (config/ctf.yaml: the paper's, goal, puck and robot).
    Learning,
    /// `learning` with a designer hint: AMAF also perceives each puck's approach way
    /// (`<puck>_approach`, the way round the puck to its push point that the simulator
    /// computes; sim_bridge's `geom::approach_path`). Reported beside `learning`, never as
    /// its result.
    LearningHint,
    /// The same strategy layer + the handcrafted skill set (the paper's "manual"; eslas_ctf's
    /// [`HandcraftedSkills`] in AMAF).
    Manual,
    /// The ground-truth scripted push controller: what this world allows.
    Oracle,
    /// SMDP Q-learning over the handcrafted skills on a uniform grid of the same 4-D state.
    SmdpQ,
}

impl Condition {
    /// The name used in files and figures.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Learning => "learning",
            Condition::LearningHint => "learning-hint",
            Condition::Manual => "manual",
            Condition::Oracle => "oracle",
            Condition::SmdpQ => "smdp-q",
        }
    }
}

/// Error setting up an experiment.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The world configuration.
    #[error("world: {0}")]
    World(#[from] eslas_sim::WorldError),
    /// The motivation configuration.
    #[error("motivation: {0}")]
    Motivation(#[from] eslas_motivation::ConfigError),
    /// The strategy configuration.
    #[error("strategy: {0}")]
    Strategy(#[from] eslas_strategy::CoreError),
    /// The AMAF configuration.
    #[error("amaf: {0}")]
    Amaf(#[from] eslas_amaf::AmafError),
    /// The smdp-q grid.
    #[error("smdp-q: {0}")]
    SmdpQ(#[from] SmdpQError),
    /// The handcrafted skill set offers no skills.
    #[error("smdp-q: the handcrafted skill set is empty")]
    NoSkills,
}

/// Configuration of every layer for one experiment (the default: Capture-The-Flag's, from
/// eslas_ctf and the layers' defaults).
#[derive(Debug, Clone)]
pub struct LayerConfigs {
    /// Simulator.
    pub world: WorldConfig,
    /// Motivation layer.
    pub motivation: MotivationConfig,
    /// Strategy layer.
    pub strategy: StrategyConfig,
    /// AMAF.
    pub amaf: AmafConfig,
    /// The handcrafted skills AMAF runs for `skills: handcrafted` (`handcrafted.*` of the
    /// `eslas_amaf` section).
    pub handcrafted: HandcraftedConfig,
}

impl Default for LayerConfigs {
    fn default() -> Self {
        Self {
            world: WorldConfig::default(),
            motivation: eslas_ctf::motivation::config(),
            strategy: eslas_ctf::strategy::config(),
            amaf: AmafConfig::default(),
            handcrafted: HandcraftedConfig::default(),
        }
    }
}

impl LayerConfigs {
    /// Sets what distinguishes `condition` (launch_scripts/ctf.sh passes the same as
    /// parameters): `manual` = the handcrafted skill set, and the strategy offers `train`
    /// only while no skill is mature; `learning` = learned skills, `train` always offered;
    /// `learning-hint` = `learning` with every puck's approach way among AMAF's perceived
    /// objects ([`hint_objects`]).
    pub fn apply_condition(&mut self, condition: Condition) {
        if condition == Condition::Manual {
            self.amaf.skills = SkillSource::Handcrafted;
            self.strategy.train_offer = TrainOffer::UntilSkill;
        } else {
            self.amaf.skills = SkillSource::Learned;
        }
        if condition == Condition::LearningHint {
            self.amaf.perception.objects = hint_objects(
                &self.amaf.perception.objects,
                self.world.puck_count as usize,
            );
        }
    }

    /// The AMAF core of `amaf` (a copy of [`LayerConfigs::amaf`], changed as the caller
    /// needs): for `skills: handcrafted`, with the task's [`HandcraftedSkills`] of
    /// [`LayerConfigs::handcrafted`].
    pub fn amaf_core(&self, amaf: AmafConfig) -> Result<AmafCore, eslas_amaf::AmafError> {
        match amaf.skills {
            SkillSource::Handcrafted => {
                let skills = HandcraftedSkills::new(&self.handcrafted);
                AmafCore::with_skill_set(amaf, Box::new(skills))
            }
            SkillSource::Learned => AmafCore::new(amaf),
        }
    }

    /// The same configuration with every layer's seed derived from `seed` by
    /// [`layer_seeds`] (each layer its own stream; launch_scripts/ctf.sh derives the same).
    pub fn seeded(&self, seed: u64) -> Self {
        let mut c = self.clone();
        (c.world.seed, c.strategy.seed, c.amaf.seed) = layer_seeds(seed);
        c
    }
}

/// The seeds of (world, strategy, AMAF) for an experiment seed: `seed`,
/// `seed * 104729 + 1` and `seed * 7919 + 2` (wrapping), as launch_scripts/ctf.sh passes them.
pub fn layer_seeds(seed: u64) -> (u64, u64, u64) {
    (
        seed,
        seed.wrapping_mul(104_729).wrapping_add(1),
        seed.wrapping_mul(7_919).wrapping_add(2),
    )
}

/// Everything one lockstep tick produced.
#[derive(Debug, Clone)]
pub struct TickOutputs {
    /// Perception k.
    pub perception: Perception,
    /// Motivation k.
    pub motivation: Motivation,
    /// Strategy output k.
    pub strategy: StrategyOutput,
    /// AMAF output k.
    pub amaf: AmafOutput,
    /// Episode events of the step k -> k+1.
    pub events: Vec<EpisodeEvent>,
}

/// The four cores of ESLAS in one process.
pub struct EslasCores {
    /// Simulator core.
    pub world: World,
    /// Motivation core.
    pub motivation: MotivationCore,
    /// Strategy core.
    pub strategy: StrategyCore,
    /// AMAF core.
    pub amaf: AmafCore,
    last_status: Option<SkillStatus>,
    new_catalog: Option<SkillCatalog>,
}

impl EslasCores {
    /// Builds the cores (configs as given, seeds included).
    pub fn new(cfg: &LayerConfigs) -> Result<Self, PipelineError> {
        // Every catalog, the handcrafted one included, reaches the strategy the way it does
        // over DDS: AMAF announces it with its answer to tick 0, the strategy takes it with
        // the status of tick 0, at tick 1.
        Ok(Self {
            world: World::new(cfg.world.clone())?,
            motivation: MotivationCore::new(cfg.motivation.clone())?,
            strategy: StrategyCore::new(cfg.strategy.clone())?,
            // This loop is the lockstep tick protocol: AMAF counts its search budget in
            // model evaluations, as the four-process lockstep run does (ctf.sh sets
            // `lockstep:=true`), whatever the parameter file says for free-running nodes.
            amaf: cfg.amaf_core(eslas_amaf::AmafConfig {
                lockstep: true,
                ..cfg.amaf.clone()
            })?,
            last_status: None,
            new_catalog: None,
        })
    }

    /// One tick of the lockstep protocol: perception k -> motivation k -> strategy k (with
    /// status k-1 and any new catalog) -> AMAF k -> world step.
    pub fn tick(&mut self) -> TickOutputs {
        let perception = self.world.perception();
        let motivation = self.motivation.process(&perception);
        let input = StrategyInput {
            perception,
            motivation,
            status: self.last_status.take(),
            catalog: self.new_catalog.take(),
        };
        let strategy = self.strategy.process(&input);
        let amaf = self
            .amaf
            .process(&input.perception, strategy.command.as_ref());
        if let Some(c) = &amaf.catalog {
            self.new_catalog = Some(c.clone());
        }
        self.last_status = Some(amaf.status.clone());
        let events = self.world.step(&amaf.effort);
        let StrategyInput {
            perception,
            motivation,
            ..
        } = input;
        TickOutputs {
            perception,
            motivation,
            strategy,
            amaf,
            events,
        }
    }
}

/// Parameters of the experiment loop.
#[derive(Debug, Clone)]
pub struct ExperimentParams {
    /// Condition.
    pub condition: Condition,
    /// Pushes to run.
    pub pushes: u32,
    /// Safety bound on sim seconds for one experiment (ends it even if pushes remain).
    pub max_sim_s: f64,
    /// Sample period of the learning curves, sim seconds.
    pub sample_period_s: f64,
    /// World parameters changed in the middle of the run (a motor fault), in order.
    pub changes: Vec<WorldChange>,
}

/// A world parameter set to `value` from push `at_push` on (1-based: the change is made
/// when push `at_push - 1` has ended), `eslas_experiment --change-at-push K --change
/// NAME:=VALUE` ([`eslas_sim::World::change`]).
#[derive(Debug, Clone, PartialEq)]
pub struct WorldChange {
    /// The first push under the change.
    pub at_push: u32,
    /// The world parameter, e.g. `wheel_gain_right`.
    pub name: String,
    /// Its new value.
    pub value: f64,
}

/// Makes every change of `changes` (from index `*made` on) that is due now that `done`
/// pushes have ended.
fn make_changes(
    world: &mut World,
    changes: &[WorldChange],
    made: &mut usize,
    done: usize,
) -> Result<(), PipelineError> {
    while let Some(c) = changes.get(*made) {
        if (c.at_push as usize) > done + 1 {
            break;
        }
        world.change(&c.name, c.value)?;
        *made += 1;
    }
    Ok(())
}

/// Bookkeeping shared by every condition and by the DDS monitor of the main job: pushes,
/// rewards and learning-curve samples.
pub struct PushBook {
    result: ExperimentResult,
    pushes: u32,
    reward_push: f64,
    reward_window: f64,
    window_start_s: f64,
    sample_period_s: f64,
}

impl PushBook {
    /// Empty book for `pushes` pushes, sampling curves every `sample_period_s`.
    pub fn new(experiment: u32, seed: u64, pushes: u32, sample_period_s: f64) -> Self {
        Self {
            result: ExperimentResult {
                experiment,
                seed,
                ..Default::default()
            },
            pushes,
            reward_push: 0.0,
            reward_window: 0.0,
            window_start_s: 0.0,
            sample_period_s: sample_period_s.max(1e-3),
        }
    }

    /// The reward of the tick that starts at `now_s` and lasts `dt_s` (the selected drive's
    /// lump sum plus rate x dt), and the curve samples it completes.
    pub fn reward(&mut self, now_s: f64, dt_s: f64, motivation: &Motivation, stats: (u32, u32)) {
        let r = usize::try_from(motivation.selected)
            .ok()
            .and_then(|i| motivation.drives.get(i))
            .map_or(0.0, |d| d.reward_lump + d.reward_rate * dt_s);
        self.reward_push += r;
        self.reward_window += r;
        let end_s = now_s + dt_s;
        while end_s - self.window_start_s >= self.sample_period_s {
            self.window_start_s += self.sample_period_s;
            self.result.series.push(SeriesPoint {
                sim_s: self.window_start_s,
                regions: stats.0,
                experience: stats.1,
                reward_per_s: self.reward_window / self.sample_period_s,
            });
            self.reward_window = 0.0;
        }
        self.result.sim_s = self.result.sim_s.max(end_s);
    }

    /// An episode event at `end_s`: a push record (resets are not pushes).
    pub fn event(&mut self, ev: &EpisodeEvent, end_s: f64, stats: (u32, u32)) {
        if ev.outcome == EpisodeEvent::RESET {
            return;
        }
        let push = self.result.pushes.len() as u32 + 1;
        self.result.pushes.push(PushRecord {
            experiment: self.result.experiment,
            seed: self.result.seed,
            push,
            push_time_s: ev.duration_s,
            delivered: ev.outcome == EpisodeEvent::DELIVERED,
            sim_end_s: end_s,
            regions: stats.0,
            experience: stats.1,
            reward: self.reward_push,
        });
        self.reward_push = 0.0;
        self.result.sim_s = self.result.sim_s.max(end_s);
    }

    /// Records one whole tick; returns true when all pushes are done.
    pub fn tick(
        &mut self,
        now_s: f64,
        dt_s: f64,
        motivation: &Motivation,
        events: &[EpisodeEvent],
        stats: (u32, u32),
    ) -> bool {
        self.reward(now_s, dt_s, motivation, stats);
        for ev in events {
            self.event(ev, now_s + dt_s, stats);
        }
        self.done()
    }

    /// Whether all pushes are recorded.
    pub fn done(&self) -> bool {
        self.result.pushes.len() as u32 >= self.pushes
    }

    /// The pushes so far.
    pub fn records(&self) -> &[PushRecord] {
        &self.result.pushes
    }

    /// The result so far.
    pub fn result(&self) -> &ExperimentResult {
        &self.result
    }

    /// The result.
    pub fn into_result(self) -> ExperimentResult {
        self.result
    }
}

/// The strategy layer's state vector read from a perception (the smdp-q grid uses the same).
fn state_vector(p: &Perception, dims: &[String]) -> Vec<f64> {
    dims.iter()
        .map(|d| {
            let (o, prop) = d.split_once('.').unwrap_or((d.as_str(), ""));
            p.get(o, prop).unwrap_or(f64::NAN)
        })
        .collect()
}

/// The default smdp-q grid over (alpha_g, d_g, alpha_q, d_q): 8 angle cells, 5 distance
/// cells over the arena's diagonal.
pub fn default_smdp_q_grid(world: &WorldConfig, actions: usize) -> SmdpQConfig {
    let pi = std::f64::consts::PI;
    let diag = world.arena_width_m.hypot(world.arena_height_m);
    SmdpQConfig {
        low: vec![-pi, 0.0, -pi, 0.0],
        high: vec![pi, diag, pi, diag],
        cells: vec![8, 5, 8, 5],
        actions,
        alpha: 0.2,
        beta_per_s: 0.1,
        epsilon_start: 0.3,
        epsilon_end: 0.02,
        epsilon_decay_options: 300,
        q_init: 0.0,
    }
}

/// The perceived objects `objects` with the approach way of each of `pucks` pucks added
/// after its puck (the `learning-hint` condition; launch_scripts/ctf.sh --hint sets the
/// same list).
pub fn hint_objects(objects: &[String], pucks: usize) -> Vec<String> {
    let mut out = Vec::with_capacity(objects.len() + pucks);
    for o in objects {
        out.push(o.clone());
        if (0..pucks).any(|i| eslas_sim::world::puck_id(i) == *o) {
            let way = eslas_sim::world::approach_id(o);
            if !objects.contains(&way) {
                out.push(way);
            }
        }
    }
    out
}

/// Runs one experiment of `params.condition` from scratch with `seed`.
pub fn run_experiment(
    cfg: &LayerConfigs,
    params: &ExperimentParams,
    experiment: u32,
    seed: u64,
) -> Result<ExperimentResult, PipelineError> {
    let mut cfg = cfg.seeded(seed);
    let mut rec = PushBook::new(experiment, seed, params.pushes, params.sample_period_s);
    let dt_s = cfg.world.dt_s;
    match params.condition {
        Condition::Learning | Condition::LearningHint | Condition::Manual => {
            cfg.apply_condition(params.condition);
            let mut cores = EslasCores::new(&cfg)?;
            let mut made = 0;
            loop {
                make_changes(
                    &mut cores.world,
                    &params.changes,
                    &mut made,
                    rec.records().len(),
                )?;
                let out = cores.tick();
                let now_s = out.perception.stamp.as_secs_f64();
                let st = (out.strategy.state.regions, out.strategy.state.experience);
                if rec.tick(now_s, dt_s, &out.motivation, &out.events, st)
                    || now_s >= params.max_sim_s
                {
                    break;
                }
            }
        }
        Condition::Oracle => {
            let mut world = World::new(cfg.world.clone())?;
            let mut motivation = MotivationCore::new(cfg.motivation.clone())?;
            let mut oracle = Oracle::new(world.config());
            let mut made = 0;
            loop {
                make_changes(&mut world, &params.changes, &mut made, rec.records().len())?;
                let p = world.perception();
                let m = motivation.process(&p);
                let effort = oracle.effort(&world.ground_truth());
                let events = world.step(&effort);
                let now_s = p.stamp.as_secs_f64();
                if rec.tick(now_s, dt_s, &m, &events, (0, 0)) || now_s >= params.max_sim_s {
                    break;
                }
            }
        }
        Condition::SmdpQ => {
            cfg.amaf.skills = SkillSource::Handcrafted;
            let mut world = World::new(cfg.world.clone())?;
            let mut motivation = MotivationCore::new(cfg.motivation.clone())?;
            let mut amaf = cfg.amaf_core(cfg.amaf.clone())?;
            let skills = amaf.catalog().skills;
            if skills.is_empty() {
                return Err(PipelineError::NoSkills);
            }
            let mut q = SmdpQ::new(
                default_smdp_q_grid(&cfg.world, skills.len()),
                cfg.strategy.seed,
            )?;
            let dims = cfg.strategy.state_dims.clone();
            let mut next_id = 1u64;
            let mut decide = true;
            let mut made = 0;
            loop {
                make_changes(&mut world, &params.changes, &mut made, rec.records().len())?;
                let p = world.perception();
                let m = motivation.process(&p);
                let issued = decide.then(|| {
                    let a = q.decide(&state_vector(&p, &dims));
                    next_id += 1;
                    SkillCommand {
                        stamp: p.stamp,
                        tick: p.tick,
                        command_id: next_id - 1,
                        skill_id: skills[a].id.clone(),
                        targets: skills[a].default_targets.clone(),
                        deadline_s: 0.0,
                    }
                });
                let out = amaf.process(&p, issued.as_ref());
                decide = matches!(
                    out.status.status,
                    SkillStatus::SUCCESS | SkillStatus::FAILURE
                );
                let effort: MotorEffort = out.effort;
                let events = world.step(&effort);
                let r = usize::try_from(m.selected)
                    .ok()
                    .and_then(|i| m.drives.get(i));
                q.reward(
                    r.map_or(0.0, |d| d.reward_lump),
                    r.map_or(0.0, |d| d.reward_rate),
                    dt_s,
                );
                if !events.is_empty() {
                    decide = true; // the puck respawned: a new decision point
                }
                let now_s = p.stamp.as_secs_f64();
                if rec.tick(now_s, dt_s, &m, &events, (q.cells() as u32, 0))
                    || now_s >= params.max_sim_s
                {
                    break;
                }
            }
        }
    }
    Ok(rec.into_result())
}
