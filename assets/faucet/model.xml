<mujoco model="faucet">
  <compiler angle="radian" />
  <asset>
    <mesh name="object_mesh" file="mesh_object.stl" />
    <mesh name="lever_mesh" file="mesh_lever.stl" />
  </asset>
  <worldbody>
    <body>
      <body name="object">
        <geom name="column" type="box" pos="0 0 0" size="0.03 0.03 0.2" rgba="0.7 0.72 0.75 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="arm" type="box" pos="-0.11 0 0.188" size="0.08 0.012 0.012" rgba="0.7 0.72 0.75 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="nozzle" type="box" pos="-0.178 0 0.161" size="0.012 0.012 0.015" rgba="0.7 0.72 0.75 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="valve_box" type="box" pos="-0.12 0.15 -0.16" size="0.03 0.03 0.04" rgba="0.7 0.72 0.75 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <body name="lever" pos="-0.12 0.15 -0.119">
          <joint name="valve" type="hinge" axis="0 0 1" range="0 1.6" limited="true" damping="0.3" frictionloss="0.05" armature="0.01" />
          <geom name="l_hub" type="cylinder" pos="0 0 0.008" size="0.012 0.008" rgba="0.25 0.25 0.28 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <geom name="l_bar" type="box" pos="0 0.035 0.008" size="0.006 0.035 0.005" rgba="0.25 0.25 0.28 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <geom name="l_pin" type="cylinder" pos="0 0.07 0.028" size="0.008 0.02" rgba="0.25 0.25 0.28 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <site name="handle" pos="0 0.07 0.028" size="0.004" rgba="1 0 0 0" />
          <site name="hinge" pos="0 0 0.028" size="0.004" rgba="1 0 0 0" />
          <geom type="mesh" mesh="lever_mesh" group="1" contype="0" conaffinity="0" rgba="0.25 0.25 0.28 1" mass="1e-8" />
        </body>
        <site name="spout" pos="-0.178 0 0.146" size="0.004" rgba="0 0 1 0" />
        <geom type="mesh" mesh="object_mesh" group="1" contype="0" conaffinity="0" rgba="0.7 0.72 0.75 1" mass="1e-8" />
      </body>
      <site name="bottom_site" pos="0 0 -0.2" size="0.005" rgba="0 0 0 0" />
      <site name="top_site" pos="0 0 0.2" size="0.005" rgba="0 0 0 0" />
      <site name="horizontal_radius_site" pos="0.03 0.03 0" size="0.005" rgba="0 0 0 0" />
    </body>
  </worldbody>
</mujoco>
