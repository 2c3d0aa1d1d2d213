//! Capture-The-Flag simulator on rapier2d, and the bridge to other ROS 2 robots
