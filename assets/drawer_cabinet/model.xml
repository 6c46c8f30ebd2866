<mujoco model="drawer_cabinet">
  <compiler angle="radian"/>
  <worldbody>
    <body>
      <body name="object">
        <geom name="floor" type="box" pos="0 0 -0.062" size="0.12 0.12 0.008" rgba="0.55 0.4 0.3 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="top" type="box" pos="0 0 0.062" size="0.12 0.12 0.008" rgba="0.55 0.4 0.3 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="left" type="box" pos="0 -0.112 0" size="0.12 0.008 0.07" rgba="0.55 0.4 0.3 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="right" type="box" pos="0 0.112 0" size="0.12 0.008 0.07" rgba="0.55 0.4 0.3 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="back" type="box" pos="0.112 0 0" size="0.008 0.12 0.07" rgba="0.55 0.4 0.3 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
        <body name="drawer" pos="-0.0095 0 -0.003">
          <joint name="drawer" type="slide" axis="-1 0 0" range="0 0.2" limited="true"
                 damping="5" frictionloss="0.5" armature="0.01"/>
          <geom name="d_floor" type="box" pos="0 0 -0.045" size="0.1105 0.101 0.005" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="d_front" type="box" pos="-0.1055 0 0" size="0.005 0.101 0.05" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="d_back" type="box" pos="0.1055 0 -0.03" size="0.005 0.101 0.02" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="d_left" type="box" pos="0 -0.096 -0.03" size="0.1105 0.005 0.02" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="d_right" type="box" pos="0 0.096 -0.03" size="0.1105 0.005 0.02" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="post_l" type="box" pos="-0.148 -0.06 0" size="0.0375 0.006 0.006" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="post_r" type="box" pos="-0.148 0.06 0" size="0.0375 0.006 0.006" rgba="0.73 0.64 0.58 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <geom name="handle" type="capsule" fromto="-0.1855 -0.06 0 -0.1855 0.06 0" size="0.007" rgba="0.2 0.2 0.2 1" group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"/>
          <site name="handle" pos="-0.1855 0 0" size="0.004" rgba="1 0 0 0"/>
          <site name="inside" pos="0 0 -0.04" size="0.004" rgba="0 1 0 0"/>
        </body>
      </body>
      <site name="bottom_site" pos="0 0 -0.07" size="0.005" rgba="0 0 0 0"/>
      <site name="top_site" pos="0 0 0.07" size="0.005" rgba="0 0 0 0"/>
      <site name="horizontal_radius_site" pos="0.12 0.12 0" size="0.005" rgba="0 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
