# grasp(object): close the fingers on the object and raise it 2 cm without it slipping.
# Starts where reach ends: the grip site above the object (reach run by its oracle in training;
# by the shipped reach policy for chain-start evaluation).
skill: grasp
bind:
  object: cube
params:
  grasp_offset: [0.0, 0.0, 0.0]
  lift: 0.02
max_steps: 60
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.85, 0.25, 0.2, 1.0]
      placement: {x: [-0.2, 0.2], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
start:
  type: chain
  noise: 0.1
  chain:
    - skill: reach
      bind: {target: cube}
      params:
        offset_low: [-0.01, -0.01, 0.04]
        offset_high: [0.01, 0.01, 0.08]
      max_steps: 50
train:
  timesteps: 60000
  seed: 0
  demos: 50
  demo_noise: 0.2
  bc_steps: 3000
  sac:
    gamma: 0.95
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 5000
  eval_episodes: 20
  checkpoint_every: 5000
  final_eval_episodes: 200
