<?xml version="1.0"?>
<!-- Mitsubishi MELFA RV-6SDL holding the 4 in x 4 in EPM (CapSim).
     Made by scripts/make_urdf.py from docs/robot.md: edit the script, not this file.
     Kinematics: docs/robot.md's standard DH table regrouped exactly (see the script): joint i turns
     about its own z after the fixed origin Tz(d_{i-1}) Tx(a_{i-1}) Rx(alpha_{i-1}) Rz(offset_i); the
     DH theta offsets are in the zero pose. Limits in rad, velocity = maximum speed in rad/s.
     Masses and inertias are an ASSUMPTION (no public data): each link is the solid cylinders and
     boxes drawn in its mesh, of one uniform effective density 2468.7 kg/m^3 chosen so that the
     arm (base to flange) weighs 58 kg (docs/robot.md); inertias are those solids' about their COM.
     EPM: NdFeB cylinder R 0.0508 m, L 0.1016 m, 7500 kg/m^3, on an aluminium (2700 kg/m^3) adapter
     block. Frame epm = E: origin at the magnet centre, +z along the magnetization. The default
     mount (joint epm_mount) puts the centre 0.085 m out along the flange axis and Ez along the
     flange x, perpendicular to the flange axis as in the paper; scenes override it (arm.epm_mount).
     Meshes are in millimetres, declared by scale="0.001 0.001 0.001". -->
<robot name="rv6sdl">
  <material name="arm"><color rgba="0.85 0.85 0.82 1"/></material>
  <material name="magnet"><color rgba="0.55 0.57 0.6 1"/></material>
  <!-- fixed pedestal (arm base frame A) -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <mass value="16.7523"/>
      <inertia ixx="0.091719" ixy="0" ixz="0" iyy="0.091719" iyz="0" izz="0.120617"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/base_link.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/base_link.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 1: moves with joint1 -->
  <link name="link1">
    <inertial>
      <origin xyz="0.00544205 0 0.273774" rpy="0 0 0"/>
      <mass value="16.1155"/>
      <inertia ixx="0.128464" ixy="0" ixz="-0.0066851" iyy="0.129916" iyz="0" izz="0.0654324"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link1.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link1.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 2: moves with joint2 -->
  <link name="link2">
    <inertial>
      <origin xyz="0.147039 0 -0.1175" rpy="0 0 0"/>
      <mass value="10.4848"/>
      <inertia ixx="0.0187558" ixy="0" ixz="0" iyy="0.187202" iyz="0" izz="0.195139"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link2.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link2.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 3: moves with joint3 -->
  <link name="link3">
    <inertial>
      <origin xyz="0.0186498 0 0" rpy="0 0 0"/>
      <mass value="5.50406"/>
      <inertia ixx="0.0134848" ixy="0" ixz="0" iyy="0.018673" iyz="0" izz="0.0171732"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link3.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link3.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 4: moves with joint4 -->
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.21" rpy="0 0 0"/>
      <mass value="7.0383"/>
      <inertia ixx="0.05811" ixy="0" ixz="0" iyy="0.05811" iyz="0" izz="0.0106454"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link4.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link4.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 5: moves with joint5 -->
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.78692"/>
      <inertia ixx="0.00251836" ixy="0" ixz="0" iyy="0.00251836" iyz="0" izz="0.00205853"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link5.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link5.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- link 6: moves with joint6 -->
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.0635" rpy="0 0 0"/>
      <mass value="0.25652"/>
      <inertia ixx="9.41428e-05" ixy="0" ixz="0" iyy="9.41428e-05" iyz="0" izz="0.000157119"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/link6.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/link6.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- J1: d 0.35, theta offset 0 deg, a 0.085, alpha -90 deg; -170..170 deg, 250 deg/s -->
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="4.363323129985824" effort="400.0"/>
  </joint>
  <!-- J2: d 0, theta offset -90 deg, a 0.38, alpha 0 deg; -92..135 deg, 267 deg/s -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.085 0.0 0.35" rpy="0.0 -1.5707963267948966 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6057029118347832" upper="2.356194490192345" velocity="4.6600291028248595" effort="400.0"/>
  </joint>
  <!-- J3: d 0, theta offset -90 deg, a 0.1, alpha -90 deg; -129..166 deg, 267 deg/s -->
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.38 0.0 0.0" rpy="0.0 0.0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.251474735072685" upper="2.897246558310587" velocity="4.6600291028248595" effort="200.0"/>
  </joint>
  <!-- J4: d 0.425, theta offset 0 deg, a 0, alpha 90 deg; -160..160 deg, 352 deg/s -->
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.1 0.0 0.0" rpy="-1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" velocity="6.14355896702004" effort="40.0"/>
  </joint>
  <!-- J5: d 0, theta offset 180 deg, a 0, alpha 90 deg; -120..120 deg, 450 deg/s -->
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0.0 0.0 0.425" rpy="-1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="7.853981633974483" effort="40.0"/>
  </joint>
  <!-- J6: d 0.085, theta offset 0 deg, a 0, alpha 0 deg; -360..360 deg, 660 deg/s -->
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="11.519173063162574" effort="20.0"/>
  </joint>
  <!-- tool flange T: origin on the flange face, z = flange axis -->
  <link name="flange">
    <inertial>
      <origin xyz="0 0 -0.004" rpy="0 0 0"/>
      <mass value="0.0615648"/>
      <inertia ixx="1.56003e-05" ixy="0" ixz="0" iyy="1.56003e-05" iyz="0" izz="3.05438e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/flange.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="arm"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/flange.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- Tz(d_6) Tx(a_6) Rx(alpha_6): DH frame 6 -->
  <joint name="flange" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
    <origin xyz="0.0 0.0 0.085" rpy="0.0 0.0 0.0"/>
  </joint>
  <!-- EPM magnet + adapter; frame E at the magnet centre, Ez = magnetization -->
  <link name="epm">
    <inertial>
      <origin xyz="0.00725209 0 0" rpy="0 0 0"/>
      <mass value="6.9165"/>
      <inertia ixx="0.0103094" ixy="0" ixz="0" iyy="0.0130295" iyz="0" izz="0.0114793"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/epm.obj" scale="0.001 0.001 0.001"/></geometry>
      <material name="magnet"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><mesh filename="meshes/collision/epm.obj" scale="0.001 0.001 0.001"/></geometry>
    </collision>
  </link>
  <!-- default X_TE: Ez = Tx (perpendicular to the flange axis), centre 0.085 m along Tz -->
  <joint name="epm_mount" type="fixed">
    <parent link="flange"/>
    <child link="epm"/>
    <origin xyz="0.0 0.0 0.085" rpy="0.0 1.5707963267948966 0.0"/>
  </joint>
</robot>
