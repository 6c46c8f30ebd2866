# drawer_stash: open the cabinet's drawer, put the box from the table into it, and push the
# drawer shut. Written as a new user writes a task: the shipped skills with their defaults (no
# params), and a success predicate only where it says what the task is for.
# yaml-language-server: $schema=schema.json
name: drawer_stash
description: Open the drawer, put the box in it, close the drawer.
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE
  hold_upright: true
  robot_init_noise: 0.15
  objects:
    - name: cabinet
      type: drawer_cabinet
      size: [0.12, 0.12, 0.07]
      rgba: [0.55, 0.4, 0.3, 1.0]
      drawer_travel: 0.2
      placement: {x: [0.08, 0.12], y: [-0.12, -0.08], yaw: [-0.1, 0.1]}
    # Beside the pulled-out drawer, with room for the hand around it.
    - name: box
      type: box
      size: [0.02, 0.02, 0.025]
      rgba: [0.85, 0.25, 0.2, 1.0]
      density: 500.0
      placement: {x: [-0.15, 0.05], y: [0.14, 0.22], yaw: [0.0, 1.5708]}
subtasks:
  - id: open_drawer
    skill: open
    bind: {articulated: cabinet}
  - id: reach_box
    skill: reach
    bind: {target: box}
    after: [open_drawer]
  - id: grasp_box
    skill: grasp
    bind: {object: box}
    after: [reach_box]
  - id: lift_box
    skill: lift
    bind: {object: box}
    after: [grasp_box]
  - id: carry_box
    skill: carry
    bind: {object: box, to: cabinet/inside}
    after: [lift_box]
  - id: place_box
    skill: place
    bind: {object: box, on: cabinet/inside}
    success: {type: inside, object: box, container: cabinet}
    after: [carry_box]
  - id: close_drawer
    skill: close
    bind: {articulated: cabinet}
    success:
      type: all_of
      of:
        - {type: inside, object: box, container: cabinet}
        - {type: not, of: {type: joint_above, joint: cabinet/drawer, value: 0.01}}
    after: [place_box]
