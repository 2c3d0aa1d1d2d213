# The strategy layer's state, every tick (paper III-B).
# drive: the drive followed; region: the current abstract region (-1 = none yet);
# regions: number of regions; experience: number of stored interactions;
# value: V of the current region under the followed drive (Eq. 9);
# action: the skill chosen (or "train"); targets: its target objects;
# command_id / command_tick: the latest SkillCommand issued and the tick it was issued at
# (lockstep consumers that see command_tick == tick wait for that command).
builtin_interfaces/Time stamp
uint64 tick
string drive
int32 region
uint32 regions
uint32 experience
float64 value
string action
string[] targets
uint64 command_id
uint64 command_tick
