<mujoco model="couplings">
  <compiler angle="radian" autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="-0.2 1.5"/>
    <geom type="capsule" size="0.007"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.05 0.03 0.01"/>
      <!-- a: a locked abduction, a linear coupling about a reference -->
      <body name="a" pos="0.04 0 0.01">
        <joint name="a_abd" axis="1 0 0" range="-0.5 0.5"/>
        <joint name="a_prox"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="a_mid" pos="0 0 0.04">
          <joint name="a_mid" ref="0.2"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="a_dist" pos="0 0 0.03">
            <joint name="a_dist"/>
            <geom fromto="0 0 0 0 0 0.02"/>
          </body>
        </body>
      </body>
      <!-- b: a quadratic coupling -->
      <body name="b" pos="0.013 0 0.01">
        <joint name="b_prox"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="b_mid" pos="0 0 0.04">
          <joint name="b_mid"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="b_dist" pos="0 0 0.03">
            <joint name="b_dist"/>
            <geom fromto="0 0 0 0 0 0.02"/>
          </body>
        </body>
      </body>
      <!-- c: a Jaco-style tendon held at its length -->
      <body name="c" pos="-0.013 0 0.01">
        <joint name="c_prox"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="c_dist" pos="0 0 0.04">
          <joint name="c_dist"/>
          <geom fromto="0 0 0 0 0 0.03"/>
        </body>
      </body>
      <!-- d: three joints on one pulled tendon -->
      <body name="d" pos="-0.04 0 0.01">
        <joint name="d_1"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="d_2" pos="0 0 0.04">
          <joint name="d_2"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="d_3" pos="0 0 0.03">
            <joint name="d_3"/>
            <geom fromto="0 0 0 0 0 0.02"/>
          </body>
        </body>
      </body>
      <!-- e: a thumb whose flexion follows finger b's through two tendons -->
      <body name="e" pos="0 -0.03 0.01" euler="0 0 3.14159265358979">
        <joint name="e_flex"/>
        <geom fromto="0 0 0 0 0 0.04"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="c_cpl">
      <joint joint="c_prox" coef="0.4"/>
      <joint joint="c_dist" coef="-0.4"/>
    </fixed>
    <fixed name="d_pull">
      <joint joint="d_1" coef="1"/>
      <joint joint="d_2" coef="0.5"/>
      <joint joint="d_3" coef="0.25"/>
    </fixed>
    <fixed name="t_e"><joint joint="e_flex" coef="2"/></fixed>
    <fixed name="t_b"><joint joint="b_prox" coef="1"/></fixed>
  </tendon>
  <equality>
    <joint joint1="a_abd" polycoef="0.25 0 0 0 0"/>
    <joint joint1="a_dist" joint2="a_mid" polycoef="0.1 0.5 0 0 0"/>
    <joint joint1="b_dist" joint2="b_mid" polycoef="0 0.8 0.3 0 0"/>
    <tendon tendon1="c_cpl"/>
    <tendon tendon1="t_e" tendon2="t_b" polycoef="0 1 0.5 0 0"/>
    <joint joint1="d_1" joint2="a_prox" active="false"/>
  </equality>
  <actuator>
    <motor name="d_motor" tendon="d_pull" ctrlrange="-1 1" gear="2"/>
  </actuator>
</mujoco>
