# chair_assembly: the chair of the reference write-up's furniture table ("Chair Simple"): four legs
# into the underside of a seat lying upside down, as the table's legs go into its top, then the
# backrest into a slot along the seat's rear (+y) edge. Every insertion is from above with the
# hand pointing down: a leg's foot into a ring, the backrest's bottom edge into the slot. A weld
# connects a part that sits within 2 cm of its socket, aligned (the backrest also square to the
# slot, within 10 degrees either way round), and the assembly then moves as one body.
# The backrest (a panel 13 cm wide, 1.2 cm thick, 14 cm tall, thin along y: the fingers close
# along y) stands upright in a rack behind the seat, so carrying it to the slot never passes over
# the legs; the hand over the slot is 3 cm deep along x and the rear legs stand 4.5 cm or more
# to its sides. Turned over, the chair stands on its legs and its back points down from the
# seat: with the seat on the table, a back that stood up from the seat would have to go in from
# below (see docs/tasks.md).
# yaml-language-server: $schema=schema.json
name: chair_assembly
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
subtasks:
  # leg0 -> socket 3
  - id: reach_leg0
    skill: reach
    bind: {target: leg0}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_leg0
    skill: grasp
    bind: {object: leg0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg0}
    after: [reach_leg0]
  - id: lift_leg0
    skill: lift
    bind: {object: leg0}
    params: {height: 0.15, lifted: 0.02}
    after: [grasp_leg0]
  - id: carry_leg0
    skill: carry
    bind: {object: leg0, to: seat/socket3}
    after: [lift_leg0]
  - id: insert_leg0
    skill: place
    bind: {object: leg0, on: seat/socket3}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg0, b: seat}
    after: [carry_leg0]
  # leg1 -> socket 2
  - id: reach_leg1
    skill: reach
    bind: {target: leg1}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_leg1
    skill: grasp
    bind: {object: leg1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg1}
    after: [reach_leg1]
  - id: lift_leg1
    skill: lift
    bind: {object: leg1}
    params: {height: 0.15, lifted: 0.02}
    after: [grasp_leg1]
  - id: carry_leg1
    skill: carry
    bind: {object: leg1, to: seat/socket2}
    after: [lift_leg1]
  - id: insert_leg1
    skill: place
    bind: {object: leg1, on: seat/socket2}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg1, b: seat}
    after: [carry_leg1]
  # leg2 -> socket 0
  - id: reach_leg2
    skill: reach
    bind: {target: leg2}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_leg2
    skill: grasp
    bind: {object: leg2}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg2}
    after: [reach_leg2]
  - id: lift_leg2
    skill: lift
    bind: {object: leg2}
    params: {height: 0.15, lifted: 0.02}
    after: [grasp_leg2]
  - id: carry_leg2
    skill: carry
    bind: {object: leg2, to: seat/socket0}
    after: [lift_leg2]
  - id: insert_leg2
    skill: place
    bind: {object: leg2, on: seat/socket0}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg2, b: seat}
    after: [carry_leg2]
  # leg3 -> socket 1
  - id: reach_leg3
    skill: reach
    bind: {target: leg3}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_leg3
    skill: grasp
    bind: {object: leg3}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg3}
    after: [reach_leg3]
  - id: lift_leg3
    skill: lift
    bind: {object: leg3}
    params: {height: 0.15, lifted: 0.02}
    after: [grasp_leg3]
  - id: carry_leg3
    skill: carry
    bind: {object: leg3, to: seat/socket1}
    after: [lift_leg3]
  - id: insert_leg3
    skill: place
    bind: {object: leg3, on: seat/socket1}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: leg3, b: seat}
    after: [carry_leg3]
  # the backrest, once the legs are in
  - id: reach_back
    skill: reach
    bind: {target: back}
    params: {relative_to: top, offset_low: [-0.01, -0.005, 0.02], offset_high: [0.01, 0.005, 0.06]}
    after: [insert_leg0, insert_leg1, insert_leg2, insert_leg3]
  - id: grasp_back
    skill: grasp
    bind: {object: back}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: back}
    after: [reach_back]
  - id: lift_back
    skill: lift
    bind: {object: back}
    params: {lifted: 0.02}     # the automatic height: its bottom over the legs standing in the seat
    after: [grasp_back]
  - id: carry_back
    skill: carry
    bind: {object: back, to: seat/socket4}
    after: [lift_back]
  - id: insert_back
    skill: place
    bind: {object: back, on: seat/socket4}
    params: {xy_tolerance: 0.02, foot: true}
    success: {type: connected, a: back, b: seat}
    after: [carry_back]
