<?xml version="1.0"?>
<!-- The corridor scenario's 5-joint arm (datasets/scenarios/corridor.yaml) as
     URDF, joint for joint the DH table Rz(q + theta_offset) Tz(d) Tx(a)
     Rx(alpha): joint i's origin is the previous row's Tz(d) Tx(a) Rx(alpha)
     times Rz(theta_offset_i), its axis z. base_link is the mobile base; the
     fixed joint arm_mount is the scenario's base_from_arm, so that the chain
     from arm_base to hand is the DH table's arm_from_hand and the chain from
     base_link to hand is base_from_hand. -->
<robot name="corridor_arm">
  <link name="base_link"/>
  <link name="arm_base"/>
  <link name="shoulder"/>
  <link name="upper_arm"/>
  <link name="forearm"/>
  <link name="wrist"/>
  <link name="flange"/>
  <link name="hand"/>
  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/><child link="arm_base"/>
    <origin xyz="0.10 0 0.40" rpy="0 0 0"/>
  </joint>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="arm_base"/><child link="shoulder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="1"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/>
    <origin xyz="0 0 0.35" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.3" upper="2.2" effort="10" velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/>
    <origin xyz="0.30 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.4" upper="2.4" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm"/><child link="wrist"/>
    <origin xyz="0.25 0 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="1"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="10" velocity="1"/>
  </joint>
  <joint name="flange_to_hand" type="fixed">
    <parent link="flange"/><child link="hand"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
</robot>
