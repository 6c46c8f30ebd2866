<mujoco model="rack">
  <compiler angle="radian" />
  <asset>
    <mesh name="object_mesh" file="mesh_object.stl" />
  </asset>
  <worldbody>
    <body>
      <body name="object">
        <geom name="plate" type="box" pos="0 0 -0.012" size="0.021 0.052 0.003" rgba="0.35 0.35 0.38 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="wall_xn" type="box" pos="-0.015 0 0.003" size="0.006 0.052 0.012" rgba="0.35 0.35 0.38 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="wall_xp" type="box" pos="0.015 0 0.003" size="0.006 0.052 0.012" rgba="0.35 0.35 0.38 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="wall_yn" type="box" pos="0 -0.046 0.003" size="0.009 0.006 0.012" rgba="0.35 0.35 0.38 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <geom name="wall_yp" type="box" pos="0 0.046 0.003" size="0.009 0.006 0.012" rgba="0.35 0.35 0.38 1" group="3" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500" />
        <site name="floor" pos="0 0 -0.009" size="0.004" rgba="0 1 0 0" />
        <geom type="mesh" mesh="object_mesh" group="1" contype="0" conaffinity="0" rgba="0.35 0.35 0.38 1" mass="1e-8" />
      </body>
      <site name="bottom_site" pos="0 0 -0.015" size="0.005" rgba="0 0 0 0" />
      <site name="top_site" pos="0 0 0.015" size="0.005" rgba="0 0 0 0" />
      <site name="horizontal_radius_site" pos="0.021 0.052 0" size="0.005" rgba="0 0 0 0" />
    </body>
  </worldbody>
</mujoco>
