//! CDR agreement between our Rust types and an independent implementation.
//!
//! For sample values of every message of this crate (every `eslas_msgs` type and every
//! standard type), this test serialises with `cdr-encoding` (the encoder ros2-client uses,
//! through rustdds' `CDRSerializerAdapter<_, LittleEndian>`), prepends the encapsulation
//! header `00 01 00 00` (CDR_LE), and asks the Python library `rosbags` (which parses
//! `msgs/msg/*.msg` itself and has the ROS 2 Jazzy standard types built in) to
//!
//! * serialise the same values: the bytes must equal ours (body, and the first two header
//!   bytes; real ROS 2 may set the option bytes), and ours must decode them back to the value;
//! * decode our bytes: it must give back the value;
//! * parse our `ros2msg` schema text (MCAP / rosbag2): every type it defines must equal
//!   rosbags' definition.
//!
//! One Python process handles every case. The interpreter is
//! `eslas_runtime::test_support::python` (a dev-dependency): `$ESLAS_PYTHON`, else
//! `.venv/bin/python`, else the one `launch_scripts/setup_venv.sh` prints (it installs the
//! pinned rosbags). Without Python this test fails: it never passes without having compared.

use byteorder::LittleEndian;
use eslas_msgs::builtin_interfaces::{Duration, Time};
use eslas_msgs::geometry_msgs::{
    Covariance, Point, Pose, PoseStamped, PoseWithCovariance, Quaternion, Transform,
    TransformStamped, Twist, TwistWithCovariance, Vector3,
};
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::rosgraph_msgs::Clock;
use eslas_msgs::sensor_msgs::CompressedImage;
use eslas_msgs::std_msgs::{ColorRGBA, Header};
use eslas_msgs::std_srvs::{EmptyRequest, EmptyResponse};
use eslas_msgs::tf2_msgs::TFMessage;
use eslas_msgs::visualization_msgs::{Marker, MarkerArray, MeshFile, UVCoordinate};
use eslas_msgs::*;
use eslas_runtime::test_support::python;
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::fmt::Debug;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The encapsulation header ros2-client writes: CDR little endian, no options.
const CDR_LE_HEADER: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// Checks rosbags' answer for one case; returns the problems found.
type Check = Box<dyn Fn(&[u8], &Value) -> Vec<String>>;

/// One sample value, serialised by us, with what to check on rosbags' answer.
struct Case {
    label: String,
    /// ROS 2 type rosbags handles it as, `pkg/msg/Name`.
    wire_type: String,
    value: Value,
    rust_cdr: Vec<u8>,
    schema: Option<String>,
    check: Check,
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("msgs/ has a parent")
        .to_path_buf()
}

fn to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn from_hex(hex: &str) -> Vec<u8> {
    assert!(hex.len().is_multiple_of(2), "odd hex length");
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).expect("hex digit"))
        .collect()
}

/// A case for a type rosbags knows as `wire_type`, with an optional schema to cross-check.
fn case_as<T>(label: &str, wire_type: &str, schema: Option<String>, value: T) -> Case
where
    T: Serialize + DeserializeOwned + PartialEq + Debug + 'static,
{
    let mut rust_cdr = CDR_LE_HEADER.to_vec();
    rust_cdr
        .extend(cdr_encoding::to_vec::<T, LittleEndian>(&value).expect("cdr-encoding serialises"));
    let json_value = serde_json::to_value(&value).expect("value to JSON");
    let ours = rust_cdr.clone();
    let check: Check = Box::new(move |rosbags_cdr: &[u8], decoded: &Value| {
        let mut problems = Vec::new();
        // 1. rosbags' bytes equal ours (header's first two bytes, and the body).
        if rosbags_cdr.len() < 4 || rosbags_cdr[..2] != ours[..2] {
            problems.push(format!(
                "header differs: rosbags {:02x?}, ours {:02x?}",
                &rosbags_cdr[..4.min(rosbags_cdr.len())],
                &ours[..4]
            ));
        } else if rosbags_cdr[4..] != ours[4..] {
            let first = rosbags_cdr[4..]
                .iter()
                .zip(&ours[4..])
                .position(|(a, b)| a != b);
            problems.push(format!(
                "body differs (rosbags {} bytes, ours {}; first difference at body offset {:?}):\n  rosbags {}\n  ours    {}",
                rosbags_cdr.len() - 4,
                ours.len() - 4,
                first,
                to_hex(&rosbags_cdr[4..]),
                to_hex(&ours[4..])
            ));
        }
        // 2. We decode rosbags' bytes back to the value, consuming all of them.
        if rosbags_cdr.len() >= 4 {
            match cdr_encoding::from_bytes::<T, LittleEndian>(&rosbags_cdr[4..]) {
                Ok((back, used)) => {
                    if back != value {
                        problems.push(format!(
                            "decoding rosbags' bytes gave {back:?}, expected {value:?}"
                        ));
                    }
                    if used != rosbags_cdr.len() - 4 {
                        problems.push(format!(
                            "decoding used {used} of {} body bytes",
                            rosbags_cdr.len() - 4
                        ));
                    }
                }
                Err(e) => problems.push(format!("cdr-encoding cannot decode rosbags' bytes: {e}")),
            }
        }
        // 3. rosbags decoded our bytes back to the value.
        match serde_json::from_value::<T>(decoded.clone()) {
            Ok(back) if back == value => {}
            Ok(back) => problems.push(format!(
                "rosbags decoded our bytes to {back:?}, expected {value:?}"
            )),
            Err(e) => problems.push(format!(
                "rosbags' decoding {decoded} does not fit the Rust type: {e}"
            )),
        }
        problems
    });
    Case {
        label: label.to_string(),
        wire_type: wire_type.to_string(),
        value: json_value,
        rust_cdr,
        schema,
        check,
    }
}

/// A case for a [`RosMessage`], checked against its own ROS 2 type and schema.
fn case<T>(label: &str, value: T) -> Case
where
    T: RosMessage + Serialize + DeserializeOwned + PartialEq + Debug + 'static,
{
    let schema =
        T::ros2msg_schema().unwrap_or_else(|e| panic!("schema of {}: {e}", T::ros_type_name()));
    case_as(label, &T::ros_type_name(), Some(schema), value)
}

fn t(sec: i32, nanosec: u32) -> Time {
    Time { sec, nanosec }
}

fn strings(items: &[&str]) -> Vec<String> {
    items.iter().map(|s| s.to_string()).collect()
}

fn covariance(scale: f64) -> Covariance {
    let mut c = [0.0; 36];
    for (i, v) in c.iter_mut().enumerate() {
        *v = (i as f64 - 17.0) * scale;
    }
    Covariance(c)
}

fn header(sec: i32, frame: &str) -> Header {
    Header {
        stamp: t(sec, 123_456_789),
        frame_id: frame.to_string(),
    }
}

fn transform_stamped(child: &str, x: f64) -> TransformStamped {
    TransformStamped {
        header: header(12, "odom"),
        child_frame_id: child.to_string(),
        transform: Transform {
            translation: Vector3 {
                x,
                y: -0.75,
                z: 0.0,
            },
            rotation: Quaternion::from_yaw(-2.5),
        },
    }
}

fn action_step(weight: f64) -> ActionStep {
    ActionStep {
        references: vec![
            Reference {
                control: "dist".into(),
                property: "distance".into(),
                target_index: 1,
                weight,
                relative_to_index: 0,
                relation: "beyond".into(),
                beyond_m: 0.6,
            },
            Reference {
                control: "turn".into(),
                property: "angle".into(),
                target_index: 0,
                weight: -weight,
                relative_to_index: -1,
                relation: String::new(),
                beyond_m: 0.0,
            },
        ],
        success_threshold: 0.05,
        precondition_threshold: -1.5,
        actions: vec![WeightedAction {
            control: "approach".into(),
            property: "distance".into(),
            target_index: 3,
            shape: "sigmoid".into(),
            scale: -0.8,
            start: 1.0,
            relative_to_index: 2,
            relation: "difference".into(),
            beyond_m: -0.0,
        }],
        keep_out_index: 1,
        keep_out_property: "distance".into(),
        keep_out_min: 0.6,
    }
}

fn skill_basic() -> SkillDefinition {
    SkillDefinition {
        id: "go_to".into(),
        kind: SkillDefinition::BASIC,
        control: "approach".into(),
        property: "distance".into(),
        targets: 1,
        default_targets: strings(&["puck0"]),
        steps: vec![],
        score: 0.875,
    }
}

fn skill_complex() -> SkillDefinition {
    SkillDefinition {
        id: "push_to_goal".into(),
        kind: SkillDefinition::COMPLEX,
        control: String::new(),
        property: String::new(),
        targets: 2,
        default_targets: strings(&["puck1", "goal"]),
        steps: vec![action_step(0.5), action_step(2.0)],
        score: -12.25,
    }
}

/// Sample values of every message, with odd-length strings, nested sequences, negatives and
/// extreme integers.
/// A marker with every field set (points and colours included).
fn marker(ns: &str, kind: i32, text: &str) -> Marker {
    Marker {
        header: header(12, "map"),
        ns: ns.into(),
        id: -4,
        r#type: kind,
        action: Marker::ADD,
        pose: Pose {
            position: Point {
                x: 1.5,
                y: -2.25,
                z: 0.1,
            },
            orientation: Quaternion::from_yaw(0.5),
        },
        scale: Vector3 {
            x: 0.3,
            y: 0.2,
            z: 0.1,
        },
        color: ColorRGBA::new(1.0, 0.8, 0.0, 1.0),
        lifetime: eslas_msgs::builtin_interfaces::Duration { sec: 1, nanosec: 5 },
        frame_locked: true,
        points: vec![Point {
            x: 1.0,
            y: 2.0,
            z: 3.0,
        }],
        colors: vec![ColorRGBA::new(0.0, 0.0, 1.0, 0.5)],
        texture_resource: String::new(),
        texture: CompressedImage::default(),
        uv_coordinates: vec![UVCoordinate { u: 0.1, v: 0.2 }],
        text: text.into(),
        mesh_resource: String::new(),
        mesh_file: MeshFile::default(),
        mesh_use_embedded_materials: false,
    }
}

fn cases() -> Vec<Case> {
    vec![
        // builtin_interfaces
        case("Time", t(-3, 999_999_999)),
        case("Time max", t(i32::MAX, 1)),
        case(
            "Duration",
            Duration {
                sec: -1,
                nanosec: 500_000_000,
            },
        ),
        // std_msgs
        case("Header", header(-7, "base_link")),
        case("Header empty frame", header(0, "")),
        // geometry_msgs
        case(
            "Vector3",
            Vector3 {
                x: 1.5,
                y: -2.25,
                z: 1e-300,
            },
        ),
        case(
            "Point",
            Point {
                x: -0.0,
                y: 3.0e8,
                z: -7.125,
            },
        ),
        case("Quaternion", Quaternion::from_yaw(2.0)),
        case(
            "Pose",
            Pose {
                position: Point {
                    x: 1.0,
                    y: -2.0,
                    z: 0.5,
                },
                orientation: Quaternion::from_yaw(-1.0),
            },
        ),
        case(
            "PoseStamped",
            PoseStamped {
                header: header(5, "map"),
                pose: Pose {
                    position: Point {
                        x: 0.25,
                        y: 0.0,
                        z: -9.0,
                    },
                    orientation: Quaternion::default(),
                },
            },
        ),
        case(
            "Twist",
            Twist {
                linear: Vector3 {
                    x: 0.3,
                    y: 0.0,
                    z: 0.0,
                },
                angular: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: -1.2,
                },
            },
        ),
        case(
            "Transform",
            Transform {
                translation: Vector3 {
                    x: -4.0,
                    y: 2.5,
                    z: 0.0,
                },
                rotation: Quaternion::from_yaw(0.3),
            },
        ),
        case("TransformStamped", transform_stamped("puck0", 1.25)),
        case(
            "PoseWithCovariance",
            PoseWithCovariance {
                pose: Pose {
                    position: Point {
                        x: 1.0,
                        y: 2.0,
                        z: 3.0,
                    },
                    orientation: Quaternion::from_yaw(0.7),
                },
                covariance: covariance(0.5),
            },
        ),
        case(
            "TwistWithCovariance",
            TwistWithCovariance {
                twist: Twist {
                    linear: Vector3 {
                        x: -0.1,
                        y: 0.0,
                        z: 0.0,
                    },
                    angular: Vector3 {
                        x: 0.0,
                        y: 0.0,
                        z: 2.0,
                    },
                },
                covariance: covariance(-0.03125),
            },
        ),
        // nav_msgs
        case(
            "Odometry",
            Odometry {
                header: header(42, "odom"),
                child_frame_id: "base_link".into(),
                pose: PoseWithCovariance {
                    pose: Pose {
                        position: Point {
                            x: 0.5,
                            y: -1.5,
                            z: 0.0,
                        },
                        orientation: Quaternion::from_yaw(3.0),
                    },
                    covariance: covariance(1.0),
                },
                twist: TwistWithCovariance {
                    twist: Twist {
                        linear: Vector3 {
                            x: 0.2,
                            y: 0.0,
                            z: 0.0,
                        },
                        angular: Vector3 {
                            x: 0.0,
                            y: 0.0,
                            z: -0.4,
                        },
                    },
                    covariance: covariance(0.001),
                },
            },
        ),
        // tf2_msgs
        case(
            "TFMessage",
            TFMessage {
                transforms: vec![
                    transform_stamped("robot", 0.5),
                    transform_stamped("goal", -3.0),
                ],
            },
        ),
        case("TFMessage empty", TFMessage { transforms: vec![] }),
        // rosgraph_msgs
        case(
            "Clock",
            Clock {
                clock: t(1_700_000_000, 5),
            },
        ),
        // std_msgs/ColorRGBA, sensor_msgs/CompressedImage, visualization_msgs (issue #32)
        case("ColorRGBA", ColorRGBA::new(0.25, 0.5, 1.0, 0.75)),
        case(
            "CompressedImage",
            CompressedImage {
                header: header(3, "map"),
                format: "png".into(),
                data: vec![1, 2, 3],
            },
        ),
        case("UVCoordinate", UVCoordinate { u: 0.5, v: -1.0 }),
        case(
            "MeshFile",
            MeshFile {
                filename: "m.dae".into(),
                data: vec![9],
            },
        ),
        case("Marker text", marker("robot", 9, "train")),
        case(
            "MarkerArray",
            MarkerArray {
                markers: vec![marker("walls", 4, ""), marker("puck0", 3, "")],
            },
        ),
        // std_srvs/srv/Empty: an empty structure, laid out like std_msgs/msg/Empty.
        case_as(
            "Empty_Request",
            "std_msgs/msg/Empty",
            None,
            EmptyRequest {
                structure_needs_at_least_one_member: 0,
            },
        ),
        case_as(
            "Empty_Response",
            "std_msgs/msg/Empty",
            None,
            EmptyResponse {
                structure_needs_at_least_one_member: 0,
            },
        ),
        // eslas_msgs
        case(
            "PerceptionTuple",
            PerceptionTuple::new("puck0", "angle", -1.25),
        ),
        case(
            "Perception",
            Perception {
                stamp: t(3, 250_000_000),
                tick: 1 << 40,
                tuples: vec![
                    PerceptionTuple::new("goal", "distance", 2.5),
                    PerceptionTuple::new("puck12", "angle", -3.0),
                    PerceptionTuple::new("rébot", "x", 0.0),
                ],
            },
        ),
        case(
            "Perception empty",
            Perception {
                stamp: t(0, 0),
                tick: 0,
                tuples: vec![],
            },
        ),
        case(
            "MotorEffort",
            MotorEffort {
                stamp: t(9, 1),
                tick: 77,
                effort: vec![-100.0, 37.5, 0.0],
            },
        ),
        case(
            "MotorEffort empty",
            MotorEffort {
                stamp: t(9, 1),
                tick: u64::MAX,
                effort: vec![],
            },
        ),
        case(
            "DriveState",
            DriveState {
                name: "energy".into(),
                mu: 0.75,
                threshold: 0.5,
                dmu_dt: -0.01,
                reward_lump: -2.0,
                reward_rate: 0.125,
            },
        ),
        case(
            "Motivation",
            Motivation {
                stamp: t(11, 999),
                tick: 1234,
                drives: vec![
                    DriveState {
                        name: "deliver".into(),
                        mu: 1.5,
                        threshold: 0.2,
                        dmu_dt: 0.003,
                        reward_lump: 10.0,
                        reward_rate: 0.0,
                    },
                    DriveState {
                        name: "curiosity".into(),
                        mu: 0.0,
                        threshold: 1.0,
                        dmu_dt: -0.5,
                        reward_lump: 0.0,
                        reward_rate: -0.25,
                    },
                ],
                selected: 1,
                selected_name: "curiosity".into(),
                wellbeing: 1.5,
            },
        ),
        case(
            "Motivation none",
            Motivation {
                stamp: t(0, 0),
                tick: 0,
                drives: vec![],
                selected: -1,
                selected_name: String::new(),
                wellbeing: 0.0,
            },
        ),
        case(
            "SkillCommand",
            SkillCommand {
                stamp: t(20, 5),
                tick: 3_000_000_007,
                command_id: 7,
                skill_id: SkillCommand::TRAIN.into(),
                targets: strings(&["puck0", "goal", "g"]),
                deadline_s: 0.05,
            },
        ),
        case(
            "SkillStatus",
            SkillStatus {
                stamp: t(21, 0),
                tick: 3_000_000_007,
                command_id: 7,
                skill_id: "push".into(),
                targets: vec![],
                status: SkillStatus::FAILURE,
                progress: 0.5,
                error: -3.75,
                catalog_version: 4,
            },
        ),
        case(
            "Reference",
            Reference {
                control: "dist".into(),
                property: "angle".into(),
                target_index: 2,
                weight: -0.5,
                relative_to_index: i32::MIN,
                relation: "beyond — ü".into(),
                beyond_m: f64::MAX,
            },
        ),
        case(
            "WeightedAction",
            WeightedAction {
                control: "turn".into(),
                property: "a".into(),
                target_index: u32::MAX,
                shape: "linear".into(),
                scale: 2.0,
                start: -0.25,
                relative_to_index: -1,
                relation: String::new(),
                beyond_m: 1e-300,
            },
        ),
        case("ActionStep", action_step(1.5)),
        case("SkillDefinition basic", skill_basic()),
        case("SkillDefinition complex", skill_complex()),
        case(
            "SkillCatalog",
            SkillCatalog {
                stamp: t(30, 1),
                version: 3,
                skills: vec![skill_basic(), skill_complex()],
            },
        ),
        case(
            "StrategyState",
            StrategyState {
                stamp: t(31, 2),
                tick: 999,
                drive: "deliver".into(),
                region: i32::MIN,
                regions: 17,
                experience: 40_000,
                value: -123.456,
                action: "push_to_goal".into(),
                targets: strings(&["puck1", "goal"]),
                command_id: 12,
                command_tick: 998,
            },
        ),
        case(
            "EpisodeEvent",
            EpisodeEvent {
                stamp: t(60, 0),
                tick: 600,
                episode: 3,
                outcome: EpisodeEvent::TIMEOUT,
                duration_s: 59.5,
                object_id: "puck2".into(),
            },
        ),
    ]
}

/// Runs the Python peer once on every case; returns its answer.
fn run_peer(cases: &[Case]) -> Value {
    let request = json!({
        "msg_dir": repo_root().join("msgs/msg"),
        "cases": cases.iter().map(|c| json!({
            "label": c.label,
            "type": c.wire_type,
            "value": c.value,
            "rust_cdr": to_hex(&c.rust_cdr),
            "schema": c.schema,
        })).collect::<Vec<_>>(),
    });
    let py = python();
    let peer = repo_root().join("msgs/tests/python/cdr_peer.py");
    let mut child = Command::new(&py)
        .arg(&peer)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| {
            panic!(
                "cannot start python {}: {e}. This test needs python with rosbags 0.11.9.",
                py.display()
            )
        });
    child
        .stdin
        .take()
        .expect("stdin piped")
        .write_all(request.to_string().as_bytes())
        .expect("write the request to the peer");
    let out = child.wait_with_output().expect("wait for the peer");
    assert!(
        out.status.success(),
        "python peer {} failed ({}):\n{}",
        peer.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "python peer printed no JSON answer ({e}):\n{}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

#[test]
fn rust_and_rosbags_agree_on_cdr_of_every_message() {
    let cases = cases();

    // Every message type of the crate has at least one case.
    let covered: BTreeSet<String> = cases.iter().map(|c| c.wire_type.clone()).collect();
    let missing: Vec<String> = schema::all_types()
        .map(|t| t.ros_type_name())
        .filter(|name| !covered.contains(name))
        .collect();
    assert!(
        missing.is_empty(),
        "message types without a CDR sample: {missing:?}"
    );

    let answer = run_peer(&cases);
    let version = answer["rosbags_version"].as_str().unwrap_or("?");
    assert_eq!(
        version, "0.11.9",
        "the agreement is established against rosbags 0.11.9"
    );
    let results = answer["cases"].as_array().expect("cases in the answer");
    assert_eq!(results.len(), cases.len(), "one answer per case");

    let mut failures = Vec::new();
    for (c, r) in cases.iter().zip(results) {
        assert_eq!(r["label"], c.label.as_str(), "answers in request order");
        let mut problems: Vec<String> = r["errors"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|e| e.as_str().unwrap_or("?").to_string())
            .collect();
        problems.extend(
            r["schema_errors"]
                .as_array()
                .into_iter()
                .flatten()
                .map(|e| format!("schema: {}", e.as_str().unwrap_or("?"))),
        );
        if let Some(hex) = r["rosbags_cdr"].as_str() {
            problems.extend((c.check)(&from_hex(hex), &r["decoded"]));
        } else if problems.is_empty() {
            problems.push("rosbags gave no bytes".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{} ({}):\n  {}",
                c.label,
                c.wire_type,
                problems.join("\n  ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases disagree:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    eprintln!("{} cases agree with rosbags {version}", cases.len());
}

#[test]
fn hex_round_trip() {
    let bytes = [0x00, 0x01, 0xab, 0xff];
    assert_eq!(to_hex(&bytes), "0001abff");
    assert_eq!(from_hex("0001abff"), bytes);
}
