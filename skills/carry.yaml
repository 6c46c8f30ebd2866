# carry(object, to): move the held object over a target with its bottom 5–10 cm above the
# target's top. Starts where lift ends. The object and the target are drawn independently over
# the pick-and-place area (x -0.20..0.15, y -0.25..0.25 m of the table centre); the target is a
# pad, a block or a bowl. The load travels over the target before it goes down (the oracle's
# path, and a reward term): a straight line catches a drawer's wall going into or out of it.
# A third object stands anywhere on the table, as the objects of a task do: lift's automatic
# height clears it, so carry starts 15-30 cm up, and passes over it.
# Long carries: drawn independently, a load and a target at opposite sides of the area (35-50 cm
# apart) came up in ~2% of episodes, and carry-auto-s0 made 77.5% of them (40 held-out; the
# write-up's kitchen carries 45 cm, cabinet to counter). Each shape is therefore also drawn at
# the +y and the -y edge: a load and a target at opposite edges in ~22% of episodes.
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
      placement: {x: [-0.2, 0.15], y: [-0.25, 0.25], yaw: [0.0, 1.5708]}
      density_range: [200.0, 800.0]
      variants:
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04]}   # boxes
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06]}   # cups
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10]}   # table legs
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04], placement: {x: [-0.2, 0.15], y: [0.17, 0.25], yaw: [0.0, 1.5708]}}   # boxes, +y edge
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06], placement: {x: [-0.2, 0.15], y: [0.17, 0.25], yaw: [0.0, 1.5708]}}   # cups, +y edge
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10], placement: {x: [-0.2, 0.15], y: [0.17, 0.25], yaw: [0.0, 1.5708]}}   # table legs, +y edge
        - {type: box, size_low: [0.015, 0.015, 0.015], size_high: [0.025, 0.025, 0.04], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17], yaw: [0.0, 1.5708]}}   # boxes, -y edge
        - {type: cylinder, size_low: [0.02, 0.03], size_high: [0.035, 0.06], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17], yaw: [0.0, 1.5708]}}   # cups, -y edge
        - {type: cylinder, size_low: [0.012, 0.06], size_high: [0.02, 0.10], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17], yaw: [0.0, 1.5708]}}   # table legs, -y edge
    - name: pad
      type: box
      size: [0.05, 0.05, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [-0.2, 0.15], y: [-0.25, 0.25]}
      variants:
        - {type: box, size_low: [0.04, 0.04, 0.005], size_high: [0.06, 0.06, 0.01]}   # pads
        - {type: box, size_low: [0.035, 0.035, 0.015], size_high: [0.05, 0.05, 0.03]}   # blocks
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035]}   # bowls
        - {type: box, size_low: [0.04, 0.04, 0.005], size_high: [0.06, 0.06, 0.01], placement: {x: [-0.2, 0.15], y: [0.17, 0.25]}}   # pads, +y edge
        - {type: box, size_low: [0.035, 0.035, 0.015], size_high: [0.05, 0.05, 0.03], placement: {x: [-0.2, 0.15], y: [0.17, 0.25]}}   # blocks, +y edge
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035], placement: {x: [-0.2, 0.15], y: [0.17, 0.25]}}   # bowls, +y edge
        - {type: box, size_low: [0.04, 0.04, 0.005], size_high: [0.06, 0.06, 0.01], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17]}}   # pads, -y edge
        - {type: box, size_low: [0.035, 0.035, 0.015], size_high: [0.05, 0.05, 0.03], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17]}}   # blocks, -y edge
        - {type: bowl, size_low: [0.075, 0.025], size_high: [0.09, 0.035], placement: {x: [-0.2, 0.15], y: [-0.25, -0.17]}}   # bowls, -y edge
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
  demos: 60             # twice carry-auto-s0's: a third of them at the edges
  demo_noise: 0.2
  bc_steps: 2000
  dagger_rounds: 3       # the clone's own long carries, labelled by the oracle
  dagger_episodes: 30
  dagger_bc_steps: 2000
  bc_weight: 2.0         # place's recipe: the BC term keeps the labels, comparable to the Q term
  critic_warmup: 5000
  q_normalize: true
  select: best
  sac:
    gamma: 0.95
    ent_coef: auto_0.05   # start with little entropy bonus, so SAC keeps the BC warm start
    learning_starts: 0
    net_arch: [256, 256]
  eval_every: 2500
  eval_episodes: 20
  checkpoint_every: 2500
  final_eval_episodes: 200
