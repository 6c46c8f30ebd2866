# kitchen (draft): open the cabinet's drawer, take the cup, pour its beads into the bowl, and
# put the cup down on the counter. Each subtask runs a shipped skill; `after:` gives the order
# (here a plain chain). A subtask without `success:` is done when its skill succeeds; one
# without `max_steps:` gets the max_steps of skills/<skill>.yaml.
# yaml-language-server: $schema=schema.json
name: kitchen
description: Open the drawer, pick up the cup, pour the beads into the bowl, place the cup on the counter.
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE      # pour rotates the hand
  # Position-only skills hold the hand pointing down at the robot's home yaw: left to drift, the
  # yaw winds the wrist towards its limits and pour has no room to tip (72% of pours, not 96%).
  hold_upright: true
  robot_init_noise: 0.15
  objects:
    - name: cabinet
      type: drawer_cabinet
      size: [0.12, 0.12, 0.07]
      rgba: [0.55, 0.4, 0.3, 1.0]
      drawer_travel: 0.2
      placement: {x: [0.08, 0.12], y: [-0.12, -0.08], yaw: [-0.1, 0.1]}
    # The cup stands in the front half of the shut drawer, under the cabinet's top: the drawer
    # must be pulled out 15 cm before the hand can reach it from above.
    - name: cup
      type: cup
      size: [0.03, 0.045]
      rgba: [0.85, 0.85, 0.9, 1.0]
      density: 450.0
      placement: {inside: cabinet, x: [-0.075, -0.06], y: [-0.02, 0.02], yaw: [0.0, 0.3927]}
    - name: bowl
      type: bowl
      size: [0.08, 0.03]
      rgba: [0.3, 0.45, 0.8, 1.0]
      density: 1500.0
      placement: {x: [-0.22, -0.16], y: [0.11, 0.18]}   # in pour's area (skills/pour.yaml)
    - name: counter
      type: box
      size: [0.06, 0.06, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [0.08, 0.12], y: [0.12, 0.2]}   # in carry's area (x <= 0.15)
  particles:
    - {name: beads, inside: cup, count: 10, radius: 0.005, density: 2500.0, friction: 0.2}
subtasks:
  - id: open_drawer
    skill: open
    bind: {articulated: cabinet}
    params: {threshold: 0.15}
    success: {type: joint_above, joint: cabinet/drawer, value: 0.15}
  - id: reach_cup
    skill: reach
    bind: {target: cup}
    params:
      relative_to: top
      offset_low: [-0.01, -0.01, 0.02]
      offset_high: [0.01, 0.01, 0.06]
    after: [open_drawer]
  - id: grasp_cup
    skill: grasp
    bind: {object: cup}
    # Pinch the rim (1.2 cm deep), so the palm stays clear of the cup's opening.
    params: {depth: 0.012, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: cup}
    after: [reach_cup]
  - id: lift_cup
    skill: lift
    bind: {object: cup}
    # 14 cm: the cup's bottom must clear the drawer's 10 cm walls before carry moves sideways.
    params: {height: 0.14, lifted: 0.02}
    success:
      type: all_of
      of:
        - {type: in_gripper, object: cup}
        - {type: lifted, object: cup, height: 0.12}
    after: [grasp_cup]
  - id: carry_cup
    skill: carry
    bind: {object: cup, to: bowl}
    params: {clearance_low: 0.06, clearance_high: 0.08}
    # success: carry's own (the cup held over the bowl at the sampled clearance)
    after: [lift_cup]
  - id: pour_beads
    skill: pour
    bind: {container: cup, into: bowl}
    params: {fraction: 0.8, upright_deg: 15.0}
    success:
      type: all_of
      of:
        - {type: particles_in, group: beads, container: bowl, fraction: 0.8}
        - {type: in_gripper, object: cup}
        - {type: upright, object: cup, max_tilt_deg: 15.0}   # so place can start
    after: [carry_cup]
  - id: carry_to_counter
    skill: carry
    bind: {object: cup, to: counter}
    # success: carry's own (the cup held over the counter)
    after: [pour_beads]
  - id: place_cup
    skill: place
    bind: {object: cup, on: counter}
    params: {xy_tolerance: 0.03}
    success:
      type: all_of
      of:
        - {type: on, object: cup, support: counter}
        - {type: upright, object: cup, max_tilt_deg: 20.0}
    after: [carry_to_counter]
