//! ESLAS strategy layer (paper III-B): adaptive regions and SMDP reinforcement learning with prioritized sweeping
