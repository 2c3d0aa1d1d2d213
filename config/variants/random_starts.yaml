# World variant: the robot starts (and restarts after a reset) at a random free pose.
eslas_sim:
  ros__parameters:
    robot_start_random: true
