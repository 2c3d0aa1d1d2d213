# The strategy layer's choice (paper III-B, IV-D): run skill skill_id on the target objects,
# or "train" to let AMAF practise what it chooses.
# command_id: increases by one with every command the strategy issues (0 = none yet).
# deadline_s: the ERROR MINIMIZER's search time per decision, in seconds (IV-D); 0 = node default.
string TRAIN="train"
builtin_interfaces/Time stamp
uint64 tick
uint64 command_id
string skill_id
string[] targets
float64 deadline_s
