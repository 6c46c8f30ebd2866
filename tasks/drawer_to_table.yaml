# drawer_to_table: mixes both scenes: open the kitchen cabinet's drawer, take the cup out and
# set it down on the (upside-down) furniture table top.
# yaml-language-server: $schema=schema.json
name: drawer_to_table
description: Take the cup out of the drawer and set it on the table top.
scene:
  sim_timestep: 0.005
  control_freq: 20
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
    - name: top
      type: table_top
      size: [0.1, 0.08, 0.012]
      rgba: [0.75, 0.6, 0.4, 1.0]
      density: 800.0
      socket_inset: 0.03
      placement: {x: [-0.1, -0.06], y: [0.18, 0.22]}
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
    # 14 cm: the cup's bottom must clear the drawer's 10 cm front panel before carry moves off.
    params: {height: 0.14, lifted: 0.02}
    success:
      type: all_of
      of:
        - {type: in_gripper, object: cup}
        - {type: lifted, object: cup, height: 0.12}
    after: [grasp_cup]
  - id: carry_cup
    skill: carry
    bind: {object: cup, to: top}
    # The table top is lower than the lifted cup: carry holds the cup's height until it is
    # over the top (its default), or it would catch the drawer's front going down.
    params: {clearance_low: 0.06, clearance_high: 0.08, oracle_descends_far: false}
    after: [lift_cup]
  - id: place_cup
    skill: place
    bind: {object: cup, on: top}
    params: {xy_tolerance: 0.05}
    success:
      type: all_of
      of:
        - {type: on, object: cup, support: top, xy_tolerance: 0.08}
        - {type: upright, object: cup, max_tilt_deg: 20.0}
    after: [carry_cup]
