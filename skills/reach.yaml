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
    # Where the previous skill left the hand: just over an object set down elsewhere (a tall
    # leg, its top 20 cm up, or a low box). Only the start chain uses it.
    - name: last
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.3, 0.3, 0.8, 1.0]
      placement: {x: [-0.2, 0.2], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
start:
  # Half the episodes first take the hand somewhere a predecessor leaves it: just over
  # another object anywhere on the table (2-30 cm). Low, it is where a place ends (the hand 2 cm over what
  # it let go): a policy trained without such starts dived across the table from there, and
  # swept the leg it had just stood up, or climbed too late to clear a 16 cm leg it reached for
  # (task suite dag, 4 of 100 episodes). High, it is a robot whose initial joint noise leaves
  # the hand 0.4-0.5 m over the table: without those, the policy climbed away from a target
  # 0.4 m below until it timed out (held-out seeds 2765934310 and 3839490257).
  type: chain
  chain_fraction: 0.5
  chain:
    - skill: reach
      bind: {target: last}
      params:
        relative_to: top
        offset_low: [-0.02, -0.02, 0.02]
        offset_high: [0.02, 0.02, 0.30]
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
