# World variant: the goal base on the other side of the arena (x mirrored), m.
eslas_sim:
  ros__parameters:
    goal_x_m: -1.5
    goal_y_m: 1.5
