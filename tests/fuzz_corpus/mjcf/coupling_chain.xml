<mujoco model="coupling_chain">
  <!-- Couplings of couplings, as robosuite's Robotiq 140 and three-finger
       grippers write them: the inner finger follows the driver, the inner
       knuckle (its own chain from the palm) follows the inner finger; and a
       quadratic coupling followed linearly. -->
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="1 0 0" range="-0.9 0.9"/>
    <geom type="capsule" size="0.006"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.04 0.02 0.01"/>
      <body name="outer" pos="0.03 0 0.01">
        <joint name="drive" range="0 0.7"/>
        <geom fromto="0 0 0 0 0 0.05"/>
        <body name="inner" pos="0 0 0.05">
          <joint name="inner_finger"/>
          <geom fromto="0 0 0 0 0 0.04"/>
        </body>
      </body>
      <body name="knuckle" pos="0.012 0 0.01">
        <joint name="inner_knuckle"/>
        <geom fromto="0 0 0 0 0 0.05"/>
      </body>
      <body name="q" pos="-0.03 0 0.01">
        <joint name="q_prox" range="-0.2 1.2"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="q_mid" pos="0 0 0.04">
          <joint name="q_mid" range="-1 2"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="q_dist" pos="0 0 0.03">
            <joint name="q_dist" range="-1 3" ref="0.1"/>
            <geom fromto="0 0 0 0 0 0.02"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <!-- listed before the coupling it depends on -->
    <fixed name="k_cpl">
      <joint joint="inner_finger" coef="1"/>
      <joint joint="inner_knuckle" coef="3.5"/>
    </fixed>
    <fixed name="f_cpl">
      <joint joint="drive" coef="1"/>
      <joint joint="inner_finger" coef="1.5"/>
    </fixed>
  </tendon>
  <equality>
    <tendon tendon1="k_cpl"/>
    <tendon tendon1="f_cpl"/>
    <joint joint1="q_dist" joint2="q_mid" polycoef="0.05 2 0 0 0"/>
    <joint joint1="q_mid" joint2="q_prox" polycoef="0 0.5 0.25 0 0"/>
  </equality>
</mujoco>
