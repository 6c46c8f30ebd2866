# shelf_assembly_goal: the shelf (tasks/shelf_assembly.yaml) given by its goal: both side panels
# and both boards welded to the base. The same scene and the same 20 subtasks with no `after:`:
# the order is the high level's to find, and it matters: a board needs the sides' pegs (the
# middle one) or tops (the top one), and the top board closes the space the middle one goes
# into. A carry requires its part lifted 12 cm (out of its rack, over what stands); an insertion
# is persistent. The subtasks are listed in an order drawn once with random.Random(29).shuffle.
# yaml-language-server: $schema=schema.json
name: shelf_assembly_goal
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
goal:
  type: all_of
  of:
    - {type: connected, a: side0, b: base}
    - {type: connected, a: side1, b: base}
    - {type: connected, a: board0, b: base}
    - {type: connected, a: board1, b: base}
subtasks:
  - id: insert_side1
    skill: place
    bind: {object: side1, on: base/socket1}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: side1, b: base}
  # the middle board, once both sides stand: carried in over the sides' tops
    persistent: true          # done while the part stays welded
  - id: lift_board0
    skill: lift
    bind: {object: board0}
    params: {lifted: 0.02}
  - id: carry_side0
    skill: carry
    bind: {object: side0, to: base/socket0}
    requires: {type: lifted, object: side0, height: 0.12}   # clear of what stands
  - id: insert_board1
    skill: place
    bind: {object: board1, on: base/socket3}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: board1, b: base}
    persistent: true          # done while the part stays welded
  - id: reach_board1
    skill: reach
    bind: {target: board1}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: lift_side1
    skill: lift
    bind: {object: side1}
    params: {lifted: 0.02}
  - id: insert_board0
    skill: place
    bind: {object: board0, on: base/socket2}
    # Let go, the hand rises 12 cm over the board's top, clear of the sides' tops: 2 cm up (the
    # default) it was still between them, and going for the top board it turned the shelf.
    params: {xy_tolerance: 0.02, foot: true, clear: 0.12}
    success: {type: connected, a: board0, b: base}
  # the top board
    persistent: true          # done while the part stays welded
  - id: insert_side0
    skill: place
    bind: {object: side0, on: base/socket0}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: side0, b: base}
  # side1 -> slot 1
    persistent: true          # done while the part stays welded
  - id: lift_side0
    skill: lift
    bind: {object: side0}
    params: {lifted: 0.02}
  - id: grasp_side1
    skill: grasp
    bind: {object: side1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: side1}
  - id: reach_side0
    skill: reach
    bind: {target: side0}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: grasp_board0
    skill: grasp
    bind: {object: board0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: board0}
  # side0 -> slot 0
  - id: carry_board0
    skill: carry
    bind: {object: board0, to: base/socket2}
    params: {clearance_low: 0.11, clearance_high: 0.13}
    requires: {type: lifted, object: board0, height: 0.12}   # clear of what stands
  - id: reach_side1
    skill: reach
    bind: {target: side1}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: lift_board1
    skill: lift
    bind: {object: board1}
    params: {lifted: 0.02}
  - id: carry_board1
    skill: carry
    bind: {object: board1, to: base/socket3}
    requires: {type: lifted, object: board1, height: 0.12}   # clear of what stands
  - id: carry_side1
    skill: carry
    bind: {object: side1, to: base/socket1}
    requires: {type: lifted, object: side1, height: 0.12}   # clear of what stands
  - id: reach_board0
    skill: reach
    bind: {target: board0}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  - id: grasp_side0
    skill: grasp
    bind: {object: side0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: side0}
  - id: grasp_board1
    skill: grasp
    bind: {object: board1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: board1}
