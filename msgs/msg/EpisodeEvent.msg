# The end of one push episode in the simulator.
# episode: index from 0; outcome: DELIVERED (a puck reached the goal), TIMEOUT or RESET;
# duration_s: sim seconds since the episode began; object_id: the puck concerned.
uint8 DELIVERED=0
uint8 TIMEOUT=1
uint8 RESET=2
builtin_interfaces/Time stamp
uint64 tick
uint32 episode
uint8 outcome
float64 duration_s
string object_id
