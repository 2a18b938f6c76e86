<?xml version="1.0"?>
<robot name="gripper">
  <link name="base">
    <visual><geometry><box size="4 1 1"/></geometry></visual>
  </link>
  <link name="mount">
    <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.5" length="0.5"/></geometry></collision>
  </link>
  <link name="left">
    <visual><origin xyz="0 0 1"/><geometry><box size="0.4 0.4 2"/></geometry></visual>
  </link>
  <link name="left_tip">
    <visual><geometry><box size="0.5 0.5 0.5"/></geometry></visual>
  </link>
  <link name="right">
    <visual><origin xyz="0 0 1"/><geometry><box size="0.4 0.4 2"/></geometry></visual>
  </link>
  <link name="right_tip">
    <visual><geometry><sphere radius="0.3"/></geometry></visual>
  </link>
  <joint name="base_mount" type="fixed">
    <parent link="base"/><child link="mount"/><origin xyz="0 0 0.5"/>
  </joint>
  <joint name="left_slide" type="prismatic">
    <parent link="mount"/><child link="left"/><origin xyz="-1 0 0.5"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="1" velocity="1"/>
  </joint>
  <joint name="left_tip_joint" type="revolute">
    <parent link="left"/><child link="left_tip"/><origin xyz="0 0 2"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><dynamics damping="0.3" friction="0.25"/>
  </joint>
  <joint name="right_slide" type="prismatic">
    <parent link="mount"/><child link="right"/><origin xyz="1 0 0.5" rpy="0 0 3.141592653589793"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.8" effort="1" velocity="1"/>
    <mimic joint="left_slide"/>
  </joint>
  <joint name="right_tip_joint" type="fixed">
    <parent link="right"/><child link="right_tip"/><origin xyz="0 0 2"/>
  </joint>
</robot>
