<mujoco model="angle_fragment">
  <!-- A gripper fragment written to be merged under another file's
       <compiler angle="radian"> (robosuite's grippers): it sets no angle
       unit, so read alone its ranges are degrees (MuJoCo's default). -->
  <worldbody>
    <body name="base">
      <geom type="box" size="0.02 0.02 0.01"/>
      <body name="a" pos="0.015 0 0.01" euler="0 0 0.5">
        <joint name="a_flex" axis="1 0 0" range="0 1.51"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.006"/>
      </body>
      <body name="b" pos="-0.015 0 0.01">
        <joint name="b_flex" axis="-1 0 0" range="-0.2 1.51"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.006"/>
      </body>
    </body>
  </worldbody>
</mujoco>
