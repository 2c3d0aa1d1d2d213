//! Issue #32, item 5: the world as `eslas_sim` draws it (`eslas_sim::ros_out::markers`,
//! `visualization_msgs/MarkerArray`), recorded as the main job records it
//! (`McapRecorder`, as `eslas_monitor` writes ctf.mcap), decoded by two independent readers
//! (Python `mcap` + `mcap-ros2-support` from the schema in the file, and `rosbags` with its
//! own ROS 2 Jazzy definitions), whose poses must equal the world's ground truth.

use eslas_experiment::recorder::McapRecorder;
use eslas_msgs::MotorEffort;
use eslas_runtime::test_support::python;
use eslas_sim::{ros_out, World, WorldConfig};
use std::path::Path;
use std::process::Command;

#[test]
fn recorded_markers_match_the_ground_truth_in_independent_readers() {
    let dir = std::env::temp_dir().join(format!("eslas_markers_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("ctf.mcap");
    let params = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/ctf.yaml");
    let config = WorldConfig::from_params_file(&params).unwrap();
    let mut world = World::new(config.clone()).unwrap();
    let mut rec = McapRecorder::create(&mcap).unwrap();
    let mut snapshots = Vec::new();
    for k in 0..80u64 {
        if k % 5 == 0 {
            let skill = match k {
                0..=14 => None,
                15..=44 => Some("approach_puck0"),
                _ => Some("train"),
            };
            let markers = ros_out::markers(&world, skill);
            let stamp = world.stamp();
            let t_ns = u64::try_from(stamp.sec).unwrap() * 1_000_000_000 + u64::from(stamp.nanosec);
            rec.write("/markers", t_ns, &markers).unwrap();
            let r = world.robot_pose();
            snapshots.push(serde_json::json!({
                "sec": stamp.sec, "nanosec": stamp.nanosec,
                "robot": [r.x_m, r.y_m, r.yaw_rad],
                "pucks": world.puck_poses().iter().map(|p| [p.x_m, p.y_m]).collect::<Vec<_>>(),
                "skill": skill,
            }));
        }
        // drive forward and turn: the robot and maybe a puck move
        world.step(&MotorEffort {
            tick: k,
            effort: vec![80.0, if k < 40 { 30.0 } else { -30.0 }],
            ..Default::default()
        });
    }
    rec.finish().unwrap();
    let g = world.goal();
    let truth = serde_json::json!({
        "snapshots": snapshots,
        "goal": [g.x_m, g.y_m, g.radius_m],
        "robot_length_m": config.robot_length_m,
        "robot_width_m": config.robot_width_m,
        "puck_radius_m": config.puck_radius_m,
        "arena_width_m": config.arena_width_m,
        "arena_height_m": config.arena_height_m,
        "wall_thickness_m": config.wall_thickness_m,
    });
    let truth_path = dir.join("truth.json");
    std::fs::write(&truth_path, truth.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_markers.py");
    let out = Command::new(python())
        .arg(script)
        .arg(&mcap)
        .arg(&truth_path)
        .output()
        .expect("check_markers.py");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&out.stdout).trim()).unwrap();
    assert_eq!(v["checked"], 16, "{v}");
    assert_eq!(
        v["texts"],
        serde_json::json!(["approach_puck0", "train"]),
        "{v}"
    );
    // the robot moved, so the check compared more than the start pose
    assert_ne!(snapshots[0]["robot"], snapshots[15]["robot"]);
}

/// The Foxglove layout (`config/foxglove_ctf.json`) is valid JSON whose 3-D panel shows
/// `/markers` in `map` and whose plot reads the push times of `/episode_event`, topics the
/// main job's monitor records.
#[test]
fn foxglove_layout_opens_the_recorded_topics() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../config/foxglove_ctf.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let panels = v["configById"].as_object().unwrap();
    let scene = &panels["3D!ctf"];
    assert_eq!(scene["followTf"], "map");
    assert_eq!(scene["topics"]["/markers"]["visible"], true);
    let plot = &panels["Plot!pushtime"]["paths"][0]["value"];
    assert!(
        plot.as_str().unwrap().starts_with("/episode_event"),
        "{plot}"
    );
    let monitor = include_str!("../src/bin/eslas_monitor.rs");
    for topic in ["\"markers\"", "\"episode_event\"", "\"skill_status\""] {
        assert!(
            monitor.contains(topic),
            "the monitor does not record {topic}"
        );
    }
}
