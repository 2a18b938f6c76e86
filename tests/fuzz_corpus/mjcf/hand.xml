<mujoco model="fuzzhand">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <default class="f"><joint axis="0 1 0" range="-0.2 1.6"/><geom type="capsule" size="0.008"/></default>
  </default>
  <tendon><fixed name="couple"><joint joint="a2" coef="1"/><joint joint="a3" coef="1"/></fixed></tendon>
  <worldbody>
    <body name="palm">
      <joint name="wrist" axis="1 0 0" range="-1 1"/>
      <geom type="box" size="0.01 0.04 0.04"/>
      <site name="s" pos="0 0 0"/>
      <body name="a1" childclass="f" pos="0.01 0.02 0.04">
        <joint name="a1"/><geom fromto="0 0 0 0 0 0.04"/>
        <body name="a2" pos="0 0 0.04"><joint name="a2"/><geom fromto="0 0 0 0 0 0.03"/>
          <body name="a3" pos="0 0 0.03"><joint name="a3"/><geom type="ellipsoid" size="0.01 0.008 0.012"/></body>
        </body>
      </body>
      <body name="b1" childclass="f" pos="0.01 -0.02 0.04">
        <joint name="b1"/><joint name="b1x" axis="1 0 0" pos="0 0 0.001"/><geom type="cylinder" size="0.008 0.02"/>
        <body name="b2" pos="0 0 0.04"><joint name="b2"/><geom type="sphere" size="0.009"/></body>
      </body>
    </body>
  </worldbody>
  <equality><joint joint1="b2" joint2="b1" polycoef="0 0.5 0 0 0"/></equality>
</mujoco>
