//! A synthetic SMDP world for the strategy layer's tests and benchmark, driven through
//! the public message API exactly as the lockstep tick protocol does.
//!
//! Corridor world: the robot is at x in [0, 10] m (state dimension `robot.x`, scale 10)
//! and perceives a slowly drifting distractor `robot.y` in [0, 1] (scale 10).
//! Skills `left` and `right` move 0.4-0.6 m at 0.8-1.2 m/s (variable durations,
//! 0.33-0.75 s); `train` moves -0.2..0.2 m in 0.5 s. Reaching x <= 0 or x >= 10 delivers:
//! lump-sum reward +100, and the robot respawns uniformly in [0.5, 9.5]. The reward
//! rate is -0.01 /s where an action starts at x < 5 and -0.01 + N(0, 0.3) /s (zero mean,
//! variance 0.09 > theta_RV) at x >= 5, a reward-variance switch as in the CTF drive.
//!
//! Known optimal policy (beta = 0.1, both goals worth the same, same mean rate
//! everywhere): go to the nearer goal, i.e. `left` for x < 5 and `right` for x > 5.
#![allow(dead_code)]

use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{
    DriveState, Motivation, Perception, PerceptionTuple, SkillCatalog, SkillCommand,
    SkillDefinition, SkillStatus,
};
use eslas_strategy::{StrategyCore, StrategyInput, StrategyOutput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The drive name.
pub const DRIVE: &str = "deliver";

/// The corridor world.
pub struct Corridor {
    pub rng: ChaCha8Rng,
    pub x: f64,
    pub y: f64,
    pub t: f64,
    pub tick: u64,
    pub lump: f64,
    pub rate: f64,
    pub status: Option<SkillStatus>,
    pub command: Option<SkillCommand>,
    pub deliveries: u64,
    pub catalog_sent: bool,
    /// Noise of the reward rate at x >= 5.
    pub rate_noise: f64,
}

pub fn skill(id: &str) -> SkillDefinition {
    SkillDefinition {
        id: id.into(),
        kind: SkillDefinition::BASIC,
        targets: 0,
        ..Default::default()
    }
}

pub fn catalog() -> SkillCatalog {
    SkillCatalog {
        version: 1,
        skills: vec![skill("left"), skill("right")],
        ..Default::default()
    }
}

pub fn perception(tick: u64, t: f64, x: f64, y: f64) -> Perception {
    Perception {
        stamp: Time::from_secs_f64(t),
        tick,
        tuples: vec![
            PerceptionTuple::new("robot", "x", x),
            PerceptionTuple::new("robot", "y", y),
        ],
    }
}

pub fn motivation(tick: u64, t: f64, lump: f64, rate: f64) -> Motivation {
    Motivation {
        stamp: Time::from_secs_f64(t),
        tick,
        drives: vec![DriveState {
            name: DRIVE.into(),
            mu: 1.0,
            threshold: 0.5,
            dmu_dt: 0.0,
            reward_lump: lump,
            reward_rate: rate,
        }],
        selected: 0,
        selected_name: DRIVE.into(),
        wellbeing: 1.0,
    }
}

/// Config for the corridor: two state dimensions.
pub fn config() -> eslas_strategy::StrategyConfig {
    eslas_strategy::StrategyConfig {
        state_dims: vec!["robot.x".into(), "robot.y".into()],
        state_scales: vec![10.0, 10.0],
        ..Default::default()
    }
}

/// [`config`] with 30 visits before a pair (skill or `train`) counts as tried and the
/// transition heuristic's QVar threshold theta_TV at 0.02 (the corridor needs less than the
/// paper's 0.2, see tests/synthetic_world.rs): the restart, inspection and benchmark runs.
pub fn config_30_visits() -> eslas_strategy::StrategyConfig {
    eslas_strategy::StrategyConfig {
        optimism: eslas_strategy::Optimism {
            visits: 30,
            train_visits: 30,
            ..eslas_strategy::Optimism::default()
        },
        theta_tv: 0.02,
        ..config()
    }
}

impl Corridor {
    pub fn new(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let x = rng.random_range(0.5..9.5);
        Self {
            rng,
            x,
            y: 0.5,
            t: 1.0,
            tick: 0,
            lump: 0.0,
            rate: 0.0,
            status: None,
            command: None,
            deliveries: 0,
            catalog_sent: false,
            rate_noise: 0.3,
        }
    }

    /// The input of the current tick.
    pub fn input(&mut self) -> StrategyInput {
        let catalog = (!self.catalog_sent).then(catalog);
        self.catalog_sent = true;
        StrategyInput {
            perception: perception(self.tick, self.t, self.x, self.y),
            motivation: motivation(self.tick, self.t, self.lump, self.rate),
            status: self.status.clone(),
            catalog,
        }
    }

    /// Execute the running command until it ends (one tick).
    pub fn step(&mut self, out: &StrategyOutput) {
        if let Some(c) = &out.command {
            self.command = Some(c.clone());
        }
        let Some(cmd) = self.command.clone() else {
            return;
        };
        let x0 = self.x;
        let (dx, dur) = match cmd.skill_id.as_str() {
            "left" | "right" => {
                let d = self.rng.random_range(0.4..0.6);
                let v = self.rng.random_range(0.8..1.2);
                (if cmd.skill_id == "left" { -d } else { d }, d / v)
            }
            _ => (self.rng.random_range(-0.2..0.2), 0.5),
        };
        self.x += dx;
        self.lump = 0.0;
        if self.x <= 0.0 || self.x >= 10.0 {
            self.lump = 100.0;
            self.deliveries += 1;
            self.x = self.rng.random_range(0.5..9.5);
        }
        let noise: f64 = self.rng.random_range(-1.0..1.0) * self.rate_noise * 3f64.sqrt();
        self.rate = if x0 < 5.0 { -0.01 } else { -0.01 + noise };
        self.y = (self.y + self.rng.random_range(-0.05..0.05)).clamp(0.0, 1.0);
        self.t += dur;
        self.tick += 1;
        self.status = Some(SkillStatus {
            stamp: Time::from_secs_f64(self.t),
            tick: self.tick - 1,
            command_id: cmd.command_id,
            skill_id: cmd.skill_id.clone(),
            status: SkillStatus::SUCCESS,
            progress: 1.0,
            ..Default::default()
        });
    }

    /// Run `ticks` ticks.
    pub fn run(&mut self, core: &mut StrategyCore, ticks: usize) {
        for _ in 0..ticks {
            let inp = self.input();
            let out = core.process(&inp);
            assert!(
                out.warnings.is_empty(),
                "unexpected warnings: {:?}",
                out.warnings
            );
            self.step(&out);
        }
    }
}

/// The known optimal action at x.
pub fn optimal(x: f64) -> &'static str {
    if x < 5.0 {
        "left"
    } else {
        "right"
    }
}

/// Fraction of test points x in [0.5, 4] u [6, 9.5] where the learned policy is optimal.
pub fn policy_accuracy(core: &StrategyCore) -> f64 {
    let xs: Vec<f64> = (0..=35)
        .map(|i| 0.5 + 0.1 * i as f64)
        .chain((0..=35).map(|i| 6.0 + 0.1 * i as f64))
        .collect();
    let ok = xs
        .iter()
        .filter(|x| core.policy_at(DRIVE, &[**x, 0.5]) == Some(optimal(**x)))
        .count();
    ok as f64 / xs.len() as f64
}
