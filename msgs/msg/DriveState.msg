# The state of one drive of the motivation layer (paper III-A, Eq. 1 and 4).
# mu: the drive value (>= 0); threshold: mu_theta, satisfied when mu < threshold.
# dmu_dt: d(mu)/dt over the last tick, per second of sim time.
# reward_lump: r of Eq. (4), the lump-sum reward of this tick (0 when the reward is a rate).
# reward_rate: rho of Eq. (4), the reward rate per second (0 when the reward is a lump sum).
string name
float64 mu
float64 threshold
float64 dmu_dt
float64 reward_lump
float64 reward_rate
