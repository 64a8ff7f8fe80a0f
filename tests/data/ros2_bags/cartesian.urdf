<robot name="cartesian">
  <!-- Three prismatic and three revolute joints, which reach every pose:
       base_link_from_tool0 = T(x, y, z) Rz(yaw) Ry(pitch) Rx(roll)
       (generate.mjs's /joint_states). -->
  <link name="base_link"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="tool0"/>
  <joint name="x" type="prismatic"><parent link="base_link"/><child link="l1"/><axis xyz="1 0 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="y" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="z" type="prismatic"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/>
    <limit lower="-5" upper="5" effort="1" velocity="1"/></joint>
  <joint name="yaw" type="continuous"><parent link="l3"/><child link="l4"/><axis xyz="0 0 1"/></joint>
  <joint name="pitch" type="continuous"><parent link="l4"/><child link="l5"/><axis xyz="0 1 0"/></joint>
  <joint name="roll" type="continuous"><parent link="l5"/><child link="tool0"/><axis xyz="1 0 0"/></joint>
</robot>
