//! The action-set rule `train_offer` and skill commitment (`commitment.max_s`,
//! `commitment.lapse_restarts`, `commitment.train.max_s`), driven through the public
//! message API.

mod common;

use common::{catalog, config, motivation, perception};
use eslas_msgs::{SkillCatalog, SkillDefinition, SkillStatus};
use eslas_strategy::config::{Commitment, TrainCommitment};
use eslas_strategy::{Optimism, StrategyConfig, StrategyCore, StrategyInput, TieOrder, TrainOffer};

/// Tick k at t = 0.1 k s; the robot jumps 2 m per tick (every tick ends an interaction
/// by theta_o), no reward.
fn input(k: u64, catalog: Option<SkillCatalog>, status: Option<SkillStatus>) -> StrategyInput {
    let t = 0.1 * k as f64;
    let x = if k.is_multiple_of(2) { 2.0 } else { 4.0 };
    StrategyInput {
        perception: perception(k, t, x, 0.5),
        motivation: motivation(k, t, 0.0, 0.0),
        status,
        catalog,
    }
}

fn ids(core: &StrategyCore) -> Vec<String> {
    core.available()
        .into_iter()
        .map(|a| core.actions()[a as usize].skill_id.clone())
        .collect()
}

#[test]
fn train_is_offered_until_a_skill_is_mature() {
    let cfg = StrategyConfig {
        train_offer: TrainOffer::UntilSkill,
        ..config()
    };
    let mut core = StrategyCore::new(cfg).unwrap();
    assert_eq!(ids(&core), ["train"]);
    let out = core.process(&input(0, None, None));
    assert_eq!(out.command.unwrap().skill_id, "train");
    // the skills arrive: train leaves A, the running train is replaced at once
    let out = core.process(&input(1, Some(catalog()), None));
    assert_eq!(ids(&core), ["left", "right"]);
    assert_ne!(out.command.unwrap().skill_id, "train");
    // every skill withdrawn: train is back
    let empty = SkillCatalog {
        version: 2,
        ..Default::default()
    };
    core.process(&input(2, Some(empty), None));
    assert_eq!(ids(&core), ["train"]);
    // the paper's reading (default): train stays next to the skills
    let mut always = StrategyCore::new(config()).unwrap();
    always.process(&input(0, Some(catalog()), None));
    assert_eq!(ids(&always), ["train", "left", "right"]);
}

/// A skill on the target objects `targets`.
fn on(id: &str, targets: &[&str]) -> SkillDefinition {
    SkillDefinition {
        targets: targets.len() as u32,
        default_targets: targets.iter().map(|t| t.to_string()).collect(),
        ..common::skill(id)
    }
}

#[test]
fn multi_target_first_tries_multi_target_skills_before_train_and_the_rest() {
    let cat = SkillCatalog {
        version: 1,
        skills: vec![
            on("basic_a", &["puck"]),
            on("carry", &["puck", "goal"]),
            on("basic_b", &["goal"]),
            on("approach_carry", &["way", "puck", "goal"]),
        ],
        ..Default::default()
    };
    // index order (default): train, then the catalog's order
    let mut index = StrategyCore::new(config()).unwrap();
    let out = index.process(&input(0, Some(cat.clone()), None));
    assert_eq!(
        ids(&index),
        ["train", "basic_a", "carry", "basic_b", "approach_carry"]
    );
    assert_eq!(out.command.unwrap().skill_id, "train");
    let cfg = StrategyConfig {
        tie_order: TieOrder::MultiTargetFirst,
        ..config()
    };
    let mut core = StrategyCore::new(cfg.clone()).unwrap();
    let out = core.process(&input(0, Some(cat), None));
    assert_eq!(
        ids(&core),
        ["approach_carry", "carry", "train", "basic_a", "basic_b"]
    );
    // every pair is untried (equally optimistic): the first in the tie order runs
    assert_eq!(out.command.unwrap().skill_id, "approach_carry");
    // with one-target skills only, the order is the index order
    let mut one = StrategyCore::new(cfg).unwrap();
    one.process(&input(0, Some(catalog()), None));
    assert_eq!(ids(&one), ["train", "left", "right"]);
}

/// Runs `ticks` ticks with every skill in execution (no success or failure); returns the
/// ticks at which a command was issued and the skill of each.
fn commands(cfg: StrategyConfig, ticks: u64) -> Vec<(u64, String)> {
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut out = Vec::new();
    let mut status: Option<SkillStatus> = None;
    for k in 0..ticks {
        let o = core.process(&input(k, (k == 0).then(catalog), status.take()));
        if let Some(c) = &o.command {
            out.push((k, c.skill_id.clone()));
        }
        status = Some(SkillStatus {
            tick: k,
            command_id: o.state.command_id,
            skill_id: o.state.action.clone(),
            status: SkillStatus::EXECUTION,
            ..Default::default()
        });
    }
    out
}

#[test]
fn a_committed_skill_runs_until_its_max_s() {
    let base = StrategyConfig {
        train_offer: TrainOffer::UntilSkill,
        ..config()
    };
    // without commitment optimism moves on to the untried skill after optimism.visits
    // interactions of the first one
    let free = commands(base.clone(), 40);
    assert!(free.len() >= 2, "{free:?}");
    assert_ne!(free[0].1, free[1].1, "{free:?}");
    assert!(free[1].0 <= 12, "{free:?}");
    // with commitment the first skill keeps control for max_s = 3 s (30 ticks),
    // then the policy chooses again and issues its choice
    let committed = commands(
        StrategyConfig {
            commitment: Some(Commitment {
                max_s: 3.0,
                ..Commitment::default()
            }),
            ..base
        },
        40,
    );
    assert_eq!(committed[0].0, 0, "{committed:?}");
    assert!(committed.len() >= 2, "{committed:?}");
    assert!(
        (30..=31).contains(&committed[1].0),
        "re-chosen after 3 s: {committed:?}"
    );
}

#[test]
fn a_lapsed_commitment_restarts_or_continues_a_rechosen_skill() {
    // optimism that never runs out: the first skill stays the policy's choice, so at the
    // lapse of its commitment (3 s = 30 ticks) the policy chooses it again
    let cfg = StrategyConfig {
        train_offer: TrainOffer::UntilSkill,
        commitment: Some(Commitment {
            max_s: 3.0,
            ..Commitment::default()
        }),
        optimism: Optimism {
            visits: 1000,
            ..Optimism::default()
        },
        ..config()
    };
    let restarts = commands(cfg.clone(), 100);
    assert!(restarts.len() >= 3, "{restarts:?}");
    assert!(
        restarts.iter().all(|(_, s)| *s == restarts[0].1),
        "{restarts:?}"
    );
    assert!((30..=31).contains(&restarts[1].0), "{restarts:?}");
    // lapse_restarts false: the same choice is no new command
    let continues = commands(
        StrategyConfig {
            commitment: Some(Commitment {
                max_s: 3.0,
                lapse_restarts: false,
                train: None,
            }),
            ..cfg
        },
        100,
    );
    assert_eq!(continues, restarts[..1].to_vec());
}

#[test]
fn a_committed_skill_is_released_by_its_success() {
    let cfg = StrategyConfig {
        train_offer: TrainOffer::UntilSkill,
        commitment: Some(Commitment {
            max_s: 100.0,
            ..Commitment::default()
        }),
        ..config()
    };
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut status: Option<SkillStatus> = None;
    let mut issued = Vec::new();
    for k in 0..30u64 {
        let o = core.process(&input(k, (k == 0).then(catalog), status.take()));
        if let Some(c) = &o.command {
            issued.push(k);
            assert!(c.skill_id != "train");
        }
        // the skill succeeds at tick 15
        status = Some(SkillStatus {
            tick: k,
            command_id: o.state.command_id,
            skill_id: o.state.action.clone(),
            status: if k == 15 {
                SkillStatus::SUCCESS
            } else {
                SkillStatus::EXECUTION
            },
            ..Default::default()
        });
    }
    assert_eq!(issued, [0, 16], "a new command only after the success");
}

#[test]
fn a_skill_mature_on_several_targets_is_one_action_per_target_list() {
    let mut one = common::skill("decrease_angle");
    one.targets = 1;
    one.default_targets = vec!["goal".into(), "puck0".into()];
    let mut two = common::skill("carry");
    two.targets = 2;
    two.default_targets = vec!["puck0".into(), "goal".into()];
    let cat = SkillCatalog {
        version: 1,
        skills: vec![one, two],
        ..Default::default()
    };
    let mut core = StrategyCore::new(config()).unwrap();
    let out = core.process(&input(0, Some(cat), None));
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    let acts: Vec<(String, Vec<String>)> = core
        .available()
        .into_iter()
        .map(|a| {
            let d = &core.actions()[a as usize];
            (d.skill_id.clone(), d.targets.clone())
        })
        .collect();
    let s = |id: &str, t: &[&str]| (id.to_string(), t.iter().map(|x| x.to_string()).collect());
    assert_eq!(
        acts,
        [
            s("train", &[]),
            s("decrease_angle", &["goal"]),
            s("decrease_angle", &["puck0"]),
            s("carry", &["puck0", "goal"]),
        ]
    );
    // a later catalog without the goal list withdraws only that action
    let mut one = common::skill("decrease_angle");
    one.targets = 1;
    one.default_targets = vec!["puck0".into()];
    let cat = SkillCatalog {
        version: 2,
        skills: vec![one],
        ..Default::default()
    };
    core.process(&input(1, Some(cat), None));
    let avail: Vec<Vec<String>> = core
        .available()
        .into_iter()
        .skip(1)
        .map(|a| core.actions()[a as usize].targets.clone())
        .collect();
    assert_eq!(avail, [vec!["puck0".to_string()]]);
}

/// Runs 150 ticks with `train`, `left` and `right` offered; every command (AMAF's
/// training trial for `train`) ends with success 25 ticks after it was issued. Returns the
/// (tick, skill) of every command. Commitment lasts `max_s` (`train`, when committed:
/// `train_max_s`).
fn ending_commands(max_s: f64, train_max_s: Option<f64>) -> Vec<(u64, String)> {
    let cfg = StrategyConfig {
        commitment: Some(Commitment {
            max_s,
            lapse_restarts: true,
            train: train_max_s.map(|max_s| TrainCommitment { max_s }),
        }),
        ..config()
    };
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut status: Option<SkillStatus> = None;
    let mut issued: Vec<(u64, String)> = Vec::new();
    for k in 0..150u64 {
        let o = core.process(&input(k, (k == 0).then(catalog), status.take()));
        if let Some(c) = &o.command {
            issued.push((k, c.skill_id.clone()));
        }
        let since = k - issued.last().map_or(0, |c| c.0);
        status = Some(SkillStatus {
            tick: k,
            command_id: o.state.command_id,
            // for train, AMAF names the trial it chose
            skill_id: if o.state.action == "train" {
                "decrease_angle".into()
            } else {
                o.state.action.clone()
            },
            status: if since == 25 {
                SkillStatus::SUCCESS
            } else {
                SkillStatus::EXECUTION
            },
            ..Default::default()
        });
    }
    issued
}

/// (ticks until the next command, skill) of every command but the last.
fn gaps(c: &[(u64, String)]) -> Vec<(u64, String)> {
    c.windows(2)
        .map(|w| (w[1].0 - w[0].0, w[0].1.clone()))
        .collect()
}

#[test]
fn a_committed_train_runs_until_its_trial_ends() {
    // with train committed every command, train included, runs until its end
    let with = ending_commands(100.0, Some(100.0));
    assert!(with.iter().any(|c| c.1 == "train"), "{with:?}");
    assert!(gaps(&with).iter().all(|g| g.0 == 26), "{with:?}");
    // without it train is preempted at an interaction end before its trial ends
    let without = ending_commands(100.0, None);
    let g = gaps(&without);
    assert!(g.iter().any(|g| g.1 == "train" && g.0 < 26), "{without:?}");
    assert!(
        g.iter().filter(|g| g.1 != "train").all(|g| g.0 == 26),
        "{without:?}"
    );
}

/// `commitment.train.max_s` bounds the commitment of `train` apart from the skills': with
/// skills lapsing after 1 s, a 2.5 s training trial still runs to its end.
#[test]
fn train_commitment_has_its_own_bound() {
    let c = ending_commands(1.0, Some(100.0));
    let g = gaps(&c);
    assert!(g.iter().any(|g| g.1 == "train"), "{c:?}");
    assert!(
        g.iter().filter(|g| g.1 == "train").all(|g| g.0 == 26),
        "{c:?}"
    );
    assert!(
        g.iter().filter(|g| g.1 != "train").all(|g| g.0 < 26),
        "{c:?}"
    );
    // the same bound for both: train lapses like the skills
    let c = ending_commands(1.0, Some(1.0));
    assert!(gaps(&c).iter().all(|g| g.0 < 26), "{c:?}");
}

/// Runs 200 ticks with `left` and `right` offered (no `train`); every command ends with
/// success on the tick after it was issued (its goal already held). `left` earns a reward
/// rate, so it is the greedy choice. Returns the skill of every command.
fn instant_commands(instant_success_s: Option<f64>) -> Vec<String> {
    let cfg = StrategyConfig {
        train_offer: TrainOffer::UntilSkill,
        commitment: Some(Commitment::default()),
        instant_success_s,
        ..config()
    };
    let mut core = StrategyCore::new(cfg).unwrap();
    let mut status: Option<SkillStatus> = None;
    let mut issued: Vec<String> = Vec::new();
    for k in 0..200u64 {
        let mut inp = input(k, (k == 0).then(catalog), status.take());
        let rate = if issued.last().is_some_and(|c| c == "left") {
            1.0
        } else {
            0.0
        };
        inp.motivation = common::motivation(k, 0.1 * k as f64, 0.0, rate);
        let o = core.process(&inp);
        if let Some(c) = &o.command {
            issued.push(c.skill_id.clone());
        }
        status = Some(SkillStatus {
            tick: k,
            command_id: o.state.command_id,
            skill_id: o.state.action.clone(),
            status: if o.command.is_some() {
                SkillStatus::EXECUTION
            } else {
                SkillStatus::SUCCESS
            },
            ..Default::default()
        });
    }
    issued
}

#[test]
fn a_skill_that_succeeds_at_once_is_left_out_of_the_next_decision() {
    let repeats = |c: &[String]| c.windows(2).filter(|w| w[0] == w[1]).count();
    // off: the greedy skill is chosen again and again, each time succeeding at once
    let off = instant_commands(None);
    assert!(off.len() > 50, "{off:?}");
    assert!(repeats(&off) > off.len() / 2, "{off:?}");
    // on: it is never chosen twice in a row
    let on = instant_commands(Some(0.25));
    assert!(on.len() > 50, "{on:?}");
    assert_eq!(repeats(&on), 0, "{on:?}");
}

/// Ticks (of the first `ticks`) in which each skill runs, choosing again at every
/// interaction end (no commitment).
fn running_ticks(cfg: StrategyConfig, cat: &SkillCatalog, ticks: u64) -> Vec<String> {
    let mut core = StrategyCore::new(cfg).unwrap();
    (0..ticks)
        .map(|k| {
            let c = (k == 0).then(|| cat.clone());
            core.process(&input(k, c, None)).state.action
        })
        .collect()
}

#[test]
fn multi_target_skills_have_their_own_optimism_bound() {
    let cat = SkillCatalog {
        version: 1,
        skills: vec![on("basic_a", &["puck"]), on("carry", &["puck", "goal"])],
        ..Default::default()
    };
    let base = StrategyConfig {
        tie_order: TieOrder::MultiTargetFirst,
        optimism: Optimism {
            visits: 2,
            train_visits: 2,
            ..Optimism::default()
        },
        ..config()
    };
    let count = |v: &[String], id: &str| v.iter().filter(|a| *a == id).count();
    // off (the default): the multi-target skill has the bound of the other skills
    let same = running_ticks(base.clone(), &cat, 40);
    let own = running_ticks(
        StrategyConfig {
            optimism: Optimism {
                multi_target_visits: Some(8),
                ..base.optimism.clone()
            },
            ..base.clone()
        },
        &cat,
        40,
    );
    let explicit_same = running_ticks(
        StrategyConfig {
            optimism: Optimism {
                multi_target_visits: Some(2),
                ..base.optimism.clone()
            },
            ..base.clone()
        },
        &cat,
        40,
    );
    assert_eq!(same, explicit_same);
    // one region, every pair untried: the multi-target skill runs first (tie order) until
    // it has its bound of visits, then `train` (2) and the one-target skill (2) follow
    let leading = |v: &[String]| v.iter().take_while(|a| *a == "carry").count();
    assert_eq!(leading(&same), 2, "{same:?}");
    assert_eq!(leading(&own), 8, "{own:?}");
    assert_eq!(own[8..12], ["train", "train", "basic_a", "basic_a"]);
    assert_eq!(count(&own, "train"), count(&same, "train"));
}
