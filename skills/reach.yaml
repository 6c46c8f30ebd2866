# reach(target): move the grip site within 2 cm of a point on or near the target object.
skill: reach
bind:
  target: cube
params:
  # Target points from the top of the object, whatever its height: over it (the grasp approach
  # a task's reach defaults to) and around it, up to 18 cm above it.
  relative_to: top
  offset_low: [-0.06, -0.06, 0.01]
  offset_high: [0.06, 0.06, 0.18]
  tolerance: 0.02
  # Over the target before going down (the oracle's path, and a reward term): a straight line
  # from a pulled-out drawer's handle to an object beside it shoves the drawer shut.
  oracle_descends_far: false
max_steps: 50
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  resample_every: 10     # a new object shape every 10 episodes
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.85, 0.25, 0.2, 1.0]
      placement: {x: [-0.2, 0.2], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      variants:   # the catalogue's pickable shapes, so the targets span their heights
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
start:
  # A robot whose initial joint noise leaves the hand high (0.4-0.5 m over the table) is rare
  # under robot_init_noise 0.15, and the policy trained without such starts climbed away from a
  # target 0.4 m below until it timed out (every task's failures on held-out seeds 2765934310
  # and 3839490257). So 30% of episodes first take the hand 25-45 cm over the target's top,
  # up to 15 cm aside (the oracle's reach).
  type: chain
  chain_fraction: 0.3
  chain:
    - skill: reach
      bind: {target: cube}
      params:
        relative_to: top
        offset_low: [-0.15, -0.15, 0.25]
        offset_high: [0.15, 0.15, 0.45]
        max_speed: null
      max_steps: 60
train:
  timesteps: 30000
  seed: 0
  demos: 30
  demo_noise: 0.3
  sac:
    gamma: 0.95
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 20
  checkpoint_every: 5000
  final_eval_episodes: 200
