<?xml version="1.0"?>
<!--
  PUMA 562 (a 560-series arm with the Unimation Mark III controller), written for visuomotor
  from published facts; a standard URDF with primitive geometry only.

  Kinematics: standard Denavit-Hartenberg parameters of the PUMA 560 as in Corke's Robotics
  Toolbox (mdl_puma560), with the shoulder height d1 = 0.6718 m added so the base frame sits on
  the floor under the shoulder:
      j   d (m)     a (m)    alpha    limits (deg)
      1   0.6718    0        +90      -160 .. 160
      2   0         0.4318   0         -45 .. 225
      3   0.15005   0.0203   -90      -225 ..  45
      4   0.4318    0        +90      -110 .. 170
      5   0         0        -90      -100 .. 100
      6   0         0        0        -266 .. 266
  (Some sources give d3 = 0.1254 m; we use Corke's 0.15005 m.)
  DH to URDF: link i's frame is DH frame i-1 rotated by theta_i about z; every joint axis is
  0 0 1; joint i+1 sits at xyz="a_i 0 d_i" rpy="alpha_i 0 0" in link i.

  Dynamics: masses, centres of mass and principal inertias of Armstrong, Khatib & Burdick (1986)
  as tabulated in Corke's toolbox (mdl_puma560 for the standard-DH frames, mdl_puma560akb for
  AKB's own modified-DH table), moved from DH frame i into link i's frame
  (COM: Tz(d) Tx(a) Rx(alpha) r; inertia: Rx(alpha) I Rx(alpha)^T). Every link's principal
  inertias are positive and satisfy the triangle inequality (each at most the sum of the other
  two: the second moments sum(m x^2), sum(m y^2), sum(m z^2) of a real body are not negative);
  tests/robot/mod.rs checks it, and MuJoCo refuses a file that breaks it. Where the tables do not
  give such a body (links 1 and 3) the comment at the link says what replaces them and why.
  The published table gives link 1 only its axial inertia (Izz = 0.35 kg m^2) and no mass,
  since gravity does no work on it; a simulator needs a mass, so link 1 carries a nominal 10 kg
  at a point on its own axis, which changes neither any gravity torque nor the axial inertia.
  Joint effort and velocity limits: the commonly cited peak torques (97.6, 186.4, 89.4, 24.2,
  20.1, 21.3 N m) and joint speeds (about 1.9, 1.5, 2.4, 5.3, 5.1, 5.7 rad/s).

  Gripper and lamp (our own, documented in README): the tool flange lies 0.05625 m beyond the
  wrist centre along z6; a gripper body 0.10 m long is fixed to it, a thin stem carries the miniature lamp
  (link `lamp`, a sphere of 10 mm radius) is fixed 0.14 m beyond the flange, i.e. 0.19625 m from
  the wrist centre along z6. With the wrist at zero, z6 continues the forearm's axis, so the
  lamp extends the last arm segment.

  Collision geometry: cylinders, boxes and spheres that follow the real links, slightly generous.
-->
<robot name="puma562">
  <!-- base_link: the pedestal (ours; fixed to the world, so its inertia moves nothing). A
       thin-walled tube of 30 kg with the pedestal's radius r = 0.12 m and height h = 0.56 m:
       Ixx = Iyy = m (r^2 / 2 + h^2 / 12) = 1.0 kg m^2, Izz = m r^2 = 0.432 kg m^2. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <mass value="30.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="0.432"/>
    </inertial>
    <collision name="pedestal">
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <geometry><cylinder radius="0.12" length="0.56"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.7925268" upper="2.7925268" effort="97.6" velocity="1.9"/>
  </joint>

  <!-- link1: the turret. Izz = 0.35 kg m^2 about joint 1 is AKB's; the table has no transverse
       inertias (joint 1's axis is fixed and vertical, so they never enter the dynamics). They
       were 0.001 here, which no body has: Ixx + Iyy >= Izz for any mass distribution. Now those
       of a uniform solid cylinder coaxial with joint 1, of the nominal 10 kg and the turret's
       height h = 0.17 m, whose radius r = sqrt(2 Izz / m) = 0.2646 m gives the published Izz:
       Ixx = Iyy = m (3 r^2 + h^2) / 12 = 10 (3 * 0.07 + 0.0289) / 12 = 0.199 kg m^2. -->
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.6718" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.199" ixy="0" ixz="0" iyy="0.199" iyz="0" izz="0.35"/>
    </inertial>
    <collision name="turret">
      <origin xyz="0 0 0.655" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.17"/></geometry>
    </collision>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.6718" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853982" upper="3.9269908" effort="186.4" velocity="1.5"/>
  </joint>

  <!-- link2: the upper arm; its frame is at the shoulder, z along joint 2's axis, x along the arm. -->
  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
    <collision name="shoulder_hub">
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.12"/></geometry>
    </collision>
    <collision name="upper_arm">
      <origin xyz="0.22 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.50 0.14 0.09"/></geometry>
    </collision>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908" upper="0.7853982" effort="89.4" velocity="2.4"/>
  </joint>

  <!-- link3: the forearm; its frame is at the elbow, the forearm runs along +y.
       Inertias of AKB's own table (Corke's mdl_puma560akb, modified-DH frame 3): 0.066 across
       the forearm, 0.0125 about its axis, 0.066 about joint 3's axis. Corke's standard-DH table
       (mdl_puma560) gives 0.086 for the last, which we had: with the other two that is no body
       (0.066 + 0.0125 < 0.086, i.e. sum(m z^2) = (Ixx + Iyy - Izz) / 2 = -0.00375 kg m^2 along
       joint 3's axis). AKB's values are a body of revolution about the forearm's axis: equal
       transverse inertias, sum(m x^2) = sum(m z^2) = 0.00625 kg m^2 (an rms radius of 36 mm),
       and sum(m y^2) = 0.0598 kg m^2 along it, that of a uniform rod of 4.8 kg and
       sqrt(12 * 0.0598 / 4.8) = 0.39 m, the forearm's length (0.4318 m wrist offset, 0.38 m
       collision cylinder). -->
  <link name="link3">
    <inertial>
      <origin xyz="0 0.070 0.16415" rpy="0 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.0125" iyz="0" izz="0.066"/>
    </inertial>
    <collision name="elbow_hub">
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.08"/></geometry>
    </collision>
    <collision name="forearm">
      <origin xyz="0.0203 0.16 0.15005" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.38"/></geometry>
    </collision>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198622" upper="2.9670597" effort="24.2" velocity="5.3"/>
  </joint>

  <!-- link4: the wrist housing at the end of the forearm (z along the forearm). -->
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0018" iyz="0" izz="0.0013"/>
    </inertial>
    <collision name="wrist_housing">
      <origin xyz="0 0 0.385" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.07"/></geometry>
    </collision>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453293" upper="1.7453293" effort="20.1" velocity="5.1"/>
  </joint>

  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0004"/>
    </inertial>
    <collision name="wrist">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.6425758" upper="4.6425758" effort="21.3" velocity="5.7"/>
  </joint>

  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="0.00004"/>
    </inertial>
    <collision name="flange">
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.05"/></geometry>
    </collision>
  </link>

  <joint name="flange" type="fixed">
    <parent link="link6"/>
    <child link="gripper"/>
    <origin xyz="0 0 0.05625" rpy="0 0 0"/>
  </joint>

  <link name="gripper">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0003"/>
    </inertial>
    <collision name="gripper_body">
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.07 0.05 0.10"/></geometry>
    </collision>
    <collision name="lamp_stem">
      <origin xyz="0 0 0.1125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.005" length="0.025"/></geometry>
    </collision>
  </link>

  <joint name="lamp_mount" type="fixed">
    <parent link="gripper"/>
    <child link="lamp"/>
    <origin xyz="0 0 0.14" rpy="0 0 0"/>
  </joint>

  <link name="lamp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.02"/>
      <inertia ixx="0.000001" ixy="0" ixz="0" iyy="0.000001" iyz="0" izz="0.000001"/>
    </inertial>
    <collision name="lamp_bulb">
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.01"/></geometry>
    </collision>
  </link>
</robot>
