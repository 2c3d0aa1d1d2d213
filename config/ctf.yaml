# ESLAS Capture-The-Flag configuration: ROS 2 parameter file for every node of the set.
# Start any node with:  <node> --ros-args --params-file config/ctf.yaml
# Each node reads its own section (node name) plus the shared "/**" section.

/**:
  ros__parameters:
    use_sim_time: true

# --- eslas_sim (sim_bridge) ------------------------------------------------
eslas_sim:
  ros__parameters:
    lockstep: false
    # The CTF world (sim_bridge/src/config.rs documents every parameter and the choices).
    # SI units, REP 103 frames: arena centred on the origin, x right, y up.
    seed: 0
    dt_s: 0.1                    # sim time per tick (one step), s
    physics_substeps: 2
    start_time_s: 1.0            # sim time at tick 0 (/clock is never 0)
    arena_width_m: 6.0
    arena_height_m: 6.0
    wall_thickness_m: 0.5
    robot_length_m: 0.44         # Pioneer 2-DX as in Stage's pioneer.inc
    robot_width_m: 0.38
    robot_mass_kg: 9.0
    max_speed_mps: 0.5           # effort 100 % tangent
    max_turn_rate_radps: 1.5707963267948966   # 90 deg/s, effort 100 % rotation
    max_accel_mps2: 0.5
    max_turn_accel_radps2: 1.5707963267948966
    robot_start_x_m: -1.5
    robot_start_y_m: -1.5
    robot_start_yaw_rad: 0.0
    robot_start_random: false
    puck_count: 1
    puck_radius_m: 0.15
    puck_mass_kg: 0.5
    puck_linear_damping: 2.0     # 1/s; no floor friction in top-down 2-D
    puck_angular_damping: 2.0
    friction: 0.3
    puck_restitution: 0.1
    goal_x_m: 1.5                # goal base: disc; delivered when a puck centre is inside
    goal_y_m: 1.5
    goal_radius_m: 0.5
    spawn_wall_margin_m: 0.9
    puck_fence_inset_m: 0.75     # a kerb that stops pucks, not the robot: no puck rests against a wall (0 = none)
    spawn_goal_clearance_m: 1.5
    spawn_robot_clearance_m: 0.8
    spawn_puck_clearance_m: 0.6
    episode_timeout_s: 600.0     # a push fails (TIMEOUT) after this much sim time
    noise_angle_rad: 0.02        # Gaussian sigma on perceived angles
    noise_distance_m: 0.02       # Gaussian sigma on perceived distances
    # Node (src/bin/eslas_sim.rs): real_time_factor 1 = real time, 0 = as fast as possible
    # (free-running mode only); the watchdog stops the robot when no command came for this long.
    real_time_factor: 1.0
    command_timeout_s: 0.5

# --- eslas_motivation --------------------------------------------------------
eslas_motivation:
  ros__parameters:
    lockstep: false            # true: answer each tick per the tick protocol (launch scripts set it)
    # Drives (paper III-A; nodes/motivation/README.md). Expressions are evalexpr over
    # `object.property` (+ `.delta`, `.rate`, `.seen`) of the properties listed here and
    # internal state (dt_s, time_s, time_since_success_s, mu, threshold, pi, deg).
    properties: ["goal.angle", "goal.distance", "puck0.angle", "puck0.distance", "puck0.goal_distance", "robot.deliveries"]
    rho_theta: 5.0             # Eq. (4): |d(mu)/dt| above this is a lump sum, else a rate, 1/s
    drives: ["capture_flag"]   # the drives; their order breaks ties in the selection
    drive:
      capture_flag:            # the paper's CTF drive (Sec. V)
        mode: "rate"           # the expression is d(mu)/dt; mu = max(0, mu + e * dt_s)
        on_missing: "hold"     # an object out of sight: its last value (delta, rate 0)
        threshold: 0.0         # mu_theta: satisfied below it
        initial: 0.0           # mu at start
        # 1/s: -100 on a delivery (a lump sum of +100); while the puck is within 20 deg
        # ahead, the rate of its distance to the goal (m/s, teleports of > 3 m/s count 0);
        # else 0.01 (a reward rate of -0.01/s)
        excitation: "if(robot.deliveries.delta > 0, -100, if(math::abs(puck0.angle) < 20 * deg, if(math::abs(puck0.goal_distance.rate) < 3, puck0.goal_distance.rate, 0), 0.01))"

# --- eslas_strategy ----------------------------------------------------------
eslas_strategy:
  ros__parameters:
    lockstep: false            # true: answer each tick per the tick protocol (launch scripts set it)
    # Every field of eslas_strategy::StrategyConfig can be set here by its name, nested
    # fields with dots (nodes/strategy/README.md lists them with the paper values).
    state_file: ""             # "" = no persistence; else saved every save_period_s and on shutdown
    save_period_s: 60.0        # sim seconds between saves
    seed: 0
    state_dims: ["goal.angle", "goal.distance", "puck0.angle", "puck0.distance"]  # the state o: (alpha_g, d_g, alpha_q, d_q)
    state_scales: [3.141592653589793, 10.0, 3.141592653589793, 10.0]         # each dimension is divided by its scale (rad, m)
    beta_per_s: 0.1            # continuous discount beta, 1/s (paper Sec. V)
    theta_tv: 0.2              # QVar threshold of the transition heuristic (paper Sec. V)
    theta_f: 0.01              # failure heuristic threshold (paper Sec. V)
    optimism_visits: 40        # tries of each (region, skill) before its model is trusted
    train_optimism_visits: 320 # ... and of each (region, train)
    multi_target_optimism_visits: 160 # ... and of each (region, skill on two or more objects)
    commitment:                # a running skill is not preempted at theta_o/theta_r/theta_t ("off": it is)
      max_s: 30.0              # ... for at most this long, s; then the policy chooses again
      lapse_restarts: false    # ... and a skill chosen again then keeps running (true: a new command restarts it)
      train:                   # `train` is committed too, until its training trial ends ("off": it is not)
        max_s: 45.0            # ... for at most this long, s; must exceed AMAF's longest trial (max_action_ticks x dt_s = 40 s)
    instant_success_s: 0.25    # a skill that succeeds this soon after its command (s) is left out of the next decision
    train_offer: always        # always | until_skill: `train` only while no skill is mature (the manual condition sets it)
    tie_order: multi_target_first  # index | multi_target_first: untried skills on several objects before train

# --- eslas_amaf --------------------------------------------------------------
eslas_amaf:
  ros__parameters:
    lockstep: false
    seed: 1
    dof: 2                       # tangent speed %, rotation speed % (paper V)
    skills: learned              # learned | handcrafted (the paper's "manual" condition)
    controls: [decrease]         # paper V; also available: increase, change_by
    control_delta: 0.5
    algorithms: [radial_basis, polynomial]
    properties: [angle, distance, speed, turn_rate]
    # The perception also has puck0.behind_angle (left out: too noisy to model) and the
    # approach way puck0_approach (sim_bridge README; nodes/experiment/README.md measures it)
    objects: [goal, puck0, puck0_approach, robot]
    context_objects: [robot]     # the robot's own speed/turn rate feed every model
    angular_properties: [angle]
    success_threshold_properties: [angle, distance, speed, turn_rate]
    success_threshold_values: [0.1, 0.6, 0.05, 0.1]
    explore_ticks: 1200          # 120 s of random exploration before training
    explore_hold_ticks: 10
    learn_interval_ticks: 100            # ACTION MANAGER every 10 s; model fits on a schedule:
    learn_interval_doubling_ticks: 4000  # ... every 100 ticks for the first 400 s, 200 to 800 s,
    learn_interval_max_ticks: 400        # ... then 400 (1.7x less CPU per sim s, 64 seeds: nodes/experiment/README.md)
    learn_full_every: 4                  # 3 of 4 fits refit only each property's best model (1.68x less CPU per sim s, 128 seeds: nodes/experiment/README.md)
    horizon_ticks: 20
    model_trim_mad: 3.0          # refit without contacts (residual > 3 robust sd)
    search_budget_evals: 2000
    decision_hold_ticks: 3         # a search every 4th tick of a step, the output held between (as the rollouts assume): 1.6x less CPU per sim s, 64 seeds: nodes/experiment/README.md
    switch_penalty: 0.01
    default_deadline_s: 0.001
    max_action_ticks: 400
    carry_regress_factor: 2.0    # a carry that lost the puck (error on it > 2 x its threshold) goes back to reaching it (128 seeds: pushes 21-30 -3.4 s; nodes/experiment/README.md)
    carry_regress_restart: true  # ... and restarts the action from its first step: an approach carry goes back to the approach (with the next line, 128 seeds: pushes 2-10 -10 s, all 30 -3.8 s; nodes/experiment/README.md)
    carry_lost_fails: true       # ... rather: a carry that lost the puck fails at once (overrides the line above), so training moves on and the strategy re-decides (128 seeds: pushes 2-10 -11.7 s, all 30 -4.4 s, 21-30 the same; nodes/experiment/README.md)
    carry_consumed_jump: 0.3     # a last carry step succeeds when the carried target's distance jumps > 0.3 m in a tick (a delivered puck respawns), so carries that end at the goal can mature
    failure_window_ticks: 200
    ineffective_window_ticks: 10 # an output held 1 s without its predicted effect (wall) is avoided
    untried_complex_interest: 1.2     # untried complex lists wait behind basic ones close to maturity (nodes/amaf/README.md)
    complex_prerequisite_factor: 0.2  # complex actions wait (interest x 0.2) for their basic actions
    complex_breadth_first: true       # a complex list that only failed waits behind the untried ones (64 seeds: nodes/experiment/README.md)
    retire_after_failures: 4     # retire a target list after 4 failures in a row (with the puck fence it helps: nodes/experiment/README.md); 0 = off
    # handcrafted skill set of the CTF task (skills: handcrafted; binary eslas_amaf_ctf;
    # nodes/ctf/README.md, eslas_ctf::handcrafted::HandcraftedConfig)
    handcrafted:
      reach_distance_m: 0.6   # approach_puck succeeds within this distance, m
      goal_distance_m: 0.5    # push_puck_to_goal succeeds at the goal's radius (or on the respawn jump), m
      tuning:
        push_speed_mps: 0.5   # tangent speed while pushing, m/s (the oracle pushes at 0.35)
      stall:                  # off: never give up
        ticks: 150            # FAILURE after 15 s without stall.progress_m (0.1 m) of progress
    persist_path: ""
    persist_interval_ticks: 3000

# --- eslas_input_abstractor (sim_bridge): Odometry + object poses of any robot -> perception
eslas_input_abstractor:
  ros__parameters:
    objects: ["goal", "puck0"]
    object_topics: ["goal_pose", "puck0_pose"]   # geometry_msgs/PoseStamped, in frame_id
    goal_object: "goal"          # goal_distance of the other objects is measured to it
    odom_topic: "odom"
    frame_id: "odom"             # "" = no frame check (frames known to coincide)
    max_age_s: 1.0               # staler object poses are left out
    period_s: 0.1                # perception period

# --- eslas_effort_to_twist (sim_bridge): MotorEffort -> cmd_vel for any diff-drive robot
eslas_effort_to_twist:
  ros__parameters:
    max_speed_mps: 0.5           # linear.x at effort 100 %
    max_turn_rate_radps: 1.5707963267948966   # angular.z at effort 100 %
    stop_after_s: 0.5            # zero Twist once when efforts stop (0 = never)
