# World variant: a slower robot: 0.3 m/s and 1.0 rad/s at effort 100 %.
eslas_sim:
  ros__parameters:
    max_speed_mps: 0.3           # tangent speed at effort 100 %, m/s
    max_turn_rate_radps: 1.0     # rotation speed at effort 100 %, rad/s
