//! The `eslas_amaf` section of config/ctf.yaml read the way the node reads it
//! ([`AmafConfig::from_parameters`]): the CTF settings, each choice as today's effective
//! one; a bad value is an error naming the parameter, its file and line and what is
//! allowed, and an unknown name is a warning (left unread).

use eslas_amaf::config::{
    AfterCarryLost, CarryConsumed, CarryLost, DecisionHold, IneffectiveOutput, Retirement,
};
use eslas_amaf::AmafConfig;
use eslas_runtime::Parameters;

const CTF_YAML: &str = include_str!("../../../config/ctf.yaml");

fn params(text: &str) -> Parameters {
    Parameters::from_yaml_str("config/ctf.yaml", text, "/eslas_amaf").unwrap()
}

/// config/ctf.yaml with `from` replaced by `to` (which must occur).
fn replaced(from: &str, to: &str) -> String {
    assert!(CTF_YAML.contains(from), "{from}");
    CTF_YAML.replace(from, to)
}

/// config/ctf.yaml's error with `from` replaced by `to`.
fn error_with(from: &str, to: &str) -> String {
    AmafConfig::from_parameters(&params(&replaced(from, to)))
        .unwrap_err()
        .to_string()
}

/// The 1-based line of config/ctf.yaml's AMAF section that starts with `prefix`.
fn line_of(prefix: &str) -> usize {
    let start = CTF_YAML.find("\neslas_amaf:").unwrap();
    let before = CTF_YAML[..start].lines().count();
    CTF_YAML[start..]
        .lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .unwrap()
        + before
}

#[test]
fn ctf_yaml_section_gives_the_ctf_settings() {
    let p = params(CTF_YAML);
    let c = AmafConfig::from_parameters(&p).unwrap();
    assert_eq!(c.dof, 2);
    assert!(!c.lockstep);
    assert_eq!(
        c.perception.objects,
        ["goal", "puck0", "puck0_approach", "robot"]
    );
    assert_eq!(c.success_threshold("angle"), 0.1);
    assert_eq!(c.success_threshold("distance"), 0.6);
    assert_eq!(c.success_threshold("speed"), 0.05);
    assert_eq!(c.success_threshold("turn_rate"), 0.1);
    assert_eq!(c.success_threshold("other"), 0.1, "the default threshold");
    assert_eq!(c.basic_actions.change_by_delta, 0.5);
    assert_eq!(c.models.trim_mad, Some(3.0));
    assert_eq!(
        c.search.decision_hold,
        Some(DecisionHold {
            ticks: 3,
            from_age_ticks: None
        })
    );
    assert_eq!(
        c.search.ineffective_output,
        Some(IneffectiveOutput {
            window_ticks: 10,
            radius_pct: 30.0
        })
    );
    assert_eq!(c.learning.doubling_ticks, Some(4000));
    assert_eq!(c.learning.max_interval_ticks, Some(400));
    assert_eq!(c.learn_interval_at(8000), 400);
    assert_eq!(
        c.curriculum.retirement,
        Some(Retirement {
            after_failures: 4,
            interest_factor: 0.1
        })
    );
    // the old file set both "restart" and "fails"; "fails" won
    assert_eq!(
        c.complex_steps.carried_target_lost,
        Some(CarryLost {
            factor: 2.0,
            then: AfterCarryLost::Fail
        })
    );
    assert_eq!(
        c.complex_steps.carry_consumed,
        Some(CarryConsumed {
            jump: 0.3,
            property: "distance".into()
        })
    );
    assert_eq!(c.complex_steps.resume_window_ticks, None);
    assert_eq!(c.persistence.path, None);
    assert_eq!(c.persistence.interval_ticks, Some(3000));
    // every parameter of the section is read (use_sim_time is the shared `/**` one; the
    // task's `handcrafted.*` are read by the task's skill set, eslas_ctf)
    let unused = p.unused();
    assert!(unused.contains(&"use_sim_time".to_string()), "{unused:?}");
    assert!(
        unused
            .iter()
            .all(|n| n == "use_sim_time" || n.starts_with("handcrafted.")),
        "{unused:?}"
    );
}

#[test]
fn a_wrong_type_names_parameter_file_line_and_type() {
    let e = error_with("      horizon_ticks: 20 ", "      horizon_ticks: long ");
    assert!(
        e.contains(&format!(
            "parameter 'search.horizon_ticks' (config/ctf.yaml:{}): found string \"long\"; allowed: an integer",
            line_of("horizon_ticks:")
        )),
        "{e}"
    );
    let e = error_with("    dof: 2 ", "    dof: 2.5 ");
    assert!(e.contains("'dof'") && e.contains("an integer"), "{e}");
    let e = error_with(
        "      complex_breadth_first: true ",
        "      complex_breadth_first: 1 ",
    );
    assert!(
        e.contains("'curriculum.complex_breadth_first'") && e.contains("a bool"),
        "{e}"
    );
}

#[test]
fn an_unknown_enum_variant_names_the_variants() {
    let e = error_with("        then: fail ", "        then: give_up ");
    assert!(
        e.contains(&format!(
            "parameter 'complex_steps.carried_target_lost.then' (config/ctf.yaml:{}): found 'give_up'",
            line_of("then: fail")
        )) && e.contains("one of 'step_back', 'restart', 'fail'"),
        "{e}"
    );
    let e = error_with("    skills: learned ", "    skills: scripted ");
    assert!(
        e.contains("'skills'") && e.contains("one of 'learned', 'handcrafted'"),
        "{e}"
    );
    let e = error_with("      controls: [decrease] ", "      controls: [shrink] ");
    assert!(
        e.contains("'basic_actions.controls'") && e.contains("'shrink'"),
        "{e}"
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    let e = error_with("    dof: 2 ", "    dof: 0 ");
    assert_eq!(
        e,
        format!(
            "parameter 'dof' (config/ctf.yaml:{}): found 0; allowed: an integer in 1..=16",
            line_of("dof:")
        )
    );
    let e = error_with("        factor: 2.0", "        factor: 0.5");
    assert!(
        e.contains(&format!(
            "'complex_steps.carried_target_lost.factor' (config/ctf.yaml:{})",
            line_of("factor: 2.0")
        )) && e.contains(">= 1"),
        "{e}"
    );
    let e = error_with("        distance: 0.6 ", "        distance: -0.6 ");
    assert!(
        e.contains("'basic_actions.success_threshold.distance'") && e.contains("> 0"),
        "{e}"
    );
    let e = error_with("      trim_mad: 3.0 ", "      trim_mad: .nan ");
    assert!(e.contains("'models.trim_mad'"), "{e}");
    let e = error_with("      max_ticks: 400 ", "      max_ticks: -1 ");
    assert!(e.contains("'trials.max_ticks'"), "{e}");
}

#[test]
fn an_unknown_name_is_a_warning_not_an_error() {
    let p = params(&replaced("      horizon_ticks:", "      horizon_tick:"));
    let c = AmafConfig::from_parameters(&p).unwrap();
    assert_eq!(c.search.horizon_ticks, 10, "the default");
    // the task's `handcrafted.*` are read by its skill set (eslas_ctf), not by AMAF
    let unused: Vec<String> = p
        .unused()
        .into_iter()
        .filter(|n| !n.starts_with("handcrafted."))
        .collect();
    assert_eq!(unused, ["use_sim_time", "search.horizon_tick"]);
}

#[test]
fn off_turns_a_setting_off() {
    let text = replaced(
        "      carried_target_lost:       #",
        "      carried_target_lost: off   #",
    )
    .replace("        factor: 2.0\n", "")
    .replace("        then: fail ", "        # ");
    let c = AmafConfig::from_parameters(&params(&text)).unwrap();
    assert_eq!(c.complex_steps.carried_target_lost, None);
    let text = replaced("      trim_mad: 3.0 ", "      trim_mad: off ");
    let c = AmafConfig::from_parameters(&params(&text)).unwrap();
    assert_eq!(c.models.trim_mad, None);
    // a group with only some of its settings takes the others from its defaults
    let text = replaced("        then: fail ", "        # ");
    let c = AmafConfig::from_parameters(&params(&text)).unwrap();
    assert_eq!(
        c.complex_steps.carried_target_lost.map(|l| l.then),
        Some(AfterCarryLost::StepBack)
    );
}
