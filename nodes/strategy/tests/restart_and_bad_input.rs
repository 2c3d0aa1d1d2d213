//! Kill and restart keeps the learned policy; corrupt or incompatible files are errors
//! naming the file and are left untouched; bad input is reported and ignored.
mod common;
use common::*;
use eslas_msgs::{SkillCatalog, SkillStatus};
use eslas_strategy::{load, load_or_new, save, PersistError, StrategyCore, StrategyWarning};

/// Asserts that one of the warnings of the output `out` matches `pattern`.
macro_rules! assert_warns {
    ($out:expr, $pattern:pat) => {
        assert!(
            $out.warnings.iter().any(|x| matches!(x, $pattern)),
            "{:?}",
            $out.warnings
        )
    };
}

/// A FAILURE status of the command `command_id` running the skill `skill_id`.
fn failure(command_id: u64, skill_id: &str) -> SkillStatus {
    SkillStatus {
        command_id,
        skill_id: skill_id.into(),
        status: SkillStatus::FAILURE,
        ..Default::default()
    }
}

fn policy_grid(core: &StrategyCore) -> Vec<Option<String>> {
    (0..50)
        .map(|i| {
            core.policy_at(DRIVE, &[0.1 + 0.2 * i as f64, 0.5])
                .map(str::to_string)
        })
        .collect()
}

#[test]
fn kill_and_restart_keeps_the_policy() {
    let cfg = config_30_visits();
    let mut core = StrategyCore::new(cfg.clone()).unwrap();
    let mut w = Corridor::new(3);
    w.run(&mut core, 3000);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("strategy.json");
    save(&core, &path).unwrap();
    let before = policy_grid(&core);
    let st = core.strategy(DRIVE).unwrap();
    let (regions, exp) = (st.regions().region_count(), st.experience_len());
    drop(core); // "kill"
    let mut restored = load(cfg.clone(), &path).unwrap();
    assert_eq!(policy_grid(&restored), before, "same policy after restart");
    let st = restored.strategy(DRIVE).unwrap();
    assert_eq!(
        (st.regions().region_count(), st.experience_len()),
        (regions, exp)
    );
    // it goes on learning: commands continue from the saved id
    let id0 = restored.command_id();
    w.catalog_sent = false;
    w.status = None;
    let inp = w.input();
    let out = restored.process(&inp);
    assert!(out.warnings.is_empty(), "{:?}", out.warnings);
    assert_eq!(out.command.as_ref().map(|c| c.command_id), Some(id0 + 1));
    w.step(&out);
    w.run(&mut restored, 200);
    assert!(restored.strategy(DRIVE).unwrap().experience_len() > exp);
    let (again, existed) = load_or_new(cfg, &path).unwrap();
    assert!(existed);
    assert_eq!(policy_grid(&again), before);
}

#[test]
fn corrupt_or_incompatible_files_are_errors_and_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    std::fs::write(&path, b"{ not json").unwrap();
    let e = load_or_new(config(), &path).err().unwrap();
    assert!(matches!(e, PersistError::Corrupt { .. }), "{e}");
    assert!(e.to_string().contains("bad.json"), "{e}");
    assert_eq!(
        std::fs::read(&path).unwrap(),
        b"{ not json",
        "never overwritten"
    );
    std::fs::write(&path, br#"{"format":"eslas_strategy_state","version":99}"#).unwrap();
    let e = load(config(), &path).err().unwrap();
    assert!(
        matches!(e, PersistError::Incompatible { .. }) && e.to_string().contains("version 99"),
        "{e}"
    );
    // a valid file for another state space
    let core = StrategyCore::new(config()).unwrap();
    let good = dir.path().join("good.json");
    save(&core, &good).unwrap();
    let e = load(eslas_ctf::strategy::config(), &good).err().unwrap();
    assert!(matches!(e, PersistError::Incompatible { .. }), "{e}");
    // missing file: a fresh core
    let (_, existed) = load_or_new(config(), &dir.path().join("none.json")).unwrap();
    assert!(!existed);
    // no temporary file left behind
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn bad_input_is_reported_and_ignored() {
    let mut core = StrategyCore::new(config()).unwrap();
    let mut w = Corridor::new(5);
    w.run(&mut core, 50);
    // go on until a skill (not `train`) runs, so that the wrong-skill check applies
    for _ in 0..1000 {
        if w.command.as_ref().is_some_and(|c| c.skill_id != "train") {
            break;
        }
        w.run(&mut core, 1);
    }
    assert_ne!(w.command.as_ref().unwrap().skill_id, "train");
    let exp = core.strategy(DRIVE).unwrap().experience_len();
    let running = core.command_id();

    // NaN perception (the world's pending SUCCESS status is withheld so that no
    // interaction may end in this part of the test)
    w.status = None;
    let mut inp = w.input();
    inp.perception.tuples[0].value = f64::NAN;
    let out = core.process(&inp);
    assert!(
        matches!(out.warnings.as_slice(), [StrategyWarning::Perception(_)]),
        "{:?}",
        out.warnings
    );
    assert!(out.command.is_none());
    assert_eq!(out.state.command_id, running, "state still published");

    // missing dimension
    let mut inp = w.input();
    inp.perception.tuples.clear();
    assert!(matches!(
        core.process(&inp).warnings.as_slice(),
        [StrategyWarning::Perception(_)]
    ));

    // NaN motivation
    let mut inp = w.input();
    inp.motivation.drives[0].reward_rate = f64::NAN;
    assert!(matches!(
        core.process(&inp).warnings.as_slice(),
        [StrategyWarning::Motivation { .. }]
    ));

    // status for a command that is not running
    let mut inp = w.input();
    inp.status = Some(failure(running + 7, "left"));
    let out = core.process(&inp);
    assert_warns!(out, StrategyWarning::StatusNotRunning { .. });
    assert_eq!(
        core.command_id(),
        running,
        "no new command from a foreign status"
    );

    // status naming another skill than the running one
    let running_skill = w.command.as_ref().unwrap().skill_id.clone();
    let other = if running_skill == "left" {
        "right"
    } else {
        "left"
    };
    let mut inp = w.input();
    inp.status = Some(failure(running, other));
    let out = core.process(&inp);
    assert_warns!(out, StrategyWarning::StatusWrongSkill { .. });

    // unknown skill ids / malformed catalog entries
    let mut inp = w.input();
    inp.catalog = Some(SkillCatalog {
        version: 2,
        skills: vec![
            skill("left"),
            skill("right"),
            skill("left"),
            skill(""),
            skill("train"),
        ],
        ..Default::default()
    });
    let out = core.process(&inp);
    assert_eq!(
        out.warnings
            .iter()
            .filter(|x| matches!(x, StrategyWarning::Catalog(_)))
            .count(),
        3,
        "{:?}",
        out.warnings
    );
    assert_eq!(core.actions().len(), 3, "train, left, right");

    // time going backwards
    let mut inp = w.input();
    inp.perception.stamp = eslas_msgs::builtin_interfaces::Time::from_secs_f64(0.5);
    inp.status = None;
    let out = core.process(&inp);
    assert_warns!(out, StrategyWarning::TimeWentBack { .. });

    // experience unchanged by all of it, and learning goes on afterwards
    assert_eq!(core.strategy(DRIVE).unwrap().experience_len(), exp);
    w.status = None;
    w.t += 1.0;
    w.run(&mut core, 50);
    assert!(core.strategy(DRIVE).unwrap().experience_len() > exp);
}

#[test]
fn inspect_prints_regions_and_policy_and_plots() {
    let cfg = config_30_visits();
    let mut core = StrategyCore::new(cfg.clone()).unwrap();
    Corridor::new(1).run(&mut core, 2000);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.json");
    save(&core, &path).unwrap();
    let loaded = load(cfg, &path).unwrap();
    let table = eslas_strategy::inspect::table(&loaded);
    let st = loaded.strategy(DRIVE).unwrap();
    assert!(table.contains("drive `deliver`"), "{table}");
    assert!(table.contains("robot.x mean"), "{table}");
    for r in st.regions().region_ids() {
        let pi = st
            .greedy(r, &loaded.available())
            .map(|a| loaded.actions()[a as usize].skill_id.clone())
            .unwrap();
        assert!(
            table
                .lines()
                .any(|l| l.split_whitespace().next() == Some(&r.to_string()) && l.contains(&pi)),
            "region {r} {pi}\n{table}"
        );
    }
    let png = dir.path().join("p.png");
    eslas_strategy::inspect::plot(&loaded, DRIVE, 0, 1, png.to_str().unwrap()).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    assert!(eslas_strategy::inspect::plot(&loaded, DRIVE, 0, 9, png.to_str().unwrap()).is_err());
}
