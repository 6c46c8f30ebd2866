# fill(container): hold the hand still while the faucet's water runs into the cup under its
# spout, until the cup is 80% full (by volume: the water's over what fills it to the brim).
# Scripted: there is nothing to learn (the policy is the oracle; skillchain/skills/fill.py).
# Starts where open_hinge leaves a faucet: the valve turned open, the hand lifted over the lever;
# the cup stands on the counter under the spout, anywhere within 1.5 cm of the outlet's axis.
skill: fill
bind:
  container: mug
params:
  fraction: 0.8
max_steps: 80
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE
  hold_upright: true
  robot_init_noise: 0.15
  objects:
    - name: faucet
      type: faucet
      size: [0.03, 0.03, 0.25]
      rgba: [0.7, 0.72, 0.75, 1.0]
      placement: {x: [0.28, 0.28], y: [-0.2, -0.2]}
    # The spout's outlet is 17.8 cm in front of the column (x 0.102): the counter under it.
    - name: counter
      type: box
      size: [0.06, 0.06, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [0.102, 0.102], y: [-0.2, -0.2]}
    - name: mug
      type: cup
      size: [0.03, 0.045]
      rgba: [0.85, 0.85, 0.9, 1.0]
      density: 450.0
      placement: {on: counter, x: [-0.015, 0.015], y: [-0.015, 0.015]}
  particles:
    # 1 cm balls: 19 fill the mug to its brim (skillchain/sim/world_state.py, FILL_PACKING).
    - {name: water, source: faucet, count: 24, radius: 0.01, density: 1000.0, rate: 6.0, open_above: 1.0}
start:
  type: chain
  chain:
    - skill: open_hinge
      bind: {articulated: faucet}
      params: {threshold: 1.3, clear: 0.02}
      max_steps: 120
train:
  timesteps: 1
  final_eval_episodes: 200
