# free_pad_goal: a task with a real choice. Put the cube on one of two pads; a crate stands on
# one of them, drawn at every reset (`placement: {on: [pad_a, pad_b]}`), so for each layout
# exactly one pad can take the cube. The goal is `any_of`: either pad will do. Nothing in the
# mask says which pad is free (a carry or a place towards the occupied one may start, and
# fails); the high level must read it from where the crate stands. A place that meets the crate
# keeps the cube in the hand (or a failed place reruns the cube's chain), so a wrong pick can be
# recovered, at the cost of decisions: the budget of 6 decisions (`decisions:`) leaves room for
# the five subtasks and one failure, not for a detour to the other pad. The subtasks are listed
# in a shuffled order, drawn once:
# numpy.random.default_rng(2026).permutation(7) of reach, grasp, lift, carry_to_a, place_on_a,
# carry_to_b, place_on_b.
# yaml-language-server: $schema=schema.json
name: free_pad_goal
description: Put the cube on whichever of two pads is free (a crate occupies the other).
decisions: 6
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      rgba: [0.8, 0.2, 0.2, 1.0]
      placement: {x: [-0.10, 0.0], y: [-0.06, 0.06], yaw: [0.0, 1.5]}
    - name: pad_a
      type: box
      size: [0.05, 0.05, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [-0.04, 0.02], y: [0.15, 0.2]}
    - name: pad_b
      type: box
      size: [0.05, 0.05, 0.005]
      rgba: [0.2, 0.3, 0.7, 1.0]
      density: 2000.0
      placement: {x: [-0.04, 0.02], y: [-0.2, -0.15]}
    # 4 cm tall: a cube carried to the occupied pad (5-10 cm above its top) passes over it. It
    # covers most of the pad and is heavy (2.6 kg): at 800 kg/m³ and 7 cm wide, the learned
    # place shoved it aside in 6 of 9 layouts and set the cube on the pad after all.
    - name: crate
      type: box
      size: [0.045, 0.045, 0.02]
      rgba: [0.6, 0.45, 0.25, 1.0]
      density: 8000.0
      placement: {on: [pad_a, pad_b], x: [-0.004, 0.004], y: [-0.004, 0.004], yaw: [0.0, 0.3]}
goal:
  type: any_of
  of:
    - {type: on, object: cube, support: pad_a}
    - {type: on, object: cube, support: pad_b}
subtasks:
  - id: reach_cube
    skill: reach
    bind: {target: cube}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: carry_to_a
    skill: carry
    bind: {object: cube, to: pad_a}
  - id: carry_to_b
    skill: carry
    bind: {object: cube, to: pad_b}
  - id: grasp_cube
    skill: grasp
    bind: {object: cube}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: cube}
  - id: place_on_b
    skill: place
    bind: {object: cube, on: pad_b}
    success: {type: on, object: cube, support: pad_b}
    persistent: true          # done while the cube rests on pad_b
  - id: place_on_a
    skill: place
    bind: {object: cube, on: pad_a}
    success: {type: on, object: cube, support: pad_a}
    persistent: true          # done while the cube rests on pad_a
  - id: lift_cube
    skill: lift
    bind: {object: cube}
