<mujoco model="table_top">
  <asset>
    <mesh name="base_mesh" file="mesh.stl"/>
  </asset>
  <worldbody>
<body pos="0 0 0" name="base_root">
  <joint type="free" name="base_joint0" />
  <site pos="-0.09 0.0 0.012" size="0.004" rgba="0 1 0 0" name="base_socket0" />
  <site pos="0.09 0.0 0.012" size="0.004" rgba="0 1 0 0" name="base_socket1" />
  <site pos="0.0 0.0 0.096" size="0.004" rgba="0 1 0 0" name="base_socket2" />
  <site pos="0.0 0.0 0.192" size="0.004" rgba="0 1 0 0" name="base_socket3" />
  <site type="sphere" group="0" pos="0 0 0" size="0.002 0.002 0.002" rgba="1 0 0 0" name="base_default_site" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.12 0.05 0.012" pos="0.0 0.0 0.0" group="0" name="base_slab" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.004 0.048 0.006" pos="-0.109 0.0 0.018000000000000002" group="0" name="base_slot0_xn" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.004 0.048 0.006" pos="-0.071 0.0 0.018000000000000002" group="0" name="base_slot0_xp" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.015 0.004 0.006" pos="-0.09 -0.044 0.018000000000000002" group="0" name="base_slot0_yn" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.015 0.004 0.006" pos="-0.09 0.044 0.018000000000000002" group="0" name="base_slot0_yp" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.004 0.048 0.006" pos="0.071 0.0 0.018000000000000002" group="0" name="base_slot1_xn" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.004 0.048 0.006" pos="0.109 0.0 0.018000000000000002" group="0" name="base_slot1_xp" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.015 0.004 0.006" pos="0.09 -0.044 0.018000000000000002" group="0" name="base_slot1_yn" />
  <geom quat="1.0 0.0 0.0 0.0" rgba="0.5 0 0 1" density="500.0" friction="1.0 0.005 0.0001" solref="0.02 1.0" solimp="0.9 0.95 0.001" type="box" size="0.015 0.004 0.006" pos="0.09 0.044 0.018000000000000002" group="0" name="base_slot1_yp" />
  <geom type="mesh" mesh="base_mesh" group="1" contype="0" conaffinity="0" rgba="0.62 0.5 0.36 1" mass="1e-8" />
</body>
  </worldbody>
</mujoco>
