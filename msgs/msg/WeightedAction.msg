# One weighted basic action <c_a, p_a, t_a, cf_a> of a complex action step (paper IV-E.2, Fig. 9).
# The coefficient function cf_a(V_pl) = start + f_s(V_pl) * scale, with f_s the shape function
# named shape (Eq. 25), clamped to [0, 1].
# relative_to_index >= 0: the action is on the relation of target_index to target
# relative_to_index named by relation, with beyond_m (m), as in Reference.msg; -1: on p
# itself (relation empty).
string control
string property
uint32 target_index
string shape
float64 scale
float64 start
int32 relative_to_index
string relation
float64 beyond_m
