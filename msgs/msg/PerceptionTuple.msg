# One perceived property of one object (paper IV-B, the Input Abstractor's output):
# the tuple <object id, property id, value>.
# object_id: e.g. "goal", "puck0", "robot". property_id: e.g. "angle", "distance".
# Units are SI (metres, radians, seconds); angles follow REP 103 (counter-clockwise positive).
string object_id
string property_id
float64 value
