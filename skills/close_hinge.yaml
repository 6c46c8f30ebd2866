# close_hinge(articulated): turn a revolute articulation shut again (to 0.05 rad or less): a hinged
# cabinet's door or a faucet's lever, as open_hinge opens them. The closed fingers push the pin
# back round from its other side; actions are grip-site displacements (OSC, 5 cm per unit), the
# gripper stays closed; it ends with the hand 2 cm over the pin's top. Starts where open_hinge
# leaves the scene (the joint at ~1.3-1.4 rad, the hand lifted clear of the pin), the object a door
# or a faucet of drawn size anywhere in its ranges.
skill: close_hinge
bind:
  articulated: hinged
params:
  threshold: 0.05
  clear: 0.02
max_steps: 120
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE   # as the kitchens that use it
  hold_upright: true
  robot_init_noise: 0.15
  resample_every: 4      # bolted down: a new kind, size and pose every 4 episodes (a rebuild)
  objects:
    - name: hinged
      type: hinged_cabinet
      size: [0.1, 0.12, 0.06]
      rgba: [0.55, 0.4, 0.3, 1.0]
      placement: {x: [0.1, 0.2], y: [-0.25, 0.25], yaw: [-0.3, 0.3]}
      variants:
        - {type: hinged_cabinet, size_low: [0.09, 0.11, 0.05], size_high: [0.11, 0.13, 0.065]}
        # The faucet further back and off the robot's middle: its spout, 45-60 cm up, reaches
        # 16 cm towards the robot, at the height of the wrist.
        - type: faucet
          size_low: [0.025, 0.025, 0.22]
          size_high: [0.035, 0.035, 0.3]
          placement: {x: [0.19, 0.26], y: [-0.3, -0.12], yaw: [-0.25, 0.25]}
start:
  type: chain
  noise: 0.1
  chain:
    - skill: open_hinge
      bind: {articulated: hinged}
      params: {threshold: 1.3, clear: 0.02}
      max_steps: 120
train:
  # The recipe of place and pour: clone many oracle demos well, let the critics learn the cloned
  # policy's values before the actor moves, keep the BC term comparable to the Q term, and ship
  # the best validation model. close-hinge-s0: 100% held-out (200), 3.8 min.
  timesteps: 10000
  seed: 0
  demos: 120             # doors and faucets of drawn sizes and poses: about 60 of each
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
