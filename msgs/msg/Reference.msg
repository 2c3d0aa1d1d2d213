# One reference <c, p, t, w> of a complex action step (paper IV-E.2, Fig. 9):
# control c applied to property p of the target object with index target_index, weight w.
string control
string property
uint32 target_index
float64 weight
