//! Determinism in lockstep mode, bad input, persistence, the configured complex-action
//! templates, and no handcrafted skill set of AMAF's own (the CTF task's is tested in nodes/ctf/tests/handcrafted.rs).

mod common;
use common::*;
use eslas_amaf::{AmafConfig, AmafCore, SkillSource};
use eslas_msgs::{Perception, PerceptionTuple, SkillCommand};

fn run(seed: u64, ticks: u64) -> (Vec<Vec<f64>>, AmafCore) {
    let mut cfg = ctf_config(seed);
    cfg.exploration.duration_ticks = 600;
    let mut amaf = AmafCore::new(cfg).unwrap();
    let mut world = ctf_world(seed);
    let mut efforts = Vec::new();
    train(&mut amaf, &mut world, ticks, |o| {
        efforts.push(o.effort.effort.clone())
    });
    (efforts, amaf)
}

#[test]
fn a_seed_repeats_exactly_in_lockstep_mode() {
    let (a, ca) = run(5, 1500);
    let (b, cb) = run(5, 1500);
    assert_eq!(a, b, "same seed, same efforts");
    assert!(
        ca.knowledge() == cb.knowledge(),
        "same seed, same knowledge"
    );
    assert!(ca.stats().decisions > 0, "the run went past exploration");
    let (c, _) = run(6, 300);
    assert_ne!(a[..300], c[..], "another seed differs");
}

fn perception(tick: u64, tuples: Vec<PerceptionTuple>) -> Perception {
    Perception {
        tick,
        tuples,
        ..Default::default()
    }
}

#[test]
fn bad_input_is_logged_and_ignored() {
    let mut amaf = AmafCore::new(AmafConfig::default()).unwrap();
    let good = |t| {
        perception(
            t,
            vec![
                PerceptionTuple::new("puck0", "angle", 0.5),
                PerceptionTuple::new("puck0", "distance", 2.0),
            ],
        )
    };
    let out = amaf.process(&good(0), None);
    assert_eq!(out.effort.effort.len(), 2);
    assert!(out.catalog.is_some(), "first catalog announced");
    // NaN tuple
    let mut p = good(1);
    p.tuples
        .push(PerceptionTuple::new("goal", "angle", f64::NAN));
    let out = amaf.process(&p, None);
    assert!(out
        .effort
        .effort
        .iter()
        .all(|e| e.is_finite() && e.abs() <= 100.0));
    let w = amaf.take_warnings();
    assert!(
        w.iter()
            .any(|w| w.contains("non-finite") && w.contains("goal.angle")),
        "{w:?}"
    );
    assert!(
        amaf.knowledge().registry.get("goal", "angle").is_none(),
        "NaN tuple not registered"
    );
    // unknown skill id
    let cmd = command(7, 2, "fly_to_the_moon", &["puck0"]);
    let out = amaf.process(&good(2), Some(&cmd));
    assert_ne!(out.status.command_id, 7, "unknown skill ignored");
    assert!(amaf
        .take_warnings()
        .iter()
        .any(|w| w.contains("unknown skill id `fly_to_the_moon`")));
    // a wrong effort dimension in the configuration is refused, naming the parameter
    let y = "eslas_amaf:\n  ros__parameters:\n    dof: 0\n";
    let e = AmafConfig::from_yaml_str("t.yaml", y).unwrap_err();
    assert!(e.to_string().contains("'dof' (t.yaml:3)"), "{e}");
    let y = "eslas_amaf:\n  ros__parameters:\n    dof: 2.5\n";
    assert!(AmafConfig::from_yaml_str("t.yaml", y).is_err());
    // a NaN deadline is ignored (default used)
    let mut cmd = command(10, 3, SkillCommand::TRAIN, &[]);
    cmd.deadline_s = f64::NAN;
    let out = amaf.process(&good(3), Some(&cmd));
    assert_eq!(out.status.command_id, 10);
    assert!(amaf
        .take_warnings()
        .iter()
        .any(|w| w.contains("deadline_s")));
}

#[test]
fn handcrafted_skills_must_come_from_the_task() {
    let cfg = AmafConfig {
        skills: SkillSource::Handcrafted,
        ..Default::default()
    };
    let e = AmafCore::new(cfg)
        .err()
        .expect("no handcrafted skill set in AMAF");
    assert!(matches!(e, eslas_amaf::AmafError::NoSkillSet), "{e}");
    assert!(
        e.to_string().contains("the task must supply its skill set"),
        "{e}"
    );
}

#[test]
fn knowledge_persists_atomically_and_corruption_is_reported() {
    let (_, amaf) = run(9, 900);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("amaf.json");
    amaf.save(&path).unwrap();
    assert!(
        !dir.path().join("amaf.json.tmp").exists(),
        "temporary file renamed"
    );
    let mut restored = AmafCore::new(ctf_config(9)).unwrap();
    assert!(restored.restore(&path).unwrap());
    assert!(
        restored.knowledge() == amaf.knowledge(),
        "restored knowledge equals the saved one"
    );
    // no file: a fresh start
    let mut fresh = AmafCore::new(ctf_config(9)).unwrap();
    assert!(!fresh.restore(&dir.path().join("missing.json")).unwrap());
    // corrupt: an error naming the file, and the file is left as it was
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, b"{\"format\": \"eslas_amaf\", trunc").unwrap();
    let e = fresh.restore(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.json") && e.contains("corrupt"), "{e}");
    assert_eq!(
        std::fs::read(&bad).unwrap(),
        b"{\"format\": \"eslas_amaf\", trunc"
    );
    // incompatible dof
    let mut three = AmafCore::new(AmafConfig {
        dof: 3,
        ..ctf_config(9)
    })
    .unwrap();
    let e = three.restore(&path).unwrap_err().to_string();
    assert!(e.contains("dof 2") && e.contains("amaf.json"), "{e}");
}

/// The ACTION MANAGER gets its templates from `curriculum.complex_templates`: at the start,
/// and again on a restore (the templates are configuration, not in the knowledge file).
#[test]
fn the_configured_templates_are_the_action_managers() {
    use eslas_amaf::template::StandardTemplate::{AlignCarry, Then};
    let names = |a: &AmafCore| -> Vec<String> {
        a.knowledge()
            .actions
            .templates()
            .templates()
            .iter()
            .map(|t| t.name.clone())
            .collect()
    };
    let with = |templates: Vec<_>| {
        let mut cfg = ctf_config(9);
        cfg.curriculum.complex_templates = templates;
        AmafCore::new(cfg).unwrap()
    };
    let align = with(vec![AlignCarry]);
    assert_eq!(names(&align), ["align_carry"]);
    assert!(names(&with(vec![])).is_empty(), "[]: no complex actions");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("amaf.json");
    align.save(&path).unwrap();
    let mut then = with(vec![Then]);
    assert!(then.restore(&path).unwrap());
    assert_eq!(names(&then), ["then"], "the restoring core's configuration");
    // a template twice is a configuration error that names the parameter
    let mut cfg = ctf_config(9);
    cfg.curriculum.complex_templates = vec![Then, AlignCarry, Then];
    let e = AmafCore::new(cfg)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        e.contains("curriculum.complex_templates") && e.contains("then twice"),
        "{e}"
    );
}
