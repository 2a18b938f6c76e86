<mujoco model="actuators">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="0 1.5"/>
    <geom type="capsule" size="0.008"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.05 0.02 0.01"/>
      <body name="p" pos="0.04 0 0.01"><joint name="p"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="m" pos="0.02 0 0.01"><joint name="m"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="g" pos="0 0 0.01"><joint name="g"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="s" pos="-0.02 0 0.01"><joint name="s"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="i" pos="-0.04 0 0.01"><joint name="i"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="v" pos="0 0.015 0.01"><joint name="v"/><geom fromto="0 0 0 0 0 0.04"/></body>
      <body name="t" pos="0 -0.015 0.01">
        <joint name="t1"/><geom fromto="0 0 0 0 0 0.04"/>
        <body name="t2" pos="0 0 0.04"><joint name="t2"/><geom fromto="0 0 0 0 0 0.03"/></body>
      </body>
      <body name="u" pos="0.04 0.015 0.01"><joint name="u"/><geom fromto="0 0 0 0 0 0.04"/></body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="pull"><joint joint="t1" coef="1"/><joint joint="t2" coef="0.5"/></fixed>
  </tendon>
  <actuator>
    <position name="pos" joint="p" kp="10" forcerange="-0.7 0.7"/>
    <motor name="mot" joint="m" ctrlrange="-2 1" gear="0.5"/>
    <general name="gen_motor" joint="g" gainprm="3" ctrlrange="-1 1"/>
    <general name="gen_servo" joint="s" gainprm="5" biastype="affine" biasprm="0 -5 -0.1" forcerange="-0.4 0.4"/>
    <intvelocity name="iv" joint="i" kp="8" actrange="0 1.5" forcerange="-0.9 0.3"/>
    <velocity name="vel" joint="v" kv="1"/>
    <motor name="tendon_motor" tendon="pull" ctrlrange="-1 1" gear="3"/>
    <position name="unlimited" joint="u" kp="10"/>
  </actuator>
</mujoco>
