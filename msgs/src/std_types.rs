//! The standard ROS 2 messages the ESLAS nodes use, with their exact ROS 2 names.

/// Implements [`crate::RosMessage`] for a type.
macro_rules! ros_message {
    ($ty:ty, $pkg:literal, $name:literal, $def:expr) => {
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const DEFINITION: &'static str = $def;
        }
    };
    ($ty:ty, $pkg:literal, $name:literal, $def:expr, validate: $check:path) => {
        impl $crate::RosMessage for $ty {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
            const DEFINITION: &'static str = $def;
            fn validate(&self) -> Result<(), $crate::validate::Invalid> {
                $check(self)
            }
        }
    };
}
pub(crate) use ros_message;

/// `builtin_interfaces`.
pub mod builtin_interfaces {
    use serde::{Deserialize, Serialize};

    /// `builtin_interfaces/msg/Time`: seconds and nanoseconds since the epoch (or since sim start).
    #[derive(
        Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
    )]
    pub struct Time {
        /// Whole seconds.
        pub sec: i32,
        /// Nanoseconds, in [0, 1e9).
        pub nanosec: u32,
    }
    super::ros_message!(
        Time,
        "builtin_interfaces",
        "Time",
        "int32 sec\nuint32 nanosec\n"
    );

    impl Time {
        /// Time from whole seconds and nanoseconds (`nanosec` in [0, 1e9)).
        pub const fn new(sec: i32, nanosec: u32) -> Self {
            Self { sec, nanosec }
        }
        /// Time from seconds (as f64); negative or non-finite values give zero.
        pub fn from_secs_f64(seconds: f64) -> Self {
            if !seconds.is_finite() || seconds <= 0.0 {
                return Self::default();
            }
            let sec = seconds.floor();
            let mut nanosec = ((seconds - sec) * 1e9).round() as u64;
            let mut sec = sec as i64;
            if nanosec >= 1_000_000_000 {
                nanosec -= 1_000_000_000;
                sec += 1;
            }
            Self {
                sec: sec.min(i32::MAX as i64) as i32,
                nanosec: nanosec as u32,
            }
        }
        /// Time from whole nanoseconds.
        pub fn from_nanos(nanos: u64) -> Self {
            Self {
                sec: (nanos / 1_000_000_000).min(i32::MAX as u64) as i32,
                nanosec: (nanos % 1_000_000_000) as u32,
            }
        }
        /// Total nanoseconds (0 for negative times).
        pub fn as_nanos(&self) -> u64 {
            if self.sec < 0 {
                0
            } else {
                self.sec as u64 * 1_000_000_000 + self.nanosec as u64
            }
        }
        /// Seconds as f64.
        pub fn as_secs_f64(&self) -> f64 {
            self.sec as f64 + self.nanosec as f64 * 1e-9
        }
    }

    /// `builtin_interfaces/msg/Duration`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    pub struct Duration {
        /// Whole seconds.
        pub sec: i32,
        /// Nanoseconds, in [0, 1e9).
        pub nanosec: u32,
    }
    impl Duration {
        /// Duration from whole seconds and nanoseconds (`nanosec` in [0, 1e9)).
        pub const fn new(sec: i32, nanosec: u32) -> Self {
            Self { sec, nanosec }
        }
        /// Duration from seconds (as f64), negative allowed: `sec` is the floor and `nanosec`
        /// the non-negative rest, as in ROS 2 (-1.7 s is `{sec: -2, nanosec: 3e8}`).
        /// Non-finite values give zero; values beyond the i32 range saturate.
        pub fn from_secs_f64(seconds: f64) -> Self {
            if !seconds.is_finite() {
                return Self::default();
            }
            let floor = seconds.floor();
            let mut nanosec = ((seconds - floor) * 1e9).round() as i64;
            let mut sec = floor as i64;
            if nanosec >= 1_000_000_000 {
                nanosec -= 1_000_000_000;
                sec += 1;
            }
            if sec > i32::MAX as i64 {
                return Self {
                    sec: i32::MAX,
                    nanosec: 999_999_999,
                };
            }
            if sec < i32::MIN as i64 {
                return Self {
                    sec: i32::MIN,
                    nanosec: 0,
                };
            }
            Self {
                sec: sec as i32,
                nanosec: nanosec as u32,
            }
        }
        /// Seconds as f64.
        pub fn as_secs_f64(&self) -> f64 {
            self.sec as f64 + self.nanosec as f64 * 1e-9
        }
    }
    super::ros_message!(
        Duration,
        "builtin_interfaces",
        "Duration",
        "int32 sec\nuint32 nanosec\n"
    );
}

/// `std_msgs`.
pub mod std_msgs {
    use super::builtin_interfaces::Time;
    use serde::{Deserialize, Serialize};

    pub use super::color::ColorRGBA;

    /// `std_msgs/msg/Header`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct Header {
        /// Time of the data.
        pub stamp: Time,
        /// Coordinate frame of the data.
        pub frame_id: String,
    }
    impl Header {
        /// A header for data of frame `frame_id` at `stamp`.
        pub fn new(stamp: Time, frame_id: impl Into<String>) -> Self {
            Self {
                stamp,
                frame_id: frame_id.into(),
            }
        }
    }
    super::ros_message!(
        Header,
        "std_msgs",
        "Header",
        "builtin_interfaces/Time stamp\nstring frame_id\n"
    );
}

/// `std_msgs/msg/ColorRGBA` (in module [`std_msgs`]).
pub mod color {
    use serde::{Deserialize, Serialize};

    /// `std_msgs/msg/ColorRGBA`: a colour, each channel in [0, 1].
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct ColorRGBA {
        /// Red, [0, 1].
        pub r: f32,
        /// Green, [0, 1].
        pub g: f32,
        /// Blue, [0, 1].
        pub b: f32,
        /// Opacity, [0, 1] (0 is invisible).
        pub a: f32,
    }
    impl ColorRGBA {
        /// An opaque-or-not colour.
        pub const fn new(r: f32, g: f32, b: f32, a: f32) -> Self {
            Self { r, g, b, a }
        }
    }
    super::ros_message!(
        ColorRGBA,
        "std_msgs",
        "ColorRGBA",
        "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n"
    );
}

/// `geometry_msgs`.
pub mod geometry_msgs {
    use super::std_msgs::Header;
    use serde::{Deserialize, Serialize};

    /// `geometry_msgs/msg/Vector3`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Vector3 {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
    }
    impl Vector3 {
        /// A vector.
        pub const fn new(x: f64, y: f64, z: f64) -> Self {
            Self { x, y, z }
        }
    }
    super::ros_message!(
        Vector3,
        "geometry_msgs",
        "Vector3",
        "float64 x\nfloat64 y\nfloat64 z\n"
    );

    /// `geometry_msgs/msg/Point`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Point {
        /// x, metres.
        pub x: f64,
        /// y, metres.
        pub y: f64,
        /// z, metres.
        pub z: f64,
    }
    impl Point {
        /// A point, metres.
        pub const fn new(x_m: f64, y_m: f64, z_m: f64) -> Self {
            Self {
                x: x_m,
                y: y_m,
                z: z_m,
            }
        }
    }
    super::ros_message!(
        Point,
        "geometry_msgs",
        "Point",
        "float64 x\nfloat64 y\nfloat64 z\n"
    );

    /// `geometry_msgs/msg/Quaternion`.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Quaternion {
        /// x.
        pub x: f64,
        /// y.
        pub y: f64,
        /// z.
        pub z: f64,
        /// w.
        pub w: f64,
    }
    impl Default for Quaternion {
        fn default() -> Self {
            Self {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }
        }
    }
    impl Quaternion {
        /// Rotation by `yaw_rad` about z.
        pub fn from_yaw(yaw_rad: f64) -> Self {
            let h = 0.5 * yaw_rad;
            Self {
                x: 0.0,
                y: 0.0,
                z: h.sin(),
                w: h.cos(),
            }
        }
        /// Yaw (rotation about z) in radians.
        pub fn yaw(&self) -> f64 {
            (2.0 * (self.w * self.z + self.x * self.y))
                .atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
        }
    }
    super::ros_message!(
        Quaternion,
        "geometry_msgs",
        "Quaternion",
        "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    );

    /// `geometry_msgs/msg/Pose`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Pose {
        /// Position, metres.
        pub position: Point,
        /// Orientation.
        pub orientation: Quaternion,
    }
    impl Pose {
        /// A pose in the plane: position `(x_m, y_m, 0)`, rotation `yaw_rad` about z.
        pub fn planar(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
            Self {
                position: Point::new(x_m, y_m, 0.0),
                orientation: Quaternion::from_yaw(yaw_rad),
            }
        }
    }
    super::ros_message!(
        Pose,
        "geometry_msgs",
        "Pose",
        "Point position\nQuaternion orientation\n"
    );

    /// `geometry_msgs/msg/PoseStamped`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct PoseStamped {
        /// Header.
        pub header: Header,
        /// Pose.
        pub pose: Pose,
    }
    super::ros_message!(
        PoseStamped,
        "geometry_msgs",
        "PoseStamped",
        "std_msgs/Header header\nPose pose\n"
    );

    /// `geometry_msgs/msg/Twist`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Twist {
        /// Linear velocity, m/s.
        pub linear: Vector3,
        /// Angular velocity, rad/s.
        pub angular: Vector3,
    }
    impl Twist {
        /// A velocity in the plane: `linear_mps` along x, `angular_radps` about z.
        pub const fn planar(linear_mps: f64, angular_radps: f64) -> Self {
            Self {
                linear: Vector3::new(linear_mps, 0.0, 0.0),
                angular: Vector3::new(0.0, 0.0, angular_radps),
            }
        }
    }
    super::ros_message!(
        Twist,
        "geometry_msgs",
        "Twist",
        "Vector3 linear\nVector3 angular\n"
    );

    /// `geometry_msgs/msg/Transform`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Transform {
        /// Translation, metres.
        pub translation: Vector3,
        /// Rotation.
        pub rotation: Quaternion,
    }
    super::ros_message!(
        Transform,
        "geometry_msgs",
        "Transform",
        "Vector3 translation\nQuaternion rotation\n"
    );

    /// `geometry_msgs/msg/TransformStamped`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct TransformStamped {
        /// Header (frame_id = parent frame).
        pub header: Header,
        /// Child frame.
        pub child_frame_id: String,
        /// The transform.
        pub transform: Transform,
    }
    super::ros_message!(
        TransformStamped,
        "geometry_msgs",
        "TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\nTransform transform\n"
    );

    /// A row-major 6x6 covariance matrix, `float64[36]` on the wire (serde's derive stops at 32
    /// elements, so this newtype serialises itself as a fixed-size tuple: no count, as CDR wants).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Covariance(pub [f64; 36]);
    impl Default for Covariance {
        fn default() -> Self {
            Self([0.0; 36])
        }
    }
    impl serde::Serialize for Covariance {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            use serde::ser::SerializeTuple;
            let mut t = s.serialize_tuple(36)?;
            for v in &self.0 {
                t.serialize_element(v)?;
            }
            t.end()
        }
    }
    impl<'de> serde::Deserialize<'de> for Covariance {
        fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            struct V;
            impl<'de> serde::de::Visitor<'de> for V {
                type Value = Covariance;
                fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                    f.write_str("36 float64 values")
                }
                fn visit_seq<A: serde::de::SeqAccess<'de>>(
                    self,
                    mut seq: A,
                ) -> Result<Covariance, A::Error> {
                    let mut out = [0.0; 36];
                    for (i, slot) in out.iter_mut().enumerate() {
                        *slot = seq
                            .next_element()?
                            .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                    }
                    Ok(Covariance(out))
                }
            }
            d.deserialize_tuple(36, V)
        }
    }

    /// `geometry_msgs/msg/PoseWithCovariance`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct PoseWithCovariance {
        /// Pose.
        pub pose: Pose,
        /// Covariance (x, y, z, rot x, rot y, rot z).
        pub covariance: Covariance,
    }
    super::ros_message!(
        PoseWithCovariance,
        "geometry_msgs",
        "PoseWithCovariance",
        "Pose pose\nfloat64[36] covariance\n"
    );

    /// `geometry_msgs/msg/TwistWithCovariance`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct TwistWithCovariance {
        /// Twist.
        pub twist: Twist,
        /// Covariance.
        pub covariance: Covariance,
    }
    super::ros_message!(
        TwistWithCovariance,
        "geometry_msgs",
        "TwistWithCovariance",
        "Twist twist\nfloat64[36] covariance\n"
    );
}

/// `nav_msgs`.
pub mod nav_msgs {
    use super::geometry_msgs::{PoseWithCovariance, TwistWithCovariance};
    use super::std_msgs::Header;
    use serde::{Deserialize, Serialize};

    /// `nav_msgs/msg/Odometry`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct Odometry {
        /// Header (frame_id = odom).
        pub header: Header,
        /// Child frame (base_link).
        pub child_frame_id: String,
        /// Pose in header.frame_id.
        pub pose: PoseWithCovariance,
        /// Twist in child_frame_id.
        pub twist: TwistWithCovariance,
    }
    super::ros_message!(
        Odometry,
        "nav_msgs",
        "Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n"
    );
}

/// `tf2_msgs`.
pub mod tf2_msgs {
    use super::geometry_msgs::TransformStamped;
    use serde::{Deserialize, Serialize};

    /// `tf2_msgs/msg/TFMessage`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct TFMessage {
        /// Transforms.
        pub transforms: Vec<TransformStamped>,
    }
    super::ros_message!(
        TFMessage,
        "tf2_msgs",
        "TFMessage",
        "geometry_msgs/TransformStamped[] transforms\n"
    );
}

/// `rosgraph_msgs`.
pub mod rosgraph_msgs {
    use super::builtin_interfaces::Time;
    use serde::{Deserialize, Serialize};

    /// `rosgraph_msgs/msg/Clock`: the sim time, on `/clock`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct Clock {
        /// Current sim time.
        pub clock: Time,
    }
    super::ros_message!(
        Clock,
        "rosgraph_msgs",
        "Clock",
        "builtin_interfaces/Time clock\n",
        validate: crate::validate::clock
    );
}

/// `sensor_msgs` (the one type `visualization_msgs/Marker` needs).
pub mod sensor_msgs {
    use super::std_msgs::Header;
    use serde::{Deserialize, Serialize};

    /// `sensor_msgs/msg/CompressedImage` (a marker's texture; empty in ESLAS markers).
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct CompressedImage {
        /// Header.
        pub header: Header,
        /// `jpeg`, `png`, ...
        pub format: String,
        /// The image bytes.
        pub data: Vec<u8>,
    }
    super::ros_message!(
        CompressedImage,
        "sensor_msgs",
        "CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n"
    );
}

/// `visualization_msgs` (ROS 2 Jazzy layout): what RViz and Foxglove draw.
pub mod visualization_msgs {
    use super::builtin_interfaces::Duration;
    use super::color::ColorRGBA;
    use super::geometry_msgs::{Point, Pose, Vector3};
    use super::sensor_msgs::CompressedImage;
    use super::std_msgs::Header;
    use serde::{Deserialize, Serialize};

    /// `visualization_msgs/msg/UVCoordinate`.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
    pub struct UVCoordinate {
        /// u.
        pub u: f32,
        /// v.
        pub v: f32,
    }
    super::ros_message!(
        UVCoordinate,
        "visualization_msgs",
        "UVCoordinate",
        "float32 u\nfloat32 v\n"
    );

    /// `visualization_msgs/msg/MeshFile`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct MeshFile {
        /// File name.
        pub filename: String,
        /// Its bytes.
        pub data: Vec<u8>,
    }
    super::ros_message!(
        MeshFile,
        "visualization_msgs",
        "MeshFile",
        "string filename\nuint8[] data\n"
    );

    /// `visualization_msgs/msg/Marker`: one shape in a frame (sizes in m).
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct Marker {
        /// Frame and time.
        pub header: Header,
        /// Namespace: with `id`, the marker's identity.
        pub ns: String,
        /// Id in `ns`.
        pub id: i32,
        /// Shape: [`Marker::CUBE`], [`Marker::CYLINDER`], ...
        pub r#type: i32,
        /// [`Marker::ADD`] (add or modify), [`Marker::DELETE`], [`Marker::DELETEALL`].
        pub action: i32,
        /// Pose of the shape's centre, m.
        pub pose: Pose,
        /// Size, m (for text, `z` is the letter height).
        pub scale: Vector3,
        /// Colour.
        pub color: ColorRGBA,
        /// How long it is shown (0: until replaced).
        pub lifetime: Duration,
        /// Re-transform with the frame every frame.
        pub frame_locked: bool,
        /// Points of line and list shapes, m.
        pub points: Vec<Point>,
        /// Per-point colours.
        pub colors: Vec<ColorRGBA>,
        /// Texture resource (unused here).
        pub texture_resource: String,
        /// Texture (unused here).
        pub texture: CompressedImage,
        /// Texture coordinates (unused here).
        pub uv_coordinates: Vec<UVCoordinate>,
        /// Text of [`Marker::TEXT_VIEW_FACING`].
        pub text: String,
        /// Mesh resource (unused here).
        pub mesh_resource: String,
        /// Mesh file (unused here).
        pub mesh_file: MeshFile,
        /// Use the mesh's materials.
        pub mesh_use_embedded_materials: bool,
    }
    impl Marker {
        /// A box.
        pub const CUBE: i32 = 1;
        /// A sphere.
        pub const SPHERE: i32 = 2;
        /// A cylinder (axis z).
        pub const CYLINDER: i32 = 3;
        /// A line through `points`.
        pub const LINE_STRIP: i32 = 4;
        /// Text facing the viewer.
        pub const TEXT_VIEW_FACING: i32 = 9;
        /// Add or modify.
        pub const ADD: i32 = 0;
        /// Delete this marker.
        pub const DELETE: i32 = 2;
        /// Delete every marker of the namespace (all namespaces when `ns` is empty).
        pub const DELETEALL: i32 = 3;
    }
    super::ros_message!(
        Marker,
        "visualization_msgs",
        "Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ARROW_STRIP=12\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nUVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nMeshFile mesh_file\nbool mesh_use_embedded_materials\n"
    );

    /// `visualization_msgs/msg/MarkerArray`.
    #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
    pub struct MarkerArray {
        /// The markers.
        pub markers: Vec<Marker>,
    }
    super::ros_message!(
        MarkerArray,
        "visualization_msgs",
        "MarkerArray",
        "Marker[] markers\n"
    );
}

/// `std_srvs`.
pub mod std_srvs {
    use serde::{Deserialize, Serialize};

    /// `std_srvs/srv/Empty` request (an empty structure carries one dummy byte on the wire).
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    pub struct EmptyRequest {
        /// Placeholder required by the IDL mapping of empty structures.
        pub structure_needs_at_least_one_member: u8,
    }
    /// `std_srvs/srv/Empty` response.
    #[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
    pub struct EmptyResponse {
        /// Placeholder required by the IDL mapping of empty structures.
        pub structure_needs_at_least_one_member: u8,
    }
}

#[cfg(test)]
mod tests {
    use super::builtin_interfaces::{Duration, Time};
    use super::geometry_msgs::{Pose, Twist};
    use super::std_msgs::Header;

    #[test]
    fn time_constructors() {
        assert_eq!(Time::new(3, 5), Time { sec: 3, nanosec: 5 });
        assert_eq!(Time::from_secs_f64(1.5), Time::new(1, 500_000_000));
        assert_eq!(Time::from_secs_f64(-1.0), Time::default());
        assert_eq!(Time::from_nanos(2_000_000_001).as_nanos(), 2_000_000_001);
    }

    #[test]
    fn duration_follows_ros2_negative_convention() {
        assert_eq!(
            Duration::from_secs_f64(-1.7),
            Duration::new(-2, 300_000_000)
        );
        assert_eq!(Duration::from_secs_f64(1.7), Duration::new(1, 700_000_000));
        assert_eq!(Duration::from_secs_f64(0.9999999999), Duration::new(1, 0));
        assert_eq!(Duration::from_secs_f64(f64::NAN), Duration::default());
        assert_eq!(Duration::from_secs_f64(1e12).sec, i32::MAX);
        assert_eq!(Duration::from_secs_f64(-1e12), Duration::new(i32::MIN, 0));
        assert!((Duration::new(-2, 300_000_000).as_secs_f64() + 1.7).abs() < 1e-12);
    }

    #[test]
    fn planar_helpers() {
        let p = Pose::planar(1.0, -2.0, 0.5);
        assert_eq!((p.position.x, p.position.y, p.position.z), (1.0, -2.0, 0.0));
        assert!((p.orientation.yaw() - 0.5).abs() < 1e-12);
        let t = Twist::planar(0.3, -1.2);
        assert_eq!(
            (t.linear.x, t.angular.z, t.linear.y, t.angular.x),
            (0.3, -1.2, 0.0, 0.0)
        );
        assert_eq!(Header::new(Time::new(1, 2), "odom").frame_id, "odom");
    }
}
