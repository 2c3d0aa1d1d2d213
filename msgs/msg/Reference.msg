# One reference <c, p, t, w> of a complex action step (paper IV-E.2, Fig. 9):
# control c applied to property p of the target object with index target_index, weight w.
# relative_to_index >= 0: the value is p of that target minus p of target relative_to_index
# (wrapped to (-pi, pi] for an angle): a relation between two targets; -1: p itself.
string control
string property
uint32 target_index
float64 weight
int32 relative_to_index
