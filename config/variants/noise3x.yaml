# World variant: perception noise three times the default: 0.06 rad on angles, 0.06 m on
# distances (Gaussian sigma).
eslas_sim:
  ros__parameters:
    noise_angle_rad: 0.06
    noise_distance_m: 0.06
