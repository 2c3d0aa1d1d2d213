//! The `eslas_amaf` section of config/ctf.yaml read the way the node reads it
//! ([`AmafConfig::from_parameters`]): the CTF settings, each choice as today's effective
//! one; a bad value is an error naming the parameter, its file and line and what is
//! allowed, and an unknown name is a warning (left unread).

use eslas_amaf::config::{
    AfterCarryLost, CarryConsumed, CarryLost, DecisionHold, IneffectiveOutput, Lookahead,
};
use eslas_amaf::AmafConfig;
use eslas_runtime::test_support::SectionTest;
use eslas_runtime::ConfigError;

const CTF_YAML: &str = include_str!("../../../config/ctf.yaml");

/// The node's section of config/ctf.yaml, read the way the node reads it.
const CTF: SectionTest<AmafConfig, ConfigError> = SectionTest::new(
    "config/ctf.yaml",
    CTF_YAML,
    "/eslas_amaf",
    AmafConfig::from_parameters,
);

#[test]
fn ctf_yaml_section_gives_the_ctf_settings() {
    let p = CTF.params(CTF_YAML);
    let c = AmafConfig::from_parameters(&p).unwrap();
    assert_eq!(c.dof, 2);
    assert!(!c.lockstep);
    assert_eq!(c.perception.objects, ["goal", "puck0", "robot"]);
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
        c.curriculum.retirement, None,
        "off: never retired (the paper)"
    );
    {
        use eslas_amaf::template::StandardTemplate::*;
        assert_eq!(c.curriculum.complex_templates, [ApproachCarry, AimCarry]);
    }
    assert_eq!(
        c.curriculum.unreliable_rank_rate,
        eslas_amaf::config::RankRate::RecentOrLifetime
    );
    assert_eq!(
        c.search.lookahead,
        Some(Lookahead {
            horizon_ticks: 80,
            budget_evals: 80_000,
            min_gain: 0.02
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
    let e = CTF.error_with("      horizon_ticks: 20 ", "      horizon_ticks: long ");
    assert!(
        e.contains(&format!(
            "parameter 'search.horizon_ticks' (config/ctf.yaml:{}): found string \"long\"; allowed: an integer",
            CTF.line_of("horizon_ticks:")
        )),
        "{e}"
    );
    CTF.assert_error("    dof: 2 ", "    dof: 2.5 ", &["'dof'", "an integer"]);
    CTF.assert_error(
        "      complex_breadth_first: false ",
        "      complex_breadth_first: 1 ",
        &["'curriculum.complex_breadth_first'", "a bool"],
    );
}

#[test]
fn an_unknown_enum_variant_names_the_variants() {
    CTF.assert_error("        then: fail ", "        then: give_up ", &[&format!(
            "parameter 'complex_steps.carried_target_lost.then' (config/ctf.yaml:{}): found 'give_up'",
            CTF.line_of("then: fail")
        ), "one of 'step_back', 'restart', 'fail'"]);
    CTF.assert_error(
        "    skills: learned ",
        "    skills: scripted ",
        &["'skills'", "one of 'learned', 'handcrafted'"],
    );
    CTF.assert_error(
        "      controls: [decrease] ",
        "      controls: [shrink] ",
        &["'basic_actions.controls'", "'shrink'"],
    );
    CTF.assert_error(
        "      complex_templates: [approach_carry, aim_carry] ",
        "      complex_templates: [then, push] ",
        &["'curriculum.complex_templates'", "'push'", "'aim_carry'"],
    );
}

#[test]
fn out_of_range_names_parameter_file_line_and_range() {
    let e = CTF.error_with("    dof: 2 ", "    dof: 0 ");
    assert_eq!(
        e,
        format!(
            "parameter 'dof' (config/ctf.yaml:{}): found 0; allowed: an integer in 1..=16",
            CTF.line_of("dof:")
        )
    );
    CTF.assert_error(
        "        factor: 2.0",
        "        factor: 0.5",
        &[
            &format!(
                "'complex_steps.carried_target_lost.factor' (config/ctf.yaml:{})",
                CTF.line_of("factor: 2.0")
            ),
            ">= 1",
        ],
    );
    CTF.assert_error(
        "        distance: 0.6 ",
        "        distance: -0.6 ",
        &["'basic_actions.success_threshold.distance'", "> 0"],
    );
    CTF.assert_error(
        "      trim_mad: 3.0 ",
        "      trim_mad: .nan ",
        &["'models.trim_mad'"],
    );
    // `handcrafted.stall.ticks` is the task's (eslas_ctf::handcrafted checks its range)
    CTF.assert_error(
        "      max_ticks: 400 ",
        "      max_ticks: -1 ",
        &["'trials.max_ticks'"],
    );
}

#[test]
fn a_template_named_twice_is_an_error() {
    CTF.assert_error(
        "      complex_templates: [approach_carry, aim_carry] ",
        "      complex_templates: [then, align_carry, then] ",
        &[
            &format!(
                "'curriculum.complex_templates' (config/ctf.yaml:{}): found then twice",
                CTF.line_of("complex_templates:")
            ),
            "each template at most once",
        ],
    );
}

#[test]
fn an_unknown_name_is_a_warning_not_an_error() {
    let p = CTF.params(&CTF.replaced("horizon_ticks: 20 ", "horizon_tick: 20 "));
    let c = AmafConfig::from_parameters(&p).unwrap();
    assert_eq!(c.search.horizon_ticks, 10, "the default");
    // (the task's `handcrafted.*` are read by eslas_ctf)
    let unused: Vec<String> = p
        .unused()
        .into_iter()
        .filter(|n| !n.starts_with("handcrafted."))
        .collect();
    assert_eq!(unused, ["use_sim_time", "search.horizon_tick"]);
}

#[test]
fn off_turns_a_setting_off() {
    let text = CTF
        .replaced(
            "      carried_target_lost:       #",
            "      carried_target_lost: off   #",
        )
        .replace("        factor: 2.0\n", "")
        .replace("        then: fail ", "        # ");
    let c = AmafConfig::from_parameters(&CTF.params(&text)).unwrap();
    assert_eq!(c.complex_steps.carried_target_lost, None);
    let text = CTF.replaced("      trim_mad: 3.0 ", "      trim_mad: off ");
    let c = AmafConfig::from_parameters(&CTF.params(&text)).unwrap();
    assert_eq!(c.models.trim_mad, None);
    // a group with only some of its settings takes the others from its defaults
    let text = CTF.replaced("        then: fail ", "        # ");
    let c = AmafConfig::from_parameters(&CTF.params(&text)).unwrap();
    assert_eq!(
        c.complex_steps.carried_target_lost.map(|l| l.then),
        Some(AfterCarryLost::StepBack)
    );
}
