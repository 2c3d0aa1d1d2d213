# One step <l_R, t_R, s_R, l_A> of a complex action (paper IV-E.2, Eq. 24-26, Fig. 9).
# success_threshold: t_R; precondition_threshold: s_R.
# keep_out_index >= 0: on the way, property keep_out_property of that target stays at or
# above keep_out_min (in the property's unit; a soft constraint of the ERROR MINIMIZER);
# -1: no keep-out.
Reference[] references
float64 success_threshold
float64 precondition_threshold
WeightedAction[] actions
int32 keep_out_index
string keep_out_property
float64 keep_out_min
