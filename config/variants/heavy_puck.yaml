# World variant: a heavier puck with more friction (3 x the mass, twice the floor damping
# and the contact friction).
eslas_sim:
  ros__parameters:
    puck_mass_kg: 1.5            # kg
    puck_linear_damping: 4.0     # 1/s
    puck_angular_damping: 4.0    # 1/s
    friction: 0.6                # friction coefficient of every contact
