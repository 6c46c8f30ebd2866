# place(object, on): lower the held object onto the target (a pad, a block, or the floor of a
# bowl), let go, leave it resting upright.
# Starts where carry ends: over the target (furniture, and the cup over the counter), or, half
# the time, 5–20 cm back toward the robot from it and up to 16 cm above it, with a wide cup
# pinched by its rim or deeper, as pour leaves the cup in the kitchen (its bottom 12–17 cm above
# the counter).
skill: place
bind:
  object: cube
  on: pad
params:
  xy_tolerance: 0.03
  clear: 0.02            # ends with the hand 2 cm over the released object, the fingers clear of it
max_steps: 80
scene:
  sim_timestep: 0.005
  control_freq: 20
  # As in the tasks: the hand is held pointing down. Left to OSC_POSITION, it tilts as the arm
  # stretches (25° → 46° carrying a box 17 cm), and the held object leans with it.
  controller: OSC_POSE
  hold_upright: true
  robot_init_noise: 0.15
  resample_every: 10     # a new object shape every 10 episodes
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.85, 0.25, 0.2, 1.0]
      placement: {x: [-0.2, 0.15], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      density_range: [200.0, 800.0]
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
    - name: pad
      type: box
      size: [0.05, 0.05, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [-0.2, 0.15], y: [-0.25, 0.25]}
      variants:
        - {type: box, size_low: [0.04, 0.04, 0.005], size_high: [0.06, 0.06, 0.01]}      # pads
        - {type: box, size_low: [0.035, 0.035, 0.015], size_high: [0.05, 0.05, 0.03]}   # blocks
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035]}              # bowls: onto the floor
start:
  # 70% of episodes start from terminal states of the shipped carry policy (the bank, made by
  # `skillchain bank place`), the rest from the oracle chain below with action noise.
  type: bank
  bank: skills/banks/place.npz
  bank_fraction: 0.7
  noise: 0.1
  chain:
    - skill: reach
      bind: {target: cube}
      params:
        relative_to: top
        offset_low: [-0.01, -0.01, 0.02]
        offset_high: [0.01, 0.01, 0.06]
      max_steps: 50
    - skill: grasp
      bind: {object: cube}
      params: {depth: 0.03, depth_range: [0.012, 0.03], depth_range_min_width: 0.05, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
      max_steps: 60
    - skill: lift
      bind: {object: cube}
      params: {height: 0.10, lifted: 0.02}
      max_steps: 40
    - skill: carry
      bind: {object: cube, to: pad}
      params:
        clearance_low: 0.02
        clearance_high: 0.16
        xy_tolerance: 0.015
        z_tolerance: 0.02
        aim_offset: [0.05, 0.20]
        aim_fraction: 0.5
        # Back toward the robot, as pour leaves the cup beside the kitchen's counter: aimed
        # outward from a far pad, the arm ends stretched straight (the oracle's 4 of 12 losses).
        aim_angle_deg: [120.0, 240.0]
      max_steps: 60
train:
  # As pour: clone well (120 demos, 10,000 steps), let the critics learn the cloned policy's
  # values before the actor moves (place-s0-aim, without: 77% cloned, 43-60% in the first
  # 7,500 steps), keep the BC term comparable to the Q term, ship the best validation model.
  # place-s1-bc (20,000 steps): best at 5,000 (87% held-out), 63-83% after: 10,000 steps.
  # place-s0-hi (carry's clearance up to 16 cm, was 10; --timesteps 7500): 95.5% held-out,
  # 96.0% on the bank rebuilt with that chain; from the kitchen's place starts, first try,
  # 96 of 98 (was 75: those starts were higher than any it had seen).
  # place-s0-aim2 (carry aims back toward the robot; the oracle steers a swinging load by the
  # hand and pivots a tilted one upright before letting go): cloned 93% on validation, 57%
  # after 2,500 online steps; the step-5,000 model shipped: 96.5% held-out, 98.5% chain-start.
  # Its demos came from the oracle before two later tweaks (lift a load set down off the target
  # only past 0.9 of xy_tolerance, was 0.6; an upright load's height as before): those stopped
  # 5 kitchen timeouts at the counter, where the stretched arm drifts while the hand opens.
  # place-clear-s0 (clear, the object and the target anywhere in the area, pads and blocks,
  # the bank rebuilt with the hold-height carry): cloned 90% on validation, 50% after 2,500
  # online steps; the step-5,000 model shipped: 97.0% held-out. 14.2 min.
  # place-rim-s0 (the oracle moves over a container 3 cm above its rim, not 5 cm above its
  # floor, which is the rim of a 6 cm bowl: a leg's foot caught it and was knocked out of the
  # pinch; the bank rebuilt behind the lift and carry trained over standing objects).
  timesteps: 7500
  seed: 0
  demos: 200             # 9 (load x support) kinds: about 22 demos of each
  demo_noise: 0.2
  bc_steps: 10000
  bc_weight: 2.0
  critic_warmup: 5000
  q_normalize: true
  select: best
  sac:
    gamma: 0.95
    ent_coef: auto_0.05
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 30
  checkpoint_every: 2500
  final_eval_episodes: 200
