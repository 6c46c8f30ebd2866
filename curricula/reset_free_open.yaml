# Reset-free training of `open` with a reset policy (close the drawer, bring the hand back):
# the forward policy pulls for up to 100 steps or until the drawer is open, then the reset
# policy has 100 steps to return to a state near one the scene started in; only a failed reset
# is a hard reset (an intervention). Leave No Trace aborts a forward action whose reset value is
# below q_min = -(1 - 0.3) * sum(0.95^t, t < 100) = -13.9 (the reset critic discounts with
# open's gamma 0.95; Leave No Trace's undiscounted form is -(1 - 0.3) * 100).
# The reset policy is warm-started as the forward one is: 30 noisy demonstrations of the
# scripted close_drawer oracle (push the drawer shut, rise clear of the handle, go home), then
# behaviour cloning and DemoSAC's Q-filtered BC.
type: reset_free
description: open the drawer / close it again, without resets
forward_skill: open
reset_skill: close_drawer
switch_every: 100           # forward steps before the reset policy takes over
q_min_fraction: 0.3
reset_horizon: 100          # steps of one reset attempt
reset_oracle: close_drawer
reset_demos: 30
reset_demo_noise: 0.2
# "Reset" means the drawer within 1 cm of an initial opening and the hand within 10 cm of an
# initial hand position: the robot's joint noise spreads its starting hand over ~10 cm (std per
# axis), so that is inside the start distribution, not a sloppier one.
reset_tolerance: 0.1
reset_joint_tolerance: 0.01
# Distances are in tolerance units (a 1 cm drawer opening = a 10 cm hand offset = 1), so the
# reward -tanh(distance / 3) still slopes with the hand 1 m from home and cannot ignore a drawer
# left 3 cm open (in metres it would weigh a tenth of the hand's offset).
reset_reward_scale: 3.0
# The reset policy's transitions also go into the forward policy's replay buffer, relabelled
# with the forward reward (SAC is off-policy): the forward policy learns from both halves of the
# budget. Not the other way round: given the forward steps, the reset critic learnt that an open
# drawer is far from a reset and Leave No Trace aborted 84 of 149 forward episodes (seed 1).
share_data: true
# The forward policy's train settings in both modes: open's, plus 2,500 critic-only updates
# before the actor moves (after cloning the critic has not yet seen the cloned policy's own
# mistakes; without them seed 1's forward policy fell from 80% to 10% validation within 2,500
# steps and never recovered reset-free), and the best-validated model is shipped.
forward_train: {critic_warmup: 2500, select: best}
