<!-- Joint dynamics from the file: armature and frictionloss given by a
     default class and on a joint (test fixture written for grasplab). -->
<mujoco model="joint_dynamics">
  <default>
    <default class="finger">
      <joint type="hinge" axis="0 1 0" range="0 1.5" armature="0.002" frictionloss="0.05" damping="0.1"/>
      <geom type="capsule" size="0.008 0.02"/>
    </default>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.04 0.04 0.01"/>
      <body name="f1" pos="0.03 0 0.01" childclass="finger">
        <joint name="f1_base"/>
        <geom pos="0 0 0.02"/>
        <body name="f1_tip" pos="0 0 0.04">
          <joint name="f1_tip" armature="0.001" frictionloss="0"/>
          <geom pos="0 0 0.02"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
