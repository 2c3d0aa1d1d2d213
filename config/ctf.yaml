# ESLAS Capture-The-Flag configuration: ROS 2 parameter file for every node of the set.
# Start any node with:  <node> --ros-args --params-file config/ctf.yaml
# Each node reads its own section (node name) plus the shared "/**" section.

/**:
  ros__parameters:
    use_sim_time: true

# --- eslas_sim (sim_bridge) ------------------------------------------------
eslas_sim:
  ros__parameters:
    # The CTF world (eslas_sim::WorldConfig, sim_bridge/src/config.rs, documents every
    # parameter and its range). SI units, REP 103 frames: arena centred on the origin,
    # x right, y up, yaw counter-clockwise.
    seed: 0                      # seed of the puck spawns and the perception noise
    dt_s: 0.1                    # sim time per tick (one step), s
    physics_substeps: 2          # physics steps per tick
    start_time_s: 1.0            # sim time at tick 0, s (/clock is never 0)
    arena_width_m: 6.0           # inner arena size, m
    arena_height_m: 6.0
    wall_thickness_m: 0.5        # m
    robot_length_m: 0.44         # m; Pioneer 2-DX as in Stage's pioneer.inc
    robot_width_m: 0.38          # m
    robot_mass_kg: 9.0           # kg
    max_speed_mps: 0.5           # tangent speed at effort 100 %, m/s
    max_turn_rate_radps: 1.5707963267948966   # rotation speed at effort 100 %, rad/s (90 deg/s)
    max_accel_mps2: 0.5          # tangent acceleration bound, m/s^2
    max_turn_accel_radps2: 1.5707963267948966 # rotational acceleration bound, rad/s^2
    wheel_gain_left: 1.0         # differential drive: fraction of its commanded speed each wheel
    wheel_gain_right: 1.0        # turns, [0, 2], 1.0 nominal (a motor fault; track = robot_width_m)
    robot_start_x_m: -1.5        # robot start pose, m, m, rad
    robot_start_y_m: -1.5
    robot_start_yaw_rad: 0.0
    robot_start_random: false    # true: start (and reset) at a random free pose instead
    puck_count: 1                # pucks puck0, puck1, ...
    puck_radius_m: 0.15          # m
    puck_mass_kg: 0.5            # kg
    puck_linear_damping: 2.0     # 1/s; no floor friction in top-down 2-D
    puck_angular_damping: 2.0    # 1/s
    friction: 0.3                # friction coefficient of every contact
    puck_restitution: 0.1        # restitution of puck contacts, 0 to 1
    goal_x_m: 1.5                # goal base: a disc, m; delivered when a puck centre is inside
    goal_y_m: 1.5
    goal_radius_m: 0.5
    spawn_wall_margin_m: 0.9     # least distance of a spawned puck centre from the walls, m
    puck_fence_inset_m: off      # a kerb this far inside the walls that stops pucks, not the robot, m (off = none: pucks can rest against the walls)
    spawn_goal_clearance_m: 1.5  # least distance of a spawned puck from the goal centre, m
    spawn_robot_clearance_m: 0.8 # ... from the robot, m
    spawn_puck_clearance_m: 0.6  # ... from the other pucks, m
    episode_timeout_s: 600.0     # a push fails (TIMEOUT) after this much sim time, s
    noise_angle_rad: 0.02        # Gaussian sigma on perceived angles, rad (0 = exact)
    noise_distance_m: 0.02       # Gaussian sigma on perceived distances, m (0 = exact)
    # The node (eslas_sim::SimNodeConfig): lockstep steps once per motor_effort of the tick;
    # free-running (lockstep false) runs at real_time_factor x real time (off = as fast as
    # possible), and the watchdog stops the robot when no command came for
    # command_timeout_s wall seconds.
    lockstep: false
    real_time_factor: 1.0
    command_timeout_s: 0.5

# --- eslas_motivation --------------------------------------------------------
eslas_motivation:
  ros__parameters:
    lockstep: false            # true: answer each tick per the tick protocol (launch scripts set it)
    # Drives (paper III-A; eslas_motivation::config). Expressions are evalexpr over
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
    # fields with dots (eslas_strategy::config and nodes/strategy/README.md list them).
    state_file: ""             # "" = no persistence; else saved every save_period_s and on shutdown
    save_period_s: 60.0        # sim seconds between saves
    seed: 0                    # seed of the strategy's random stream (ChaCha8)
    state_dims: ["goal.angle", "goal.distance", "puck0.angle", "puck0.distance"]  # the state o: (alpha_g, d_g, alpha_q, d_q)
    state_scales: [3.141592653589793, 10.0, 3.141592653589793, 10.0]         # each dimension is divided by its scale (rad, m)
    beta_per_s: 0.1            # continuous discount beta, 1/s (paper Sec. V)
    theta_tv: 0.2              # QVar threshold of the transition heuristic (paper Sec. V)
    theta_f: 0.01              # failure heuristic threshold (paper Sec. V)
    optimism:                  # untried (region, action) pairs are valued optimistically
      visits: 40               # tries of each (region, skill) before its model is trusted
      train_visits: 320        # ... and of each (region, train)
      multi_target_visits: 160 # ... and of each (region, skill on two or more objects) ("off": visits)
    commitment:                # a running skill is not preempted at theta_o/theta_r/theta_t ("off": it is)
      max_s: 30.0              # ... for at most this long, s; then the policy chooses again
      lapse_restarts: false    # ... and a skill chosen again then keeps running (true: a new command restarts it)
      train:                   # `train` is committed too, until its training trial ends ("off": it is not)
        max_s: 45.0            # ... for at most this long, s; must exceed AMAF's longest trial (eslas_amaf trials.max_ticks x dt_s = 40 s)
    instant_success_s: 0.25    # a skill that succeeds this soon after its command (s) is left out of the next decision ("off": none is)
    theta_m: off               # memory horizon theta_M, interactions per drive ("off": unbounded, paper Sec. V)
    deadline_s: off            # ERROR MINIMIZER deadline sent with every command, s ("off": AMAF's default_deadline_s)
    train_offer: always        # always | until_skill: `train` only while no skill is mature (the manual condition sets it)
    tie_order: multi_target_first  # index | multi_target_first: untried skills on several objects before train

# --- eslas_amaf --------------------------------------------------------------
eslas_amaf:
  ros__parameters:
    lockstep: false              # true: answer tick k once its inputs are there; the search budget counts model evaluations
    seed: 1                      # seed of AMAF's random stream (ChaCha8): exploration, search
    dof: 2                       # outputs per MotorEffort: tangent speed %, rotation speed % (paper V)
    skills: learned              # learned | handcrafted (the paper's "manual" condition)
    perception:
      # Perception objects and properties modelled: the paper's (Sec. V), the angle and
      # distance of goal and puck and the robot's own speed and turn rate. The simulator
      # also perceives puck0.goal_distance, puck0.behind_angle and the approach way
      # puck0_approach (a designer hint: the condition learning-hint adds it).
      objects: [goal, puck0, robot]
      properties: [angle, distance, speed, turn_rate]
      context_objects: [robot]   # the robot's own speed and turn rate are inputs of every model
      angular_properties: [angle]  # rad; differences wrapped to (-pi, pi]
      polar:                     # an object's position in the robot's frame: distance d (m) in direction angle (rad)
        angle: angle
        distance: distance
    basic_actions:
      controls: [decrease]       # decrease | increase | change_by (paper IV-E.1; paper V uses decrease)
      change_by_delta: 0.5       # delta of change_by, in the property's unit
      success_threshold:         # t_R of the basic action on each property, in its unit
        angle: 0.1               # rad
        distance: 0.6            # m
        speed: 0.05              # m/s
        turn_rate: 0.1           # rad/s
    models:
      algorithms: [radial_basis, polynomial]  # the best by held-out prediction quality
      trim_mad: 3.0              # refit without samples whose residual > 3 robust sd (contacts); off = one fit
      transition_window: 16000   # the newest transitions (ticks) the CENTRAL LOG keeps for the model fits (1600 s at 10 Hz); each fit subsamples them to max_fit_samples (2000)
    search:
      horizon_ticks: 20          # prediction horizon of the ERROR MINIMIZER, ticks
      budget_evals: 2000         # lockstep search budget per decision, model evaluations
      default_deadline_s: 0.001  # free-running search deadline per decision, s
      switch_penalty: 0.01       # relative cost of switching away from the previous output
      decision_hold:
        ticks: 3                 # a search's output is held 3 ticks of the same step (a search every 4th tick)
      ineffective_output:
        window_ticks: 10         # an output held 10 ticks (1 s) without its predicted effect (a wall) is avoided
      lookahead:                 # where no output held over horizon_ticks is predicted to help (a local minimum) ...
        horizon_ticks: 80        # ... plans of two outputs in sequence over 80 ticks (8 s) are searched
        budget_evals: 80000      # ... within this lockstep budget, model evaluations
        min_gain: 0.02           # ... and followed while they predict a decrease of the error of 2 % or more
      keep_out_weight: 1000.0    # cost per unit of depth inside a step's keep-out, averaged over the horizon (a constraint); 0 = off
    exploration:
      duration_ticks: 1200       # random exploration before training, ticks (120 s)
      hold_ticks: 10             # a random output is held this many ticks
    learning:
      interval_ticks: 100        # ACTION MANAGER every 100 ticks; model fits on this schedule:
      doubling_ticks: 4000       # ... the fit interval doubles every 4000 ticks of age,
      max_interval_ticks: 400    # ... up to 400 ticks
      full_fit_every: 4          # every 4th fit refits every model; the others only each property's best
    trials:
      max_ticks: 400             # a trial fails after 400 ticks (40 s)
      failure_window_ticks: 200  # ... or after 200 ticks without 2 % improvement of its error
    curriculum:
      untried_complex_interest: 1.2     # training interest of an untried complex target list (an untried basic one: 2)
      complex_prerequisite_factor: 0.2  # interest x 0.2 while a complex action's basic actions are not mature
      complex_breadth_first: false      # false: a complex list that only failed ranks as unreliable, above the mature lists; true: below the untried complex lists, lower with every failure
      unreliable_rank_rate: recent_or_lifetime  # the success rate that ranks the lists not yet mature: recent (the maturity window's) | recent_or_lifetime (the larger of it and the rate over all trials)
      complex_templates: [approach_carry, aim_carry]  # the complex-action templates the ACTION MANAGER creates actions from, in order (of then, carry, approach_carry, align_carry, aim_carry; [] = none)
      retirement: off            # an (action, target list) failing n times in a row gets less training interest ({after_failures: n}); off = never retired (the paper)
    complex_steps:
      carried_target_lost:       # a carry whose carried target's error exceeds factor x its threshold ...
        factor: 2.0
        then: fail               # ... fails at once (step_back | restart | fail); off = it keeps carrying
      carry_consumed:
        jump: 0.3                # a last carry step succeeds when the carried target's distance jumps > 0.3 m in a tick (a delivered puck respawns)
    # handcrafted skill set of the CTF task (skills: handcrafted; binary eslas_amaf_ctf;
    # eslas_ctf::handcrafted::HandcraftedConfig documents every setting)
    handcrafted:
      reach_distance_m: 0.6   # approach_puck succeeds within this distance, m
      goal_distance_m: 0.5    # push_puck_to_goal succeeds at the goal's radius (or on the respawn jump), m
      tuning:
        push_speed_mps: 0.5   # tangent speed while pushing, m/s
      stall:                  # off: never give up
        ticks: 150            # FAILURE after 15 s without stall.progress_m (0.1 m) of progress
    persistence:
      path: off                  # knowledge file (ctf.sh sets one); off = none
      interval_ticks: 3000       # also saved every 3000 ticks (5 min); off = only on shutdown

# --- eslas_input_abstractor (sim_bridge): Odometry + object poses of any robot -> perception
eslas_input_abstractor:
  ros__parameters:
    objects: ["goal", "puck0"]   # the perceived objects, besides the robot
    object_topics: ["goal_pose", "puck0_pose"]   # geometry_msgs/PoseStamped, in frame_id
    goal_object: "goal"          # goal_distance of the other objects is measured to it (off = none)
    odom_topic: "odom"           # nav_msgs/Odometry of the robot
    frame_id: "odom"             # frame of every pose (off = no check: frames known to coincide)
    max_age_s: 1.0               # staler object poses are left out, s (off = never)
    period_s: 0.1                # perception period, s

# --- eslas_effort_to_twist (sim_bridge): MotorEffort -> cmd_vel for any diff-drive robot
eslas_effort_to_twist:
  ros__parameters:
    max_speed_mps: 0.5           # linear.x at effort 100 %, m/s
    max_turn_rate_radps: 1.5707963267948966   # angular.z at effort 100 %, rad/s
    stop_after_s: 0.5            # zero Twist once when no effort came for this long, wall s (off = never)
