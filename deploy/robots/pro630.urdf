<?xml version="1.0"?>
<!--
  Elephant Robotics myCobot Pro 630 with a suction tool, for ExS2D (docs/architecture.md §4).

  Kinematics: built straight from the official modified-DH table (reference pro630-protocol-and-kinematics.md
  §2.1, §2.4): for each MDH row T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i) Rz(theta_i), so the joint origin is
  xyz = (a_{i-1}, -d_i sin(alpha_{i-1}), d_i cos(alpha_{i-1})), rpy = (alpha_{i-1}, 0, 0), axis z.
  Joint value = robot angle (what get_angles() reports, converted to rad), with NO offsets:
    [0, -90, 0, -90, 0, 0] deg (upright)        -> flange at (0, 0.141, 0.835) m
    [0, 0, 0, 0, 0, 0] deg (stretched along +x) -> flange at (0.535, 0.141, 0.110) m
  link6 is the flange frame (what get_coords() reports). tool_tip is the suction cup tip, 0.10 m along the
  flange z axis; the tool frame has the flange orientation (tool z points out of the cup).

  Limits: the controller's soft limits (J1 +-180, J2 -270..90, J3 +-150, J4 -260..80, J5 +-168, J6 +-174 deg).
  Velocity: no joint speed is published; 1.885 rad/s (108 deg/s) is the controller's joint feed-rate cap.

  COLLISION GEOMETRY CONVENTION: urdfdom 3.0.1 has no <capsule>. Every <cylinder> collision element in this
  file is a CAPSULE: radius = the capsule radius, length = the length of its core segment (distance between
  the centres of the two hemispherical caps), centred on the element origin along its local z axis. The
  capsule therefore extends radius beyond each end of the cylinder. common/robot (RobotModel) reads it this
  way; other consumers (e.g. a MuJoCo model) should use capsule geoms with the same size.
  The suction tool capsule stops 0.01 m short of the tip so that touching an object with the cup is not a
  collision; the cup itself is compliant.

  Inertial values are rough estimates (total about 8.5 kg) for simulation only.
-->
<robot name="pro630">

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.006" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.004"/>
    </inertial>
    <collision name="base">
      <!-- capsule z 0.06..0.085, radius 0.06: extends from the table (z 0) to z 0.145 -->
      <origin xyz="0 0 0.0725" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.025"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.205" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="1.885"/>
  </joint>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.0027"/>
    </inertial>
    <collision name="shoulder">
      <!-- vertical shoulder housing around the J1 axis, up to the J2 axis -->
      <origin xyz="0 0 -0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.06"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.71238898" upper="1.57079633" effort="100" velocity="1.885"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.1345 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0025" ixy="0" ixz="0" iyy="0.0133" iyz="0" izz="0.0133"/>
    </inertial>
    <collision name="upper_arm">
      <!-- along link2 x from 0.06 m past the J2 axis (that part lies inside the shoulder housing of link1,
           and starting at the axis would pin base_link and link2 at 0.01 m apart in every pose) to the
           elbow (J3) -->
      <origin xyz="0.1645 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.209"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.269 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.61799388" upper="2.61799388" effort="100" velocity="1.885"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0.133 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.0012" ixy="0" ixz="0" iyy="0.0074" iyz="0" izz="0.0074"/>
    </inertial>
    <collision name="forearm">
      <!-- along link3 x from the elbow (J3) to the J4 housing, in the upper arm's plane -->
      <origin xyz="0.133 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.045" length="0.266"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.266 0 0.088" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.53785606" upper="1.39626340" effort="100" velocity="1.885"/>
  </joint>

  <link name="link4">
    <inertial>
      <origin xyz="0 0.0475 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0006"/>
    </inertial>
    <collision name="wrist1_housing">
      <!-- J4 housing on the J4 axis, bridging the 0.088 m lateral offset (d4) back to the forearm. It is
           symmetric about the J4 axis, so it can ride on link4 (adjacent to both link3 and link5). -->
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.088"/></geometry>
    </collision>
    <collision name="wrist1">
      <!-- along link4 y from J4 to the J5 axis (d5 = 0.095 m) -->
      <origin xyz="0 0.0475 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.095"/></geometry>
    </collision>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0.095 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.93215314" upper="2.93215314" effort="100" velocity="1.885"/>
  </joint>

  <link name="link5">
    <inertial>
      <origin xyz="0 -0.0265 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0004"/>
    </inertial>
    <collision name="wrist2">
      <!-- along link5 -y from the J5 axis to the flange (d6 = 0.053 m) -->
      <origin xyz="0 -0.0265 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.053"/></geometry>
    </collision>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 -0.053 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.03687290" upper="3.03687290" effort="100" velocity="1.885"/>
  </joint>

  <!-- Flange frame: the pose get_coords() reports. -->
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>

  <joint name="suction_tool_mount" type="fixed">
    <parent link="link6"/>
    <child link="suction_tool"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="suction_tool">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.15"/>
      <inertia ixx="0.00013" ixy="0" ixz="0" iyy="0.00013" iyz="0" izz="0.00003"/>
    </inertial>
    <collision name="suction_body">
      <!-- capsule core z 0.035..0.07, radius 0.02: covers z 0.015..0.09 (the flange disc is inside wrist2) -->
      <origin xyz="0 0 0.0525" rpy="0 0 0"/>
      <geometry><cylinder radius="0.02" length="0.035"/></geometry>
    </collision>
  </link>

  <joint name="tool_tip_joint" type="fixed">
    <parent link="suction_tool"/>
    <child link="tool_tip"/>
    <origin xyz="0 0 0.10" rpy="0 0 0"/>
  </joint>

  <!-- Suction cup tip: the tool frame used for picking and placing. -->
  <link name="tool_tip"/>

</robot>
