# Everything the robot perceives at one tick: a list of object/property tuples (paper IV-B).
# stamp: sim time (or wall time in free-running mode with use_sim_time false) of the observation.
# tick: the lockstep tick this perception belongs to (counts simulator steps from 0).
builtin_interfaces/Time stamp
uint64 tick
PerceptionTuple[] tuples
