<mujoco model="cylinder">
  <asset>
    <mesh name="leg_mesh" file="mesh.stl"/>
  </asset>
  <worldbody>
<body pos="0 0 0" name="leg_main">
  <geom rgba="0.5 0 0 1" margin="0.001" density="500.0" friction="1 0.03 0.0001" solref="0.01 0.5" solimp="0.9 0.95 0.001" type="cylinder" size="0.015 0.07" pos="0 0 0" group="0" name="leg_g0" condim="4" />
  <joint type="free" damping="0.0001" name="leg_joint0" />
  <site type="sphere" group="0" pos="0 0 0" size="0.002 0.002 0.002" rgba="1 0 0 1" name="leg_default_site" />
  <geom type="mesh" mesh="leg_mesh" group="1" contype="0" conaffinity="0" rgba="0.8 0.65 0.45 1" mass="1e-8" />
</body>
  </worldbody>
</mujoco>
