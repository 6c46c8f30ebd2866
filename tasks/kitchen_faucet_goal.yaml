# kitchen_faucet_goal: the write-up's kitchen (tasks/kitchen_faucet.yaml) given by its goal: the
# cup on the table's tray with its water, the faucet shut. The same scene and subtasks with no
# `after:`: the order is the high level's to find, and it matters: opened before the cup stands
# under the spout, the faucet empties its reservoir onto the counter and the cup can never be
# filled. The cup is taken twice (out of the cabinet, then full from under the spout): the second
# reach, grasp, lift and carry require the cup filled (else a high level earned them with the
# empty cup on its way to the counter), the first reach the door open. open_cabinet is persistent
# (done while the door stays open); place_cup is not: the cup leaves the counter full. The
# subtasks are listed in a shuffled order (random.Random(27)): file order opens the faucet first.
# yaml-language-server: $schema=schema.json
name: kitchen_faucet_goal
description: The write-up's kitchen given by its goal; the order is the high level's to find.
scene:
  sim_timestep: 0.005
  control_freq: 20
  controller: OSC_POSE
  hold_upright: true
  robot_init_noise: 0.15
  objects:
    - name: cabinet
      type: hinged_cabinet
      size: [0.1, 0.12, 0.06]
      rgba: [0.55, 0.4, 0.3, 1.0]
      placement: {x: [0.11, 0.15], y: [0.18, 0.22], yaw: [-0.1, 0.1]}
    # In the front part, towards the free side of the door: the flap's corner stays over the
    # hinge side when the door is open.
    - name: cup
      type: cup
      size: [0.03, 0.045]
      rgba: [0.85, 0.85, 0.9, 1.0]
      density: 450.0
      placement: {inside: cabinet, x: [-0.005, 0.005], y: [0.025, 0.035], yaw: [0.0, 0.3927]}
    - name: faucet
      type: faucet
      size: [0.03, 0.03, 0.28]
      rgba: [0.7, 0.72, 0.75, 1.0]
      placement: {x: [0.24, 0.24], y: [-0.22, -0.22]}
    # The spout's outlet is 17.8 cm in front of the column (x 0.062): the counter under it.
    - name: counter
      type: box
      size: [0.06, 0.06, 0.005]
      rgba: [0.2, 0.6, 0.3, 1.0]
      density: 2000.0
      placement: {x: [0.062, 0.062], y: [-0.22, -0.22]}
    - name: tray
      type: box
      size: [0.06, 0.06, 0.005]
      rgba: [0.3, 0.45, 0.8, 1.0]
      density: 2000.0
      # Clear of the open door: the palm, 21 cm wide, came to rest on the door's flap 1.6 cm
      # before the cup reached a tray nearer the cabinet (5 of 40 episodes).
      placement: {x: [-0.06, -0.03], y: [-0.08, -0.06]}
  particles:
    # 1 cm balls: 19 fill the cup to its brim (by its volume: skillchain/sim/world_state.py), and the
    # reservoir holds no more: the valve stays open while the hand goes to shut it, and 24 heaped
    # over the rim, where the water met the palm and the cup hung 1.6 cm over the tray (3 of 40).
    - {name: water, source: faucet, count: 19, radius: 0.01, density: 1000.0, rate: 6.0, open_above: 1.0}
goal:
  type: all_of
  of:
    - {type: on, object: cup, support: tray}
    - {type: filled, container: cup, fraction: 0.7}
    - {type: joint_below, joint: faucet/valve, value: 0.1}
subtasks:
  - id: open_faucet
    skill: open_hinge
    bind: {articulated: faucet}
    params: {threshold: 1.3}
    success: {type: joint_above, joint: faucet/valve, value: 1.2}
  - id: close_faucet
    skill: close_hinge
    bind: {articulated: faucet}
    # Shut after the filling (shut alone holds from the start, before anything flowed).
    success:
      type: all_of
      of:
        - {type: joint_below, joint: faucet/valve, value: 0.1}
        - {type: filled, container: cup, fraction: 0.8}
  - id: carry_to_table
    skill: carry
    bind: {object: cup, to: tray}
    requires: {type: filled, container: cup, fraction: 0.8}
  - id: place_cup
    skill: place
    bind: {object: cup, on: counter}
    # Within 1.5 cm of the counter's middle, under the spout: the water falls there.
    params: {xy_tolerance: 0.015}
    success:
      type: all_of
      of:
        - {type: on, object: cup, support: counter}
        - {type: upright, object: cup, max_tilt_deg: 15.0}
        - {type: not, of: {type: in_gripper, object: cup}}   # released
  - id: reach_full_cup
    skill: reach
    bind: {target: cup}
    params:
      relative_to: top
      offset_low: [-0.01, -0.01, 0.02]
      offset_high: [0.01, 0.01, 0.06]
    requires: {type: filled, container: cup, fraction: 0.8}
  - id: grasp_cup
    skill: grasp
    bind: {object: cup}
    # Pinch the rim (1.2 cm deep), so the palm stays clear of the cup's opening.
    params: {depth: 0.012, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: cup}
  - id: open_cabinet
    skill: open_hinge
    bind: {articulated: cabinet}
    params: {threshold: 1.3}
    success: {type: joint_above, joint: cabinet/door, value: 1.2}
    persistent: true          # done while the door stays open
  - id: reach_cup
    skill: reach
    bind: {target: cup}
    params:
      relative_to: top
      offset_low: [-0.01, -0.01, 0.02]
      offset_high: [0.01, 0.01, 0.06]
    requires: {type: joint_above, joint: cabinet/door, value: 1.2}   # the cup is behind the door
  - id: lift_cup
    skill: lift
    bind: {object: cup}
    # 15 cm: the cup's bottom must clear the cabinet's 12 cm sides before carry moves sideways.
    params: {height: 0.15, lifted: 0.02}
    success:
      type: all_of
      of:
        - {type: in_gripper, object: cup}
        - {type: lifted, object: cup, height: 0.13}
  - id: place_on_table
    skill: place
    bind: {object: cup, on: tray}
    params: {xy_tolerance: 0.03}
    success:
      type: all_of
      of:
        - {type: on, object: cup, support: tray}
        - {type: upright, object: cup, max_tilt_deg: 15.0}
        - {type: filled, container: cup, fraction: 0.7}   # it arrives with its water
  - id: carry_to_counter
    skill: carry
    bind: {object: cup, to: counter}
  - id: lift_full_cup
    skill: lift
    bind: {object: cup}
    requires: {type: filled, container: cup, fraction: 0.8}
    # Low: the spout is over it, and the wrist rises with the hand.
    params: {height: 0.05, lifted: 0.02}
    success:
      type: all_of
      of:
        - {type: in_gripper, object: cup}
        - {type: lifted, object: cup, height: 0.03}
  - id: fill_cup
    skill: fill
    bind: {container: cup}
    params: {fraction: 0.8}
    success: {type: filled, container: cup, fraction: 0.8}
  - id: grasp_full_cup
    skill: grasp
    bind: {object: cup}
    params: {depth: 0.012, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    requires: {type: filled, container: cup, fraction: 0.8}
    success: {type: in_gripper, object: cup}
