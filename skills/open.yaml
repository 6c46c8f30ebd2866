# open(articulated): pull the cabinet's drawer out by at least 15 cm. The hand hooks its closed
# fingers behind the handle bar and pulls; actions are grip-site displacements (OSC, 5 cm per
# unit), the gripper stays closed. With `clear: 0.02` it ends with the hand lifted 2 cm over the
# cabinet's top, so the next skill (a reach into the drawer, or close) starts clear of the bar.
# First skill of the kitchen chain: starts from the robot's home pose (with joint noise) and a
# cabinet anywhere in its placement ranges.
skill: open
bind:
  articulated: cabinet
params:
  threshold: 0.15
  clear: 0.02
max_steps: 100
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  resample_every: 5      # the cabinet is bolted down: a new pose every 5 episodes (a rebuild)
  objects:
    - name: cabinet
      type: drawer_cabinet
      size: [0.12, 0.12, 0.07]
      rgba: [0.55, 0.4, 0.3, 1.0]
      drawer_travel: 0.2
      placement: {x: [0.05, 0.15], y: [-0.12, 0.12], yaw: [-0.25, 0.25]}
train:
  # open-s1 (with clear, the tray drawer): 90.5% held-out at 40,000 steps (validation 85-95%
  # from 30,000 on), resumed to 60,000: 95.5%.
  timesteps: 60000
  seed: 0
  demos: 30
  demo_noise: 0.2
  bc_steps: 2000
  bc_weight: 1.0
  sac:
    gamma: 0.95
    ent_coef: auto_0.05
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 20
  checkpoint_every: 2500
  final_eval_episodes: 200
