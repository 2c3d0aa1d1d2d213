# A mature skill announced by AMAF (paper IV-D, IV-E).
# kind BASIC: the basic action <control, property> on target 0 (steps empty).
# kind COMPLEX: the ordered steps (control and property empty).
# targets: how many target objects the skill takes; default_targets: the objects it was trained on.
# score: the ACTION MANAGER's score of the skill.
uint8 BASIC=0
uint8 COMPLEX=1
string id
uint8 kind
string control
string property
uint32 targets
string[] default_targets
ActionStep[] steps
float64 score
