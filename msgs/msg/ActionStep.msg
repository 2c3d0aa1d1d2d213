# One step <l_R, t_R, s_R, l_A> of a complex action (paper IV-E.2, Eq. 24-26, Fig. 9).
# success_threshold: t_R; precondition_threshold: s_R.
Reference[] references
float64 success_threshold
float64 precondition_threshold
WeightedAction[] actions
