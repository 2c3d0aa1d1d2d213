# One reference <c, p, t, w> of a complex action step (paper IV-E.2, Fig. 9):
# control c applied to property p of the target object with index target_index, weight w.
# relative_to_index >= 0: the value relates target_index to target relative_to_index, as
# relation says; -1: p itself (relation empty).
# relation "difference": p of target_index minus p of target relative_to_index (wrapped
#   to (-pi, pi] for an angle).
# relation "beyond": p of the point beyond_m metres beyond target_index on the line from
#   target relative_to_index, in the robot's frame; p is an angle (its bearing, rad) or a
#   distance (m).
string control
string property
uint32 target_index
float64 weight
int32 relative_to_index
string relation
float64 beyond_m
