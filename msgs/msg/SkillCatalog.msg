# Every mature skill AMAF offers the strategy layer (published transient-local, latched).
# version: increases with every change.
builtin_interfaces/Time stamp
uint32 version
SkillDefinition[] skills
