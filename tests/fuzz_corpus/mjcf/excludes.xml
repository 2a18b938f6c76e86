<mujoco model="excludes">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="0 1.5"/>
    <geom type="capsule" size="0.008"/>
  </default>
  <worldbody>
    <body name="post"><geom type="box" size="0.01 0.01 0.01" pos="1 0 0"/></body>
    <body name="palm">
      <geom type="box" size="0.04 0.02 0.01"/>
      <body name="pad" pos="0 0 0.012"><geom type="box" size="0.01 0.01 0.002"/></body>
      <body name="f1" pos="0.03 0 0.01">
        <joint name="f1_base"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="f1_mid" pos="0 0 0.04">
          <joint name="f1_mid"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="f1_tip" pos="0 0 0.03">
            <joint name="f1_tip"/>
            <geom fromto="0 0 0 0 0 0.02"/>
          </body>
        </body>
      </body>
      <body name="f2" pos="-0.03 0 0.01" euler="0 0 3.14159265358979">
        <joint name="f2_base"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="f2_mid" pos="0 0 0.04">
          <joint name="f2_mid"/>
          <geom fromto="0 0 0 0 0 0.03"/>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="pad" body2="f1_tip"/>
    <exclude body1="f1_mid" body2="f2_mid"/>
    <exclude body1="palm" body2="f2"/>
    <exclude body1="post" body2="palm"/>
  </contact>
</mujoco>
