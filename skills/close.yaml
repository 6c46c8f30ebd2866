# close(articulated): push the cabinet's drawer shut (within 1 cm) and lift the hand 2 cm over
# the cabinet's top, clear of the handle bar. The closed fingers go behind the bar and push;
# actions are grip-site displacements (OSC, 5 cm per unit), the gripper stays closed. Starts
# where open leaves the scene with `clear` set (the drawer out by 15 cm or more), with a box
# standing in the drawer and the hand 2-12 cm over it (where a place into the drawer leaves it,
# up to over the cabinet's top), the cabinet anywhere in its placement ranges.
skill: close
bind:
  articulated: cabinet
params:
  threshold: 0.01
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
    - name: box
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.85, 0.25, 0.2, 1.0]
      placement: {inside: cabinet, x: [-0.08, -0.05], y: [-0.04, 0.04], yaw: [0.0, 1.5708]}
start:
  type: chain
  noise: 0.1
  chain:
    - skill: open
      bind: {articulated: cabinet}
      params: {threshold: 0.15, clear: 0.02}   # open's end, lifted clear of the drawer
      max_steps: 100
    # Then the hand anywhere from just over the box (where a place into the drawer leaves it)
    # to over the cabinet's top.
    - skill: reach
      bind: {target: box}
      params: {relative_to: top, offset_low: [-0.03, -0.03, 0.02], offset_high: [0.03, 0.03, 0.12]}
      max_steps: 50
train:
  # close-s1: 99.5% held-out (200 episodes), 34.9 min; 20/20 on validation from 20,000 steps.
  timesteps: 40000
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
