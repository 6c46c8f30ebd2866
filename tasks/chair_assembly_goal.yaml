# chair_assembly_goal: the chair (tasks/chair_assembly.yaml) given by its goal: every leg and the
# backrest welded into the seat. The same scene and the same 25 subtasks with no `after:`: the
# order is the high level's to find. A carry requires its part lifted 12 cm (carried from where
# the grasp leaves it, 2 cm up, a part sweeps through the legs standing in their row or in the
# seat); an insertion is persistent (done while the part stays welded). The subtasks are listed in
# an order drawn once with random.Random(28).shuffle.
# yaml-language-server: $schema=schema.json
name: chair_assembly_goal
description: Insert four legs into an upside-down chair seat, then the backrest into its slot.
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  controller: OSC_POSE
  hold_upright: true
  objects:
    - name: seat
      type: table_top
      size: [0.1, 0.11, 0.012]
      rgba: [0.7, 0.55, 0.38, 1.0]
      density: 800.0
      sockets:
        - {at: [-0.06, -0.07], size: [0.028]}
        - {at: [0.06, -0.07], size: [0.028]}
        - {at: [0.06, 0.02], size: [0.028]}
        - {at: [-0.06, 0.02], size: [0.028]}
        - {at: [0.0, 0.085], shape: slot, size: [0.075, 0.015]}   # the backrest's slot
      placement: {x: [0.0, 0.03], y: [-0.01, 0.02]}
    - name: leg0
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03
      placement: {x: [-0.20, -0.18], y: [-0.27, -0.23]}
    - name: leg1
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03
      placement: {x: [-0.10, -0.08], y: [-0.27, -0.23]}
    - name: leg2
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03
      placement: {x: [0.00, 0.02], y: [-0.27, -0.23]}
    - name: leg3
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03
      placement: {x: [0.10, 0.12], y: [-0.27, -0.23]}
    - name: rack
      type: rack
      size: [0.075, 0.015, 0.012]
      rgba: [0.35, 0.35, 0.38, 1.0]
      placement: {x: [-0.01, 0.02], y: [0.24, 0.25]}
    - name: back
      type: box
      size: [0.065, 0.006, 0.07]
      rgba: [0.72, 0.56, 0.4, 1.0]
      density: 600.0
      torsional_friction: 0.03
      placement: {inside: rack}
  connections:
    - {part: leg0, to: seat, socket: 3, min_cos: 0.94}
    - {part: leg1, to: seat, socket: 2, min_cos: 0.94}
    - {part: leg2, to: seat, socket: 0, min_cos: 0.94}
    - {part: leg3, to: seat, socket: 1, min_cos: 0.94}
    - {part: back, to: seat, socket: 4, min_cos: 0.94, max_yaw_deg: 10.0}
goal:
  type: all_of
  of:
    - {type: connected, a: leg0, b: seat}
    - {type: connected, a: leg1, b: seat}
    - {type: connected, a: leg2, b: seat}
    - {type: connected, a: leg3, b: seat}
    - {type: connected, a: back, b: seat}
subtasks:
  - id: insert_leg1
    skill: place
    bind: {object: leg1, on: seat/socket2}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg1, b: seat}
  # leg2 -> socket 0
    persistent: true          # done while the part stays welded
  - id: lift_leg3
    skill: lift
    bind: {object: leg3}
    params: {height: 0.15, lifted: 0.02}
  - id: insert_leg3
    skill: place
    bind: {object: leg3, on: seat/socket1}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg3, b: seat}
  # the backrest, once the legs are in
    persistent: true          # done while the part stays welded
  - id: grasp_leg2
    skill: grasp
    bind: {object: leg2}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg2}
  - id: reach_leg0
    skill: reach
    bind: {target: leg0}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: reach_back
    skill: reach
    bind: {target: back}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
  # leg0 -> socket 3
  - id: lift_leg1
    skill: lift
    bind: {object: leg1}
    params: {height: 0.15, lifted: 0.02}
  - id: grasp_back
    skill: grasp
    bind: {object: back}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: back}
  - id: carry_leg1
    skill: carry
    bind: {object: leg1, to: seat/socket2}
    requires: {type: lifted, object: leg1, height: 0.12}   # clear of what stands
  - id: reach_leg2
    skill: reach
    bind: {target: leg2}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: reach_leg3
    skill: reach
    bind: {target: leg3}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: insert_leg2
    skill: place
    bind: {object: leg2, on: seat/socket0}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg2, b: seat}
  # leg3 -> socket 1
    persistent: true          # done while the part stays welded
  - id: grasp_leg0
    skill: grasp
    bind: {object: leg0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg0}
  - id: insert_back
    skill: place
    bind: {object: back, on: seat/socket4}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: back, b: seat}
    persistent: true          # done while the part stays welded
  - id: reach_leg1
    skill: reach
    bind: {target: leg1}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: lift_leg2
    skill: lift
    bind: {object: leg2}
    params: {height: 0.15, lifted: 0.02}
  - id: carry_leg2
    skill: carry
    bind: {object: leg2, to: seat/socket0}
    requires: {type: lifted, object: leg2, height: 0.12}   # clear of what stands
  - id: carry_back
    skill: carry
    bind: {object: back, to: seat/socket4}
    requires: {type: lifted, object: back, height: 0.12}   # clear of what stands
  - id: grasp_leg1
    skill: grasp
    bind: {object: leg1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg1}
  - id: insert_leg0
    skill: place
    bind: {object: leg0, on: seat/socket3}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg0, b: seat}
  # leg1 -> socket 2
    persistent: true          # done while the part stays welded
  - id: carry_leg3
    skill: carry
    bind: {object: leg3, to: seat/socket1}
    requires: {type: lifted, object: leg3, height: 0.12}   # clear of what stands
  - id: grasp_leg3
    skill: grasp
    bind: {object: leg3}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg3}
  - id: carry_leg0
    skill: carry
    bind: {object: leg0, to: seat/socket3}
    requires: {type: lifted, object: leg0, height: 0.12}   # clear of what stands
  - id: lift_back
    skill: lift
    bind: {object: back}
    params: {lifted: 0.02}     # the automatic height: its bottom over the legs standing in the seat
  - id: lift_leg0
    skill: lift
    bind: {object: leg0}
    params: {height: 0.15, lifted: 0.02}
