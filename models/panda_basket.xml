<!--
  IMA-Catcher testbed: Franka Emika Panda (FER) with a flat basket on a force/torque sensor,
  a 0.1 kg ball, a floor and a fixed camera. Written by the project from /work/shared/PANDA.md
  (no third-party MJCF copied). SI units; world = robot base frame, z up.

  Kinematics: modified DH (Craig) of PANDA.md, written as body offsets in the parent frame
  ("j1 z 0.333; j2 roll -pi/2; j3 y -0.316, roll pi/2; j4 x 0.0825, roll pi/2;
    j5 (-0.0825, 0.384, 0), roll -pi/2; j6 roll pi/2; j7 x 0.088, roll pi/2; flange z 0.107").
  Body frames are the DH link frames; every joint turns about its body z axis.
  Quaternions: roll +pi/2 = (0.70710678118654752, 0.70710678118654752, 0, 0),
               roll -pi/2 = (0.70710678118654752, -0.70710678118654752, 0, 0).

  Inertials: franka_description 2025 (robots/fer/inertials.yaml) as tabulated in PANDA.md,
  COM in the link frame, fullinertia = Ixx Iyy Izz Ixy Ixz Iyz about the COM.

  Joint parameters: ranges from PANDA.md; armature 0.1 kg m^2 (reflected rotor inertia) and
  damping 1 N m s/rad on every joint, the values MuJoCo Menagerie uses for the Panda (PANDA.md).
  In the testbed the damping stands for motor-side viscous friction: it acts before the link-side
  torque sensor (see src/sim/testbed.cpp). The Gaz 2019 friction model is NOT in this file; the
  testbed can add it through TestbedConfig::gaz_friction (off by default).

  Actuators: direct torque motors, ctrlrange +-87 Nm (J1-J4) and +-12 Nm (J5-J7), ctrllimited.

  End effector (the paper's setup, PANDA.md): ATI Mini45 F/T sensor (ATI datasheet: 0.0917 kg,
  diameter 45 mm, height 15.7 mm) on the flange, then a flat 3D-printed basket rotated 45 deg about
  the flange z axis; basket + sensor = 0.47 kg. The sensor's measuring plane is taken at mid-height
  of the sensor: half of the sensor mass (0.04585 kg) is robot-side (body ft_sensor), the other half
  is tool-side and belongs to body "basket" together with the 0.3783 kg basket, so the sensor sees
  0.42415 kg below its measuring plane (an assumption: ATI does not publish the split).
  Basket: 0.16 m square plate, 5 mm thick, with a 1 cm high, 5 mm thick rim (a ball resting on it
  cannot roll off). Site catch_point = centre of the plate's top surface (0.0207 m above the
  flange along the flange z axis).

  Ball: 3D-printed hard plastic, 0.1 kg, diameter 62 mm. Inertia of a solid sphere (2/5 m r^2)
  computed by MuJoCo from the sphere geom: the print's mean density (0.1 kg / 1.25e-4 m^3 =
  801 kg/m^3, below PLA's ~1240 kg/m^3) means an infilled print, between a solid ball and a shell.

  Contacts: contype/conaffinity make the ball collide with everything; the arm, basket and floor
  never collide with each other (ball: 1/1, everything else: 2/1).
  The ball/basket solref and solimp written here are placeholders: the testbed overwrites them at
  load time from BallConfig (restitution, contact stiffness) with a negative ("direct") solref.

  Physics step 0.25 ms (4 substeps per 1 kHz control period): with k = 1e6 N/(m kg) the contact
  oscillation is resolved (sqrt(k) dt = 0.25 <= 1), see DESIGN.md "MuJoCo 2.2.2 notes".
  Measured (ball on the braked basket, e = 0.6 configured, 0.30..0.31 m drops = 2.43 m/s, i.e.
  impacts at every phase within a step): restitution 0.57..0.63, peak contact force 181..197 N.
  For comparison: 0.125 ms step 0.59..0.61 / 180..189 N; 1 ms with k = 2.5e5 0.55..0.67 /
  93..110 N; 1 ms with k = 1e6 0.49..0.84 / 166..285 N (unusable). TestbedConfig::physics_dt_s
  overrides the step.
-->
<mujoco model="panda_basket">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.00025" gravity="0 0 -9.81" integrator="Euler" cone="elliptic"/>
  <size nconmax="100" njmax="500"/>

  <default>
    <joint type="hinge" axis="0 0 1" armature="0.1" damping="1" limited="true"/>
    <geom contype="2" conaffinity="1" condim="3" friction="0.4 0.005 0.0001" rgba="0.9 0.9 0.9 1"/>
    <motor ctrllimited="true"/>
    <default class="basket">
      <geom rgba="0.2 0.4 0.8 1" friction="0.4 0.005 0.0001" solref="-1e6 -321" solimp="0.99 0.99 0.001"/>
    </default>
  </default>

  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 0" rgba="0.5 0.5 0.5 1"/>
    <!-- Fixed camera normal to the world y-z plane, looking along -x (the multi-axis scenario's
         camera, DESIGN.md). At 2.05 m from the catching plane x = 0.45 m, fovy 45 deg and a
         640x480 image see y in [-1.63, 0.63] m and z in [-0.25, 1.45] m: the 1-D drop at y = 0
         and throws starting near y = -1.6 m are both in view. -->
    <camera name="drop_cam" pos="2.5 -0.5 0.6" xyaxes="0 1 0 0 0 1" fovy="45"/>

    <body name="link0" pos="0 0 0">
      <inertial pos="-0.0172 0.0004 0.0745" mass="2.3966" fullinertia="0.0090 0.0115 0.0085 0 0.0020 0"/>
      <geom name="link0_c" type="capsule" fromto="-0.04 0 0.03 -0.02 0 0.14" size="0.07"/>

      <body name="link1" pos="0 0 0.333">
        <inertial pos="0.00033 -0.02204 -0.04762" mass="2.7907"
                  fullinertia="0.01564782655 0.01439883526 0.00500443991 0.00000531236 -0.00003676721 -0.00248480843"/>
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom name="link1_c" type="capsule" fromto="0 0 -0.17 0 0 -0.05" size="0.06"/>

        <body name="link2" quat="0.70710678118654752 -0.70710678118654752 0 0">
          <inertial pos="0.00038 -0.09211 0.01908" mass="2.5420"
                    fullinertia="0.01662427728 0.00462501261 0.01545124526 0.00003086077 0.00000835940 0.00355899830"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom name="link2_c" type="capsule" fromto="0 0 -0.06 0 0 0.06" size="0.06"/>
          <geom name="link2_c2" type="capsule" fromto="0 -0.05 0 0 -0.2 0" size="0.06"/>

          <body name="link3" pos="0 -0.316 0" quat="0.70710678118654752 0.70710678118654752 0 0">
            <inertial pos="0.05152 0.01696 -0.02971" mass="2.2513"
                      fullinertia="0.00631741992 0.00866285493 0.00657804051 0.00097309955 0.00292525834 0.00093469224"/>
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom name="link3_c" type="capsule" fromto="0 0 -0.12 0 0 -0.05" size="0.06"/>
            <geom name="link3_c2" type="capsule" fromto="0.0825 0 -0.06 0.0825 0 0.0" size="0.055"/>

            <body name="link4" pos="0.0825 0 0" quat="0.70710678118654752 0.70710678118654752 0 0">
              <!-- Link 4: the 2025 tensor (0.00784585566 0.00649543136 0.01003079917 -0.00339591957
                   0.00158704074 -0.00181477884) violates the rigid-body triangle inequality
                   (principal moments 0.00368, 0.00796, 0.01274: A + B - C = -0.0011), which MuJoCo
                   rejects. Minimal fix used here: the smallest principal moment is raised by
                   0.00110214 along its own axis (so that A + B = C + 1e-6); mass, COM and the other
                   two principal moments/axes are unchanged. -->
              <inertial pos="-0.05113 0.05825 0.01698" mass="2.2037"
                        fullinertia="0.00826104687 0.00717677625 0.01003640186 -0.00286404702 0.00163527131 -0.00175299401"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom name="link4_c" type="capsule" fromto="0 0 -0.05 0 0 0.05" size="0.055"/>
              <geom name="link4_c2" type="capsule" fromto="-0.0825 0.05 0 -0.0825 0.17 0" size="0.055"/>

              <body name="link5" pos="-0.0825 0.384 0" quat="0.70710678118654752 -0.70710678118654752 0 0">
                <inertial pos="-0.00005 0.03730 -0.09280" mass="2.2855"
                          fullinertia="0.02297014781 0.02095060919 0.00430606551 -0.00000949345 -0.00002063156 0.00382345782"/>
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom name="link5_c" type="capsule" fromto="0 0 -0.22 0 0 -0.12" size="0.05"/>
                <geom name="link5_c2" type="capsule" fromto="0 0.08 -0.12 0 0.08 -0.02" size="0.035"/>

                <body name="link6" quat="0.70710678118654752 0.70710678118654752 0 0">
                  <inertial pos="0.06572 -0.00371 0.00153" mass="1.353"
                            fullinertia="0.00087964522 0.00277796968 0.00286701969 -0.00021487814 -0.00011911662 0.00001274322"/>
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom name="link6_c" type="capsule" fromto="0 0 -0.03 0 0 0.01" size="0.05"/>
                  <geom name="link6_c2" type="capsule" fromto="0.03 0 0 0.088 0 0" size="0.04"/>

                  <body name="link7" pos="0.088 0 0" quat="0.70710678118654752 0.70710678118654752 0 0">
                    <inertial pos="0.00089 -0.00044 0.05491" mass="0.35973"
                              fullinertia="0.00019541063 0.00019210361 0.00017936256 0.00000165231 0.00000148826 -0.00000131132"/>
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <geom name="link7_c" type="capsule" fromto="0 0 0.01 0 0 0.06" size="0.04"/>
                    <site name="flange" pos="0 0 0.107" size="0.005"/>

                    <!-- Robot-side half of the ATI Mini45 (0.0917 kg / 2). -->
                    <body name="ft_sensor" pos="0 0 0.107">
                      <geom name="ft_sensor_top" type="cylinder" fromto="0 0 0 0 0 0.00785" size="0.0225"
                            mass="0.04585" rgba="0.3 0.3 0.3 1"/>

                      <!-- Tool side: measuring plane at mid-height of the sensor; basket rotated
                           45 deg about the flange z axis: quat (cos(pi/8), 0, 0, sin(pi/8)). -->
                      <body name="basket" pos="0 0 0.00785" quat="0.92387953251128674 0 0 0.38268343236508977">
                        <site name="ft_site" pos="0 0 0" size="0.005"/>
                        <geom name="ft_sensor_bottom" type="cylinder" fromto="0 0 0 0 0 0.00785" size="0.0225"
                              mass="0.04585" rgba="0.3 0.3 0.3 1"/>
                        <geom name="basket_plate" class="basket" type="box" pos="0 0 0.01035" size="0.08 0.08 0.0025" mass="0.3083"/>
                        <geom name="basket_rim_px" class="basket" type="box" pos="0.0775 0 0.01785" size="0.0025 0.08 0.005" mass="0.0175"/>
                        <geom name="basket_rim_nx" class="basket" type="box" pos="-0.0775 0 0.01785" size="0.0025 0.08 0.005" mass="0.0175"/>
                        <geom name="basket_rim_py" class="basket" type="box" pos="0 0.0775 0.01785" size="0.075 0.0025 0.005" mass="0.0175"/>
                        <geom name="basket_rim_ny" class="basket" type="box" pos="0 -0.0775 0.01785" size="0.075 0.0025 0.005" mass="0.0175"/>
                        <site name="catch_point" pos="0 0 0.01285" size="0.004"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- The ball: a free body, held at its release state by the testbed until release. -->
    <body name="ball" pos="0.45 0 0.67">
      <freejoint name="ball_free"/>
      <geom name="ball" type="sphere" size="0.031" mass="0.1" contype="1" conaffinity="1"
            friction="0.4 0.005 0.0001" solref="-1e6 -321" solimp="0.99 0.99 0.001" rgba="1 0.5 0 1"/>
    </body>
  </worldbody>

  <sensor>
    <!-- Force/torque the robot side exerts on the tool side (basket subtree), in the ft_site
         frame, torque about ft_site. -->
    <force name="ft_force" site="ft_site"/>
    <torque name="ft_torque" site="ft_site"/>
  </sensor>

  <actuator>
    <motor name="motor1" joint="joint1" ctrlrange="-87 87"/>
    <motor name="motor2" joint="joint2" ctrlrange="-87 87"/>
    <motor name="motor3" joint="joint3" ctrlrange="-87 87"/>
    <motor name="motor4" joint="joint4" ctrlrange="-87 87"/>
    <motor name="motor5" joint="joint5" ctrlrange="-12 12"/>
    <motor name="motor6" joint="joint6" ctrlrange="-12 12"/>
    <motor name="motor7" joint="joint7" ctrlrange="-12 12"/>
  </actuator>
</mujoco>
