# Output of the motivation layer for one tick (paper III-A).
# selected: index into drives of the drive to follow (largest max(0, mu - threshold), ties by order),
# -1 when there are no drives. wellbeing: Euclidean norm of the motivation vector (Fig. 2).
builtin_interfaces/Time stamp
uint64 tick
DriveState[] drives
int32 selected
string selected_name
float64 wellbeing
