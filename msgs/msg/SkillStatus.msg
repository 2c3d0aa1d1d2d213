# The status of the running skill, every tick (paper IV-D).
# command_id: the SkillCommand this status answers (0 = no command yet, AMAF idles or trains).
# skill_id: the skill running; for "train" the skill AMAF chose to practise (or "train" while exploring).
# progress: progress level V_pl in [0, 1] (Eq. 24); error: the current value of the error function.
# catalog_version: the version of the latest SkillCatalog AMAF published (lockstep consumers wait for it).
uint8 STARTING=0
uint8 EXECUTION=1
uint8 SUCCESS=2
uint8 FAILURE=3
builtin_interfaces/Time stamp
uint64 tick
uint64 command_id
string skill_id
string[] targets
uint8 status
float64 progress
float64 error
uint32 catalog_version
