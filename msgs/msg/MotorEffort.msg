# Low-level output of the skill layer (paper IV-C): one effort per actuator (degree of freedom),
# each in [-100, 100] percent of that actuator's maximum. In CTF: [tangent speed, rotation speed].
# tick: the tick of the Perception this effort answers.
builtin_interfaces/Time stamp
uint64 tick
float64[] effort
