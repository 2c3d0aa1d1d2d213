//! ROS 2 message types of the ESLAS node set, as plain serde structs.
//!
//! Every struct follows its `.msg` file field for field, in order, so that the CDR
//! encoding used by ros2-client (the `cdr-encoding` crate) produces the bytes a ROS 2
//! node expects. The ESLAS messages live in [`eslas`] and mirror `msgs/msg/*.msg`;
//! the standard ROS 2 messages the nodes use live in modules named after their ROS 2
//! packages.
//!
//! Each message implements [`RosMessage`], which names its ROS 2 type and carries its
//! `.msg` definition (used for the DDS type name and for MCAP schemas).

#![warn(missing_docs)]

pub mod eslas;
pub mod schema;
pub mod std_types;
pub mod validate;

pub use eslas::*;
pub use std_types::{
    builtin_interfaces, geometry_msgs, nav_msgs, rosgraph_msgs, sensor_msgs, std_msgs, std_srvs,
    tf2_msgs, visualization_msgs,
};

/// A ROS 2 message type: its package, name and `.msg` definition.
pub trait RosMessage {
    /// ROS 2 package, e.g. `"geometry_msgs"`.
    const PACKAGE: &'static str;
    /// Type name inside the package, e.g. `"Twist"`.
    const NAME: &'static str;
    /// The `.msg` text of this type (without its dependencies).
    const DEFINITION: &'static str;

    /// The full ROS 2 name, `pkg/msg/Name`.
    fn ros_type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The DDS type name, `pkg::msg::dds_::Name_`.
    fn dds_type_name() -> String {
        format!("{}::msg::dds_::{}_", Self::PACKAGE, Self::NAME)
    }

    /// Checks what the wire format cannot express (a valid time, finite values, known
    /// constants, a consistent tick): a decoded sample that fails is dropped by the
    /// receiving node before it can take a real message's place ([`validate`]). Default:
    /// every value is valid.
    fn validate(&self) -> Result<(), validate::Invalid> {
        Ok(())
    }

    /// The complete `ros2msg` schema of this type for MCAP / rosbag2: its definition followed
    /// by every dependency, as rosbag2 writes it (see [`schema`]). Errors name a dependency
    /// this crate does not define.
    fn ros2msg_schema() -> Result<String, schema::SchemaError> {
        schema::ros2msg_schema(Self::PACKAGE, Self::NAME, Self::DEFINITION)
    }
}
