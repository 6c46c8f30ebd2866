# grasp(object): close the fingers on the object and raise it 2 cm without it slipping.
# One policy for boxes, cups and table legs: the object's shape, size and density are redrawn
# every 10 episodes (a model rebuild).
# Starts where reach ends: the grip site above the object (reach run by the shipped policy, from
# a bank, or by its oracle in training; by the shipped reach policy for chain-start evaluation).
skill: grasp
bind:
  object: cube
params:
  # A cup (at least 5 cm wide) closes 1.2–3 cm below its top, drawn per episode: the tasks
  # pinch a cup's rim at 1.2 cm (pour needs the palm clear of the opening). Legs and boxes
  # close at 3 cm, as the tasks ask: a leg pinched nearer its top meets the fingers' wide upper
  # part first, is shoved at its top edge and tips (the oracle lost 6 of 200 that way).
  # The policy sees the grasp point, so it learns to close where it is asked.
  depth: 0.03
  depth_range: [0.012, 0.03]
  depth_range_min_width: 0.05
  lift: 0.02
  xy_tolerance: 0.005  # oracle: align within 5 mm before descending
  xy_gain: 2.0
max_steps: 60
scene:
  sim_timestep: 0.005
  control_freq: 20
  # As in the kitchen, table_assembly and stool: the hand is held pointing down. A policy
  # trained with the hand left to tilt (OSC_POSITION, 10° median, up to 37°) closed 8-9 mm off
  # a far leg once the task held the hand upright, and knocked it away (grasp_leg3 94%).
  controller: OSC_POSE
  hold_upright: true
  robot_init_noise: 0.15
  resample_every: 10     # a new object shape every 10 episodes
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.85, 0.25, 0.2, 1.0]
      placement: {x: [-0.2, 0.2], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      density_range: [200.0, 800.0]
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
start:
  # 70% of episodes start from terminal states of the shipped reach policy (the bank, made by
  # `skillchain bank grasp`), the rest from the oracle reach below with action noise: the
  # learned reach leaves the hand 1-2 cm off and moving, and a grasp trained on the oracle's
  # ends alone came down onto a far leg's top and tipped it (table_assembly, grasp_leg0 4%).
  type: bank
  bank: skills/banks/grasp.npz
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
train:
  # Behaviour cloning of 120 noisy oracle demos, then 4 DAgger rounds (the clone acts, the
  # oracle labels), a critic warm-up, and online SAC with the BC term; the best validation
  # model is kept. grasp-s1-up: 100% held-out (200/200), 100% chain-start, 23.7 min alone.
  timesteps: 7500
  seed: 1
  demos: 120
  demo_noise: 0.2
  bc_steps: 10000
  bc_weight: 2.0
  dagger_rounds: 4
  dagger_episodes: 30
  dagger_bc_steps: 3000
  critic_warmup: 5000
  q_normalize: true
  sac:
    gamma: 0.95
    learning_starts: 0
    ent_coef: auto_0.05
    net_arch: [256, 256]
  select: best
  eval_every: 2500
  eval_episodes: 40
  checkpoint_every: 2500
  final_eval_episodes: 200
