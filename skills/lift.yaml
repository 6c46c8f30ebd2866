# lift(object): raise the held object above its support without dropping it: by the automatic
# height, 15-30 cm, its bottom 5 cm over whatever else stands on the table.
# Starts where grasp ends (reach → grasp, by their oracles in training).
skill: lift
bind:
  object: cube
params:
  lifted: 0.02
max_steps: 40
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
      density_range: [200.0, 800.0]
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
    # Something else standing on the table: a low box, a cup, or a leg whose top is 12-20 cm up,
    # which sets the automatic height. Trained at 10 cm only (lift-s0), the policy drifted 8 cm
    # sideways over a 21 cm lift over standing legs (task suite legs), out of carry's area.
    - name: stand
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.3, 0.3, 0.8, 1.0]
      placement: {x: [-0.2, 0.2], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
start:
  type: chain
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
      params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
      max_steps: 60
train:
  timesteps: 15000
  seed: 0
  demos: 20
  demo_noise: 0.2
  bc_steps: 1000
  sac:
    gamma: 0.95
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 20
  checkpoint_every: 2500
  final_eval_episodes: 200
