# Long carries only (benchmarks/carry_long.py): carry's skill env with the load drawn at the
# +y edge of the pick-and-place area (y 0.18..0.25) and the target at the -y edge (-0.25..-0.18),
# 36-50 cm apart, as in the write-up's kitchen (cabinet to counter). Everything else is
# skills/carry.yaml as it was before the edges were added to its training distribution.
skill: carry
bind:
  object: cube
  to: pad
params:
  clearance_low: 0.05
  clearance_high: 0.10
  xy_tolerance: 0.03
  oracle_descends_far: false
max_steps: 60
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
      placement: {x: [-0.2, 0.15], y: [0.18, 0.25], yaw: [0.0, 1.5708]}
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
      placement: {x: [-0.2, 0.15], y: [-0.25, -0.18]}
      variants:
        - {type: box, size_low: [0.04, 0.04, 0.005], size_high: [0.06, 0.06, 0.01]}      # pads
        - {type: box, size_low: [0.035, 0.035, 0.015], size_high: [0.05, 0.05, 0.03]}   # blocks
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035]}              # bowls
    # Something else standing on the table: a low box, a cup, or a leg whose top is 12-20 cm up.
    # Only the automatic lift height of the start chain (and the path) sees it.
    - name: stand
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.3, 0.3, 0.8, 1.0]
      placement: {x: [-0.2, 0.15], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}       # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}                   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}                   # table legs
start:
  # Trained behind a 10 cm lift (carry-hold-s0), the policy flew off from the 17-21 cm lifts
  # over standing legs (the task suite's legs: its carry timeouts).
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
    - skill: lift           # the automatic height: over the standing object, 15-30 cm
      bind: {object: cube}
      params: {lifted: 0.02}
      max_steps: 40
train:
  timesteps: 30000
  seed: 0
  demos: 30
  demo_noise: 0.2
  bc_steps: 2000
  sac:
    gamma: 0.95
    ent_coef: auto_0.05   # start with little entropy bonus, so SAC keeps the BC warm start
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 20
  checkpoint_every: 2500
  final_eval_episodes: 200
