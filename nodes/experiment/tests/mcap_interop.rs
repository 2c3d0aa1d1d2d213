//! The main job's MCAP recording opens in an independent reader: Python `mcap` with
//! `mcap-ros2-support` parses our ros2msg schemas itself and decodes every message type the
//! monitor records (the interpreter: `eslas_runtime::test_support::python`, i.e. `$ESLAS_PYTHON`,
//! `.venv` or launch_scripts/setup_venv.sh).

use eslas_experiment::recorder::McapRecorder;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::geometry_msgs::{Pose, PoseStamped, TransformStamped};
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::rosgraph_msgs::Clock;
use eslas_msgs::tf2_msgs::TFMessage;
use eslas_msgs::*;
use eslas_runtime::test_support::python;
use std::path::Path;
use std::process::Command;

#[test]
fn every_recorded_type_decodes_in_an_independent_reader() {
    let dir = std::env::temp_dir().join(format!("eslas_mcap_interop_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("t.mcap");
    let stamp = Time {
        sec: 12,
        nanosec: 500_000_000,
    };
    let mut rec = McapRecorder::create(&path).unwrap();
    let t = 12_500_000_000u64;
    let perception = Perception {
        stamp,
        tick: 125,
        tuples: vec![
            PerceptionTuple::new("puck0", "angle", -0.25),
            PerceptionTuple::new("goal", "distance", 3.5),
        ],
    };
    rec.write("/perception", t, &perception).unwrap();
    rec.write("/clock", t, &Clock { clock: stamp }).unwrap();
    let drive = DriveState {
        name: "capture_flag".into(),
        mu: 1.5,
        threshold: 0.5,
        dmu_dt: -0.1,
        reward_lump: 0.0,
        reward_rate: 0.1,
    };
    let motivation = Motivation {
        stamp,
        tick: 125,
        drives: vec![drive],
        selected: 0,
        selected_name: "capture_flag".into(),
        wellbeing: 1.5,
    };
    rec.write("/motivation", t, &motivation).unwrap();
    rec.write(
        "/motor_effort",
        t,
        &MotorEffort {
            stamp,
            tick: 125,
            effort: vec![55.0, -12.5],
        },
    )
    .unwrap();
    let cmd = SkillCommand {
        stamp,
        tick: 125,
        command_id: 4,
        skill_id: "push_puck_to_goal".into(),
        targets: vec!["puck0".into(), "goal".into()],
        deadline_s: 0.001,
    };
    rec.write("/skill_command", t, &cmd).unwrap();
    let status = SkillStatus {
        stamp,
        tick: 125,
        command_id: 4,
        skill_id: "push_puck_to_goal".into(),
        targets: vec!["puck0".into()],
        status: SkillStatus::EXECUTION,
        progress: 0.25,
        error: 0.75,
        catalog_version: 2,
    };
    rec.write("/skill_status", t, &status).unwrap();
    let step = ActionStep {
        references: vec![Reference {
            control: "decrease".into(),
            property: "distance".into(),
            target_index: 1,
            weight: 1.0,
            relative_to_index: 0,
            relation: "beyond".into(),
            beyond_m: 0.6,
        }],
        success_threshold: 0.2,
        precondition_threshold: 5.0,
        actions: vec![WeightedAction {
            control: "decrease".into(),
            property: "angle".into(),
            target_index: 0,
            shape: "linear".into(),
            scale: -1.0,
            start: 1.0,
            relative_to_index: -1,
            relation: String::new(),
            beyond_m: 0.0,
        }],
        keep_out_index: 0,
        keep_out_property: "distance".into(),
        keep_out_min: 0.6,
    };
    let skill = SkillDefinition {
        id: "push_puck_to_goal".into(),
        kind: SkillDefinition::COMPLEX,
        targets: 2,
        default_targets: vec!["puck0".into(), "goal".into()],
        steps: vec![step],
        score: 0.9,
        ..Default::default()
    };
    rec.write(
        "/skill_catalog",
        t,
        &SkillCatalog {
            stamp,
            version: 2,
            skills: vec![skill],
        },
    )
    .unwrap();
    let state = StrategyState {
        stamp,
        tick: 125,
        drive: "capture_flag".into(),
        region: 3,
        regions: 7,
        experience: 99,
        value: 4.5,
        action: "push_puck_to_goal".into(),
        targets: vec!["puck0".into()],
        command_id: 4,
        command_tick: 120,
    };
    rec.write("/strategy_state", t, &state).unwrap();
    let ev = EpisodeEvent {
        stamp,
        tick: 125,
        episode: 3,
        outcome: EpisodeEvent::DELIVERED,
        duration_s: 21.5,
        object_id: "puck0".into(),
    };
    rec.write("/episode_event", t, &ev).unwrap();
    let mut odom = Odometry {
        child_frame_id: "base_link".into(),
        ..Default::default()
    };
    odom.header.frame_id = "odom".into();
    odom.pose.pose.position.x = 1.25;
    rec.write("/odom", t, &odom).unwrap();
    let tf = TFMessage {
        transforms: vec![TransformStamped {
            child_frame_id: "base_link".into(),
            ..Default::default()
        }],
    };
    rec.write("/tf", t, &tf).unwrap();
    let gt = PoseStamped {
        pose: Pose::default(),
        ..Default::default()
    };
    rec.write("/ground_truth/robot", t, &gt).unwrap();
    rec.finish().unwrap();

    let out = Command::new(python())
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/read_mcap.py"))
        .arg(&path)
        .output()
        .expect("run the python MCAP reader");
    assert!(
        out.status.success(),
        "python reader failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("reader json");
    assert_eq!(v.as_object().unwrap().len(), 12, "{v}");
    assert_eq!(v["/perception"]["schema"], "eslas_msgs/msg/Perception");
    assert_eq!(v["/perception"]["first"]["tuples"][0]["value"], -0.25);
    assert_eq!(v["/perception"]["first"]["tick"], 125);
    assert_eq!(v["/motor_effort"]["first"]["effort"][1], -12.5);
    assert_eq!(
        v["/skill_catalog"]["first"]["skills"][0]["steps"][0]["actions"][0]["shape"],
        "linear"
    );
    assert_eq!(v["/skill_status"]["first"]["catalog_version"], 2);
    assert_eq!(v["/strategy_state"]["first"]["command_tick"], 120);
    assert_eq!(v["/episode_event"]["first"]["duration_s"], 21.5);
    assert_eq!(v["/odom"]["first"]["pose"]["pose"]["position"]["x"], 1.25);
    assert_eq!(v["/clock"]["first"]["clock"]["nanosec"], 500_000_000);
    assert_eq!(
        v["/tf"]["first"]["transforms"][0]["child_frame_id"],
        "base_link"
    );
    std::fs::remove_dir_all(&dir).ok();
}
