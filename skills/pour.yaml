# pour(container, into): tip the held cup over the bowl until at least 80% of its beads are in
# the bowl, then tip it back within 15° of upright, still held. Actions: grip-site displacement
# (5 cm per unit), a rotation about a horizontal axis across the fingers (tipping) and one about
# the spout direction (levelling), 0.5 rad per unit, mapped onto the
# OSC_POSE controller; the gripper stays closed. Starts where carry ends: the cup held over the
# bowl (carry run by its oracle in training; by the shipped policies for chain-start evaluation).
skill: pour
bind:
  container: cup
  into: bowl
params:
  fraction: 0.8
  upright_deg: 15.0
max_steps: 180   # the tip back is slow (TIP_BACK): the oracle takes 100-150 steps
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE
  # As in the kitchen: the predecessors hold the hand down at the home yaw, so the wrist starts
  # pour with room to tip (oracle from oracle-chain starts: 49 of 50 with it, 47 of 50 without).
  hold_upright: true
  robot_init_noise: 0.15
  resample_every: 10     # new cup and bowl shapes every 10 episodes
  objects:
    - name: cup
      type: cup
      size: [0.03, 0.045]
      rgba: [0.85, 0.85, 0.9, 1.0]
      placement: {x: [-0.15, 0.05], y: [-0.25, -0.12], yaw: [0.0, 0.3927]}
      density_range: [300.0, 600.0]
      variants:
        - {type: cup, size_low: [0.027, 0.04], size_high: [0.034, 0.05]}
    - name: bowl
      type: bowl
      size: [0.08, 0.03]
      rgba: [0.3, 0.45, 0.8, 1.0]
      density: 1500.0
      # Tipping the cup away from itself swings the wrist out past the cup by the hand's length
      # (~20 cm): with the bowl more than ~0.42 m from the robot's base (x > -0.15) the arm
      # ends the pour stretched straight, and tipping back locks its elbow at the joint limit.
      placement: {x: [-0.25, -0.15], y: [0.05, 0.2]}
      variants:
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035]}
  particles:
    - {name: beads, inside: cup, count: 10, radius: 0.005, density: 2500.0, friction: 0.2}
start:
  # 80% of episodes start from terminal states of the shipped carry policy (the bank, made by
  # `skillchain bank pour`): a restore instead of a 4-skill replay. The rest: the oracle chain.
  type: bank
  bank: skills/banks/pour.npz
  bank_fraction: 0.8
  noise: 0.1
  chain:
    - skill: reach
      bind: {target: cup}
      params:
        relative_to: top
        offset_low: [-0.01, -0.01, 0.02]
        offset_high: [0.01, 0.01, 0.06]
      max_steps: 50
    - skill: grasp
      bind: {object: cup}
      # Pinch the rim (1.2 cm deep), so the palm stays clear of the cup's opening.
      params: {depth: 0.012, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
      max_steps: 60
    - skill: lift
      bind: {object: cup}
      params: {height: 0.10, lifted: 0.02}
      max_steps: 40
    - skill: carry
      bind: {object: cup, to: bowl}
      params: {clearance_low: 0.03, clearance_high: 0.07}
      max_steps: 60
train:
  timesteps: 30000
  seed: 0
  demos: 120
  demo_noise: 0.2
  bc_steps: 10000
  bc_weight: 2.0
  # Online SAC unlearns the cloned policy (pour-s0: 70% → 0% in 2,500 steps; pour-s1, with a
  # critic warm-up and Q normalisation: 90% → 10% in 10,000; pour-s2, actor lr 1e-4: 77% →
  # 53%). So: clone well (more demos and steps), let the critics learn the cloned policy's
  # values first, keep the BC term comparable to the Q term whatever the return scale, and ship
  # the best validation model.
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
