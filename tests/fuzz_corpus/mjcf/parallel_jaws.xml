<mujoco model="parallel_jaws">
  <!-- A Panda/Rethink-style parallel gripper: the jaws slide along y, 0 is
       shut (the pads meet), 4 cm is open; the guide blocks of the two jaws
       overlap by 2 mm in x under the palm (their bodies never meet in MuJoCo), and every finger geom is
       contype 0 conaffinity 1, so MuJoCo never collides the jaws with each
       other (the palm, of default masks, still meets them). -->
  <compiler angle="radian"/>
  <default>
    <geom contype="0" conaffinity="1"/>
  </default>
  <worldbody>
    <body name="hand">
      <geom name="palm" type="box" size="0.03 0.06 0.01" contype="1"/>
      <body name="left" pos="0 0 0.01">
        <joint name="left_slide" type="slide" axis="0 1 0" range="0 0.04"/>
        <geom name="left_guide" type="box" size="0.006 0.03 0.004" pos="-0.005 0 -0.006"/>
        <geom name="left_pad" type="box" size="0.01 0.004 0.02" pos="0 0.004 0.03"/>
      </body>
      <body name="right" pos="0 0 0.01">
        <joint name="right_slide" type="slide" axis="0 -1 0" range="0 0.04"/>
        <geom name="right_guide" type="box" size="0.006 0.03 0.004" pos="0.005 0 -0.006"/>
        <geom name="right_pad" type="box" size="0.01 0.004 0.02" pos="0 -0.004 0.03"/>
      </body>
    </body>
  </worldbody>
</mujoco>
