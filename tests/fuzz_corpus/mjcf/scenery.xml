<mujoco model="scenery">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <light pos="0 0 2"/>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <camera name="overview" pos="0.5 0.5 0.5"/>
    <body name="table" pos="0 0 -0.2">
      <geom type="box" size="0.3 0.3 0.02"/>
    </body>
    <body name="target" mocap="true" pos="0.2 0 0.1">
      <site name="target_site" size="0.01"/>
    </body>
    <body name="cube" pos="0.1 0.1 0.02">
      <freejoint/>
      <geom type="box" size="0.02 0.02 0.02"/>
    </body>
    <body name="mount" pos="0 0 0.3">
      <body name="palm">
        <joint name="wrist" axis="0 0 1" range="-1 1"/>
        <geom type="box" size="0.04 0.02 0.01"/>
        <body name="left" pos="0.03 0 0.01">
          <joint name="left_base" axis="0 1 0" range="-0.5 1.5"/>
          <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.05"/>
          <body name="left_tip" pos="0 0 0.05">
            <joint name="left_tip" axis="0 1 0" range="0 1.5"/>
            <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.03"/>
          </body>
        </body>
        <body name="right" pos="-0.03 0 0.01">
          <joint name="right_base" axis="0 -1 0" range="-0.5 1.5"/>
          <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.05"/>
          <body name="right_tip" pos="0 0 0.05">
            <joint name="right_tip" axis="0 -1 0" range="0 1.5"/>
            <geom type="capsule" size="0.008" fromto="0 0 0 0 0 0.03"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
