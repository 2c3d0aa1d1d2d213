# World variant: an 8 x 8 m arena with the goal base moved (evaluation only, never tuned on).
# Applied after config/ctf.yaml: eslas_experiment --variant config/variants/arena8.yaml,
# or a second --params-file for the nodes.
eslas_sim:
  ros__parameters:
    arena_width_m: 8.0           # inner arena size, m
    arena_height_m: 8.0
    goal_x_m: 2.5                # goal base centre, m
    goal_y_m: -2.0
