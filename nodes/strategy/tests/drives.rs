//! One strategy per drive; the core follows the drive Motivation selects, and the action
//! set grows with the SkillCatalog.
mod common;
use common::*;
use eslas_msgs::{DriveState, SkillCatalog};
use eslas_strategy::{StrategyCore, StrategyInput};

fn two_drives(tick: u64, t: f64, selected: &str) -> eslas_msgs::Motivation {
    let mut m = motivation(tick, t, 0.0, -0.01);
    m.drives.push(DriveState {
        name: "rest".into(),
        mu: 0.2,
        threshold: 0.5,
        reward_rate: 0.05,
        ..Default::default()
    });
    m.selected = if selected == DRIVE { 0 } else { 1 };
    m.selected_name = selected.into();
    m
}

#[test]
fn one_strategy_per_drive_and_the_selected_one_is_followed() {
    let mut core = StrategyCore::new(config()).unwrap();
    let mut t = 1.0;
    let mut last_cmd = 0;
    for k in 0..40u64 {
        let sel = if k < 20 { DRIVE } else { "rest" };
        let inp = StrategyInput {
            perception: perception(k, t, 1.0 + 0.01 * k as f64, 0.5),
            motivation: two_drives(k, t, sel),
            status: None,
            catalog: (k == 0).then(catalog),
        };
        let out = core.process(&inp);
        assert!(out.warnings.is_empty(), "{:?}", out.warnings);
        assert_eq!(out.state.drive, sel, "tick {k}");
        if k == 20 {
            // the drive switch ends the interaction: both strategies record it
            assert!(core.strategy("rest").unwrap().experience_len() > 0);
        }
        last_cmd = out.state.command_id;
        t += 0.5;
    }
    assert_eq!(core.strategies().len(), 2);
    assert!(last_cmd >= 1);
    // both drives learn from every interaction, each with its own reward
    let a = core.strategy(DRIVE).unwrap();
    let b = core.strategy("rest").unwrap();
    assert_eq!(a.experience_len(), b.experience_len());
    let ra: Vec<f64> = a.experience().map(|i| i.rate).collect();
    let rb: Vec<f64> = b.experience().map(|i| i.rate).collect();
    assert!(
        ra.iter().all(|r| (r + 0.01).abs() < 1e-9) && rb.iter().all(|r| (r - 0.05).abs() < 1e-9),
        "{ra:?} {rb:?}"
    );
}

#[test]
fn action_set_grows_with_the_catalog_and_targets_come_from_it() {
    let mut core = StrategyCore::new(eslas_strategy::StrategyConfig {
        optimism: eslas_strategy::Optimism {
            visits: 1,
            train_visits: 1,
            ..eslas_strategy::Optimism::default()
        },
        ..config()
    })
    .unwrap();
    assert_eq!(core.actions().len(), 1);
    assert_eq!(core.actions()[0].skill_id, "train");
    let mut w = Corridor::new(2);
    w.catalog_sent = true; // no catalog yet
    w.run(&mut core, 10);
    assert_eq!(core.available(), vec![0], "only train before the catalog");
    let mut sk = skill("push");
    sk.targets = 1;
    sk.default_targets = vec!["puck0".into()];
    let mut inp = w.input();
    inp.catalog = Some(SkillCatalog {
        version: 3,
        skills: vec![sk],
        ..Default::default()
    });
    let out = core.process(&inp);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    assert_eq!(core.actions().len(), 2);
    w.step(&out);
    // optimism makes the new skill the next choice, with the catalog's targets
    let mut seen = None;
    for _ in 0..5 {
        let inp = w.input();
        let out = core.process(&inp);
        if let Some(c) = &out.command {
            if c.skill_id == "push" {
                seen = Some(c.clone());
            }
        }
        w.step(&out);
        if seen.is_some() {
            break;
        }
    }
    let c = seen.expect("push was commanded");
    assert_eq!(c.targets, vec!["puck0".to_string()]);
    // a catalog without it makes it unavailable
    let mut inp = w.input();
    inp.catalog = Some(SkillCatalog {
        version: 4,
        skills: vec![],
        ..Default::default()
    });
    core.process(&inp);
    assert_eq!(core.available(), vec![0]);
}
