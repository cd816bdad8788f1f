<?xml version="1.0"?>
<robot name="paper_arm">
  <link name="base" />
  <link name="turret">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0" />
      <mass value="0.1" />
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.001" />
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.06" length="0.1" />
      </geometry>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0" />
      <material name="grey">
        <color rgba="0.6 0.6 0.65 1.0" />
      </material>
    </visual>
  </link>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.0 0.0 0.4" rpy="0.0 -0.0 0.0" />
      <mass value="0.5" />
      <inertia ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.001" />
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.03" length="0.8" />
      </geometry>
      <origin xyz="0.0 0.0 0.4" rpy="0.0 -0.0 0.0" />
      <material name="grey">
        <color rgba="0.6 0.6 0.65 1.0" />
      </material>
    </visual>
  </link>
  <link name="forearm">
    <inertial>
      <origin xyz="0.0 0.0 0.4" rpy="0.0 -0.0 0.0" />
      <mass value="0.5" />
      <inertia ixx="0.05" ixy="0.0" ixz="0.0" iyy="0.05" iyz="0.0" izz="0.001" />
    </inertial>
    <visual>
      <geometry>
        <cylinder radius="0.025" length="0.8" />
      </geometry>
      <origin xyz="0.0 0.0 0.4" rpy="0.0 -0.0 0.0" />
      <material name="grey">
        <color rgba="0.6 0.6 0.65 1.0" />
      </material>
    </visual>
  </link>
  <link name="fingertip">
    <visual>
      <geometry>
        <sphere radius="0.05" />
      </geometry>
      <material name="rubber">
        <color rgba="0.9 0.4 0.1 1.0" />
      </material>
    </visual>
  </link>
  <joint name="turret_joint" type="revolute">
    <parent link="base" />
    <child link="turret" />
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0" />
    <axis xyz="0.0 0.0 1.0" />
    <limit effort="1000.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <joint name="shoulder_joint" type="revolute">
    <parent link="turret" />
    <child link="upper_arm" />
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
    <limit effort="1000.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm" />
    <child link="forearm" />
    <origin xyz="0.0 0.0 0.8" rpy="0.0 -0.0 0.0" />
    <axis xyz="0.0 1.0 0.0" />
    <limit effort="1000.0" velocity="10.0" lower="-3.141592653589793" upper="3.141592653589793" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <joint name="fingertip_joint" type="fixed">
    <parent link="forearm" />
    <child link="fingertip" />
    <origin xyz="0.0 0.0 0.8" rpy="0.0 -0.0 0.0" />
  </joint>
</robot>
