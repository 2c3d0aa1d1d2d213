# ESLAS Capture-The-Flag configuration: ROS 2 parameter file for every node of the set.
# Start any node with:  <node> --ros-args --params-file config/ctf.yaml
# Each node reads its own section (node name) plus the shared "/**" section.

/**:
  ros__parameters:
    use_sim_time: true

# --- eslas_sim (sim_bridge) ------------------------------------------------
eslas_sim:
  ros__parameters:
    lockstep: false

# --- eslas_motivation --------------------------------------------------------
eslas_motivation:
  ros__parameters:
    lockstep: false

# --- eslas_strategy ----------------------------------------------------------
eslas_strategy:
  ros__parameters:
    lockstep: false

# --- eslas_amaf --------------------------------------------------------------
eslas_amaf:
  ros__parameters:
    lockstep: false
