<mujoco model="box">
  <asset>
    <mesh name="side_mesh" file="mesh.stl"/>
  </asset>
  <worldbody>
<body pos="0 0 0" name="side_root">
  <joint type="free" name="side_joint0" />
  <site type="sphere" group="0" pos="0 0 0" size="0.002 0.002 0.002" rgba="1 0 0 0" name="side_default_site" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.006 0.03 0.09" pos="0.0 0.0 0.0" group="0" name="side_body" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.01 0.004 0.004" pos="-0.016 -0.018 -0.009999999999999995" group="0" name="side_peg0n0" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.01 0.004 0.004" pos="-0.016 0.018 -0.009999999999999995" group="0" name="side_peg0n1" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.01 0.004 0.004" pos="0.016 -0.018 -0.009999999999999995" group="0" name="side_peg0p0" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.01 0.004 0.004" pos="0.016 0.018 -0.009999999999999995" group="0" name="side_peg0p1" />
  <geom type="mesh" mesh="side_mesh" group="1" contype="0" conaffinity="0" rgba="0.66 0.52 0.36 1" mass="1e-8" />
</body>
  </worldbody>
</mujoco>
