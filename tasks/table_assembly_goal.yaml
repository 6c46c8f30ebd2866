# table_assembly_goal: the table (tasks/table_assembly.yaml) given by its goal. The same scene
# and the same twenty subtasks, with no `after:`: the order is the high level's to find. The legs
# are listed near sockets first (leg3 -> socket 1 and leg2 -> socket 0, then the far ones), so
# that running the subtasks in file order carries leg1 and leg0 over legs that already stand in
# their sockets; within each leg the five subtasks are shuffled, drawn once with
# numpy.random.default_rng(2026).permutation(5) for each leg in turn. The insertions are
# persistent: done while the leg stands welded in its socket. A carry requires its leg lifted
# (its foot 12 cm up): carried from where the grasp leaves it, 2 cm up, a leg sweeps through the
# legs still standing in the row (14 cm tall) and knocks them over. That is a physical
# precondition on the carried leg, as the kitchen's drawer is open before the hand reaches in.
# yaml-language-server: $schema=schema.json
name: table_assembly_goal
description: Insert four legs into an upside-down table top; no order given, the goal says what must hold.
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  # The hand is held pointing straight down (robosuite's OSC lets it drift 10-50° over a few
  # skills, and a leg pinched near its top leans with it, past what its socket accepts).
  controller: OSC_POSE
  hold_upright: true
  objects:
    - name: top
      type: table_top
      size: [0.16, 0.12, 0.012]
      rgba: [0.75, 0.6, 0.4, 1.0]
      density: 800.0
      socket_radius: 0.032
      socket_inset: 0.05
      placement: {x: [0.0, 0.04], y: [0.1, 0.14]}
    - name: leg0
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03   # held near its top, a leg would otherwise swing in the fingers
      placement: {x: [-0.20, -0.18], y: [-0.27, -0.23]}
    - name: leg1
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03   # held near its top, a leg would otherwise swing in the fingers
      placement: {x: [-0.10, -0.08], y: [-0.27, -0.23]}
    - name: leg2
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03   # held near its top, a leg would otherwise swing in the fingers
      placement: {x: [0.0, 0.02], y: [-0.27, -0.23]}
    - name: leg3
      type: cylinder
      size: [0.015, 0.07]
      rgba: [0.8, 0.65, 0.45, 1.0]
      density: 600.0
      torsional_friction: 0.03   # held near its top, a leg would otherwise swing in the fingers
      placement: {x: [0.10, 0.12], y: [-0.27, -0.23]}
  # A leg held near its top leans up to ~15° in the pinch (robosuite's OSC does not hold the
  # hand's orientation), so the alignment test is cosine > 0.94 (20°) rather than the IKEA
  # environment's 0.99; the weld then pulls the leg upright into its socket.
  connections:
    - {part: leg0, to: top, socket: 3, min_cos: 0.94}
    - {part: leg1, to: top, socket: 2, min_cos: 0.94}
    - {part: leg2, to: top, socket: 0, min_cos: 0.94}
    - {part: leg3, to: top, socket: 1, min_cos: 0.94}
goal:
  type: all_of
  of:
    - {type: connected, a: leg0, b: top}
    - {type: connected, a: leg1, b: top}
    - {type: connected, a: leg2, b: top}
    - {type: connected, a: leg3, b: top}
subtasks:
  # leg3 -> socket 1
  - id: carry_leg3
    skill: carry
    bind: {object: leg3, to: top/socket1}
    requires: {type: lifted, object: leg3, height: 0.12}   # over the legs still standing (14 cm)
  - id: grasp_leg3
    skill: grasp
    bind: {object: leg3}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg3}
  - id: insert_leg3
    skill: place
    bind: {object: leg3, on: top/socket1}
    params: {xy_tolerance: 0.02, foot: true}   # a leaning leg: its foot, not its centre, goes in
    success: {type: connected, a: leg3, b: top}
    persistent: true          # done while the leg stands welded in its socket
  - id: reach_leg3
    skill: reach
    bind: {target: leg3}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: lift_leg3
    skill: lift
    bind: {object: leg3}
    # 15 cm: the carried leg's foot clears the legs still standing (14 cm tall).
    params: {height: 0.15, lifted: 0.02}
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
  - id: lift_leg2
    skill: lift
    bind: {object: leg2}
    # 15 cm: the carried leg's foot clears the legs still standing (14 cm tall).
    params: {height: 0.15, lifted: 0.02}
  - id: insert_leg2
    skill: place
    bind: {object: leg2, on: top/socket0}
    params: {xy_tolerance: 0.02, foot: true}   # a leaning leg: its foot, not its centre, goes in
    success: {type: connected, a: leg2, b: top}
    persistent: true          # done while the leg stands welded in its socket
  - id: carry_leg2
    skill: carry
    bind: {object: leg2, to: top/socket0}
    requires: {type: lifted, object: leg2, height: 0.12}   # over the legs still standing (14 cm)
  # leg1 -> socket 2
  - id: grasp_leg1
    skill: grasp
    bind: {object: leg1}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg1}
  - id: lift_leg1
    skill: lift
    bind: {object: leg1}
    # 15 cm: the carried leg's foot clears the legs still standing (14 cm tall).
    params: {height: 0.15, lifted: 0.02}
  - id: carry_leg1
    skill: carry
    bind: {object: leg1, to: top/socket2}
    requires: {type: lifted, object: leg1, height: 0.12}   # over the legs still standing (14 cm)
  - id: insert_leg1
    skill: place
    bind: {object: leg1, on: top/socket2}
    params: {xy_tolerance: 0.02, foot: true}   # a leaning leg: its foot, not its centre, goes in
    success: {type: connected, a: leg1, b: top}
    persistent: true          # done while the leg stands welded in its socket
  - id: reach_leg1
    skill: reach
    bind: {target: leg1}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  # leg0 -> socket 3
  - id: reach_leg0
    skill: reach
    bind: {target: leg0}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: carry_leg0
    skill: carry
    bind: {object: leg0, to: top/socket3}
    requires: {type: lifted, object: leg0, height: 0.12}   # over the legs still standing (14 cm)
  - id: insert_leg0
    skill: place
    bind: {object: leg0, on: top/socket3}
    params: {xy_tolerance: 0.02, foot: true}   # a leaning leg: its foot, not its centre, goes in
    success: {type: connected, a: leg0, b: top}
    persistent: true          # done while the leg stands welded in its socket
  - id: grasp_leg0
    skill: grasp
    bind: {object: leg0}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: leg0}
  - id: lift_leg0
    skill: lift
    bind: {object: leg0}
    # 15 cm: the carried leg's foot clears the legs still standing (14 cm tall).
    params: {height: 0.15, lifted: 0.02}
