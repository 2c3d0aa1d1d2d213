cmake_minimum_required(VERSION 3.8)
project(eslas_msgs)

# The ESLAS interface package. The same msg/*.msg files define the Rust types of the
# eslas_msgs crate (src/eslas.rs); tests/cdr_agreement.rs checks both agree on the wire.

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ActionStep.msg"
  "msg/DriveState.msg"
  "msg/EpisodeEvent.msg"
  "msg/Motivation.msg"
  "msg/MotorEffort.msg"
  "msg/Perception.msg"
  "msg/PerceptionTuple.msg"
  "msg/Reference.msg"
  "msg/SkillCatalog.msg"
  "msg/SkillCommand.msg"
  "msg/SkillDefinition.msg"
  "msg/SkillStatus.msg"
  "msg/StrategyState.msg"
  "msg/WeightedAction.msg"
  DEPENDENCIES builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
