<mujoco model="hinged_cabinet">
  <compiler angle="radian" />
  <asset>
    <mesh name="object_mesh" file="mesh_object.stl" />
    <mesh name="door_mesh" file="mesh_door.stl" />
  </asset>
  <worldbody>
    <body>
      <body name="object">
        <geom name="floor" type="box" pos="0 0 -0.052" size="0.1 0.12 0.008" rgba="0.55 0.4 0.3 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="back" type="box" pos="0.092 0 0" size="0.008 0.12 0.06" rgba="0.55 0.4 0.3 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="left" type="box" pos="0 -0.112 0" size="0.1 0.008 0.06" rgba="0.55 0.4 0.3 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="right" type="box" pos="0 0.112 0" size="0.1 0.008 0.06" rgba="0.55 0.4 0.3 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="top" type="box" pos="0.05 0 0.052" size="0.05 0.12 0.008" rgba="0.55 0.4 0.3 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <body name="door" pos="-0.1 -0.12 0">
          <joint name="door" type="hinge" axis="0 0 1" range="0 1.75" limited="true" damping="0.5" frictionloss="0.05" armature="0.01" />
          <geom name="d_front" type="box" pos="-0.009 0.12 0.001" size="0.008 0.119 0.059" rgba="0.73 0.64 0.58 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <geom name="d_flap" type="box" pos="0.05 0.12 0.069" size="0.049 0.119 0.008" rgba="0.73 0.64 0.58 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <geom name="d_pin" type="cylinder" pos="0.05 0.215 0.097" size="0.008 0.02" rgba="0.2 0.2 0.2 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
          <site name="handle" pos="0.05 0.215 0.097" size="0.004" rgba="1 0 0 0" />
          <site name="hinge" pos="0 0 0.097" size="0.004" rgba="1 0 0 0" />
          <geom type="mesh" mesh="door_mesh" group="1" contype="0" conaffinity="0" rgba="0.73 0.64 0.58 1" mass="1e-8" />
        </body>
        <site name="floor" pos="-0.05 0 -0.044" size="0.004" rgba="0 1 0 0" />
        <geom type="mesh" mesh="object_mesh" group="1" contype="0" conaffinity="0" rgba="0.55 0.4 0.3 1" mass="1e-8" />
      </body>
      <site name="bottom_site" pos="0 0 -0.06" size="0.005" rgba="0 0 0 0" />
      <site name="top_site" pos="0 0 0.06" size="0.005" rgba="0 0 0 0" />
      <site name="horizontal_radius_site" pos="0.1 0.12 0" size="0.005" rgba="0 0 0 0" />
    </body>
  </worldbody>
</mujoco>
