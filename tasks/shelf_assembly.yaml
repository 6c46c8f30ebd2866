# shelf_assembly: the shelf of the reference write-up's furniture table: two side panels into the
# slots of a base, then two boards: the middle one lowered between the sides onto their pegs, the
# top one onto the sides' top edges. Every insertion is from above with the hand pointing down;
# a weld connects a part within 2 cm of its socket (a slot, or a ledge: a point over the base
# where a board comes to rest), aligned and square to the base, and the assembly then moves as
# one body.
# The fingers close along y, so the parts are pinched across y: a side panel (1.2 cm thick along
# x, 6 cm wide, 18 cm tall, a row of pegs 8 cm up on both faces) by its two upright edges, a
# board (5 cm wide) across its width. The side panels stand upright in racks behind the base,
# the boards lie flat in front of it. The middle board (14 cm long) has 1.4 cm to spare at each
# end between the sides and rests 6 mm deep on the pegs; it is carried in 11-13 cm over its
# ledge, clear of the sides' tops (20 cm up), and place lowers it between them.
# yaml-language-server: $schema=schema.json
name: shelf_assembly
description: Insert two side panels into a shelf's base, then lower two boards onto them.
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  controller: OSC_POSE
  hold_upright: true
  objects:
    - name: base
      type: table_top
      size: [0.12, 0.05, 0.012]
      rgba: [0.62, 0.5, 0.36, 1.0]
      density: 1500.0
      sockets:
        - {at: [-0.09, 0.0], shape: slot, size: [0.015, 0.04]}   # side0
        - {at: [0.09, 0.0], shape: slot, size: [0.015, 0.04]}    # side1
        - {at: [0.0, 0.0], shape: ledge, height: 0.084}          # the middle board, on the pegs
        - {at: [0.0, 0.0], shape: ledge, height: 0.18}           # the top board, on the sides' tops
      placement: {x: [-0.04, -0.01], y: [-0.01, 0.02]}
    - name: rack0
      type: rack
      size: [0.015, 0.04, 0.012]
      rgba: [0.35, 0.35, 0.38, 1.0]
      placement: {x: [-0.14, -0.12], y: [0.22, 0.24]}
    - name: rack1
      type: rack
      size: [0.015, 0.04, 0.012]
      rgba: [0.35, 0.35, 0.38, 1.0]
      placement: {x: [0.04, 0.06], y: [0.22, 0.24]}
    - name: side0
      type: box
      size: [0.006, 0.03, 0.09]
      rgba: [0.66, 0.52, 0.36, 1.0]
      density: 600.0
      torsional_friction: 0.03
      pegs: [0.08]
      placement: {inside: rack0}
    - name: side1
      type: box
      size: [0.006, 0.03, 0.09]
      rgba: [0.66, 0.52, 0.36, 1.0]
      density: 600.0
      torsional_friction: 0.03
      pegs: [0.08]
      placement: {inside: rack1}
    - name: board0
      type: box
      size: [0.07, 0.025, 0.013]
      rgba: [0.78, 0.62, 0.44, 1.0]
      density: 500.0
      placement: {x: [-0.15, -0.13], y: [-0.25, -0.22]}
    - name: board1
      type: box
      size: [0.105, 0.025, 0.013]
      rgba: [0.78, 0.62, 0.44, 1.0]
      density: 500.0
      placement: {x: [0.07, 0.09], y: [-0.25, -0.22]}
  connections:
    - {part: side0, to: base, socket: 0, min_cos: 0.94, max_yaw_deg: 10.0}
    - {part: side1, to: base, socket: 1, min_cos: 0.94, max_yaw_deg: 10.0}
    - {part: board0, to: base, socket: 2, min_cos: 0.94, max_yaw_deg: 10.0}
    - {part: board1, to: base, socket: 3, min_cos: 0.94, max_yaw_deg: 10.0}
subtasks:
  # side0 -> slot 0
  - id: reach_side0
    skill: reach
    bind: {target: side0}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: grasp_side0
    skill: grasp
    bind: {object: side0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: side0}
    after: [reach_side0]
  - id: lift_side0
    skill: lift
    bind: {object: side0}
    params: {lifted: 0.02}
    after: [grasp_side0]
  - id: carry_side0
    skill: carry
    bind: {object: side0, to: base/socket0}
    after: [lift_side0]
  - id: insert_side0
    skill: place
    bind: {object: side0, on: base/socket0}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: side0, b: base}
    after: [carry_side0]
  # side1 -> slot 1
  - id: reach_side1
    skill: reach
    bind: {target: side1}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: grasp_side1
    skill: grasp
    bind: {object: side1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: side1}
    after: [reach_side1]
  - id: lift_side1
    skill: lift
    bind: {object: side1}
    params: {lifted: 0.02}
    after: [grasp_side1]
  - id: carry_side1
    skill: carry
    bind: {object: side1, to: base/socket1}
    after: [lift_side1]
  - id: insert_side1
    skill: place
    bind: {object: side1, on: base/socket1}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: side1, b: base}
    after: [carry_side1]
  # the middle board, once both sides stand: carried in over the sides' tops
  - id: reach_board0
    skill: reach
    bind: {target: board0}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
    after: [insert_side0, insert_side1]
  - id: grasp_board0
    skill: grasp
    bind: {object: board0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: board0}
    after: [reach_board0]
  - id: lift_board0
    skill: lift
    bind: {object: board0}
    params: {lifted: 0.02}
    after: [grasp_board0]
  - id: carry_board0
    skill: carry
    bind: {object: board0, to: base/socket2}
    params: {clearance_low: 0.11, clearance_high: 0.13}
    after: [lift_board0]
  - id: insert_board0
    skill: place
    bind: {object: board0, on: base/socket2}
    # Let go, the hand rises 12 cm over the board's top, clear of the sides' tops: 2 cm up (the
    # default) it was still between them, and going for the top board it turned the shelf.
    params: {xy_tolerance: 0.02, foot: true, clear: 0.12}
    success: {type: connected, a: board0, b: base}
    after: [carry_board0]
  # the top board
  - id: reach_board1
    skill: reach
    bind: {target: board1}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
    after: [insert_board0]
  - id: grasp_board1
    skill: grasp
    bind: {object: board1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: board1}
    after: [reach_board1]
  - id: lift_board1
    skill: lift
    bind: {object: board1}
    params: {lifted: 0.02}
    after: [grasp_board1]
  - id: carry_board1
    skill: carry
    bind: {object: board1, to: base/socket3}
    after: [lift_board1]
  - id: insert_board1
    skill: place
    bind: {object: board1, on: base/socket3}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: board1, b: base}
    after: [carry_board1]
