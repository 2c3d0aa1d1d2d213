//! ROS 2 node runtime shared by every ESLAS node: --ros-args, parameters, names, QoS, time, logging, lockstep protocol
