<!--
  A person's right arm seen from above: fixed shoulder, upper arm, forearm and hand moving in a
  horizontal plane (three vertical hinges). Proportions and ranges: see README.md.
  Frame: origin at the shoulder joint centre; +x is the arm held to the side (thesis shoulder
  angle 90 deg, sec. 6.1.3), +y is the person's front, +z up; the body is towards -x.
  Appearance 'skin' (this file as it is): a bare arm; the sleeve geoms sit in geom group 5,
  which is not rendered. rtx_sim.World turns the sleeves (class "sleeve") on for the 'grey', 'black' and 'arm2' appearances of thesis Fig. 6.29, and the
  fold geoms (class "fold") break the sleeve's contour as clothing folds do.
-->
<mujoco model="human_arm">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="human">
      <joint axis="0 0 1" damping="1.5" armature="0.02"/>
      <position kp="120" dampratio="1" inheritrange="1" forcerange="-60 60"/>
      <!-- the arm is a visual model: it floats above the table and touches nothing -->
      <geom contype="0" conaffinity="0" group="2" material="skin" density="1050"/>
      <default class="sleeve">
        <geom type="capsule" material="sleeve" density="0" group="5"/>
      </default>
      <default class="fold">
        <geom type="ellipsoid" material="sleeve" density="0" group="5"/>
      </default>
      <default class="shoulder">
        <!-- horizontal flexion 130 deg across the front .. horizontal extension 40 deg -->
        <joint range="-0.6981317 2.2689280"/>
      </default>
      <default class="elbow">
        <!-- flexion 0 (extended) .. 145 deg -->
        <joint range="0 2.5307274" damping="0.8"/>
        <position kp="60" forcerange="-30 30"/>
      </default>
      <default class="wrist">
        <!-- ulnar deviation 35 deg .. radial deviation 20 deg (palm down) -->
        <joint range="-0.6108652 0.3490659" damping="0.1" armature="0.005"/>
        <position kp="6" forcerange="-5 5"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="skin" rgba="0.70 0.52 0.42 1" specular="0.15" shininess="0.2"/>
    <material name="sleeve" rgba="0.5 0.5 0.5 1" specular="0.05" shininess="0.05"/>
  </asset>

  <worldbody>
    <body name="shoulder" childclass="human">
      <geom name="deltoid" type="sphere" size="0.06" pos="-0.01 0 0"/>
      <body name="upper_arm">
        <joint name="shoulder" class="shoulder"/>
        <geom name="upper_arm_proximal" type="capsule" size="0.048" fromto="0 0 0 0.15 0 0"/>
        <geom name="upper_arm_distal" type="capsule" size="0.040" fromto="0.15 0 0 0.29 0 0"/>
        <geom name="upper_sleeve" class="sleeve" size="0.058" fromto="0 0 0 0.29 0 0"/>
        <geom name="upper_fold_1" class="fold" size="0.025 0.066 0.04" pos="0.07 0 0"
              euler="0 0 0.3"/>
        <geom name="upper_fold_2" class="fold" size="0.02 0.064 0.04" pos="0.16 0.004 0"
              euler="0 0 -0.25"/>
        <geom name="upper_fold_3" class="fold" size="0.03 0.060 0.04" pos="0.25 -0.004 0"
              euler="0 0 0.4"/>
        <site name="elbow" pos="0.29 0 0.03" size="0.01" group="4"/>
        <body name="forearm" pos="0.29 0 0">
          <joint name="elbow" class="elbow"/>
          <geom name="forearm_proximal" type="capsule" size="0.038" fromto="0 0 0 0.12 0 0"/>
          <geom name="forearm_distal" type="capsule" size="0.029" fromto="0.12 0 0 0.25 0 0"/>
          <geom name="lower_sleeve" class="sleeve" size="0.047" fromto="0 0 0 0.21 0 0"/>
          <geom name="lower_fold_1" class="fold" size="0.022 0.055 0.035" pos="0.04 0 0"
                euler="0 0 -0.35"/>
          <geom name="lower_fold_2" class="fold" size="0.02 0.052 0.035" pos="0.12 0.003 0"
                euler="0 0 0.3"/>
          <geom name="cuff" class="fold" size="0.018 0.05 0.035" pos="0.205 0 0"/>
          <body name="hand" pos="0.25 0 0">
            <joint name="wrist" class="wrist"/>
            <site name="hand" pos="0.05 0 0.02" size="0.01" group="4"/>
            <geom name="palm" type="box" size="0.05 0.042 0.014" pos="0.05 0 0"/>
            <geom name="fingers" type="box" size="0.04 0.036 0.009" pos="0.135 -0.004 -0.002"/>
            <geom name="thumb" type="capsule" size="0.012" fromto="0.02 0.04 -0.005 0.07 0.065 -0.005"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="shoulder" joint="shoulder" class="human"/>
    <position name="elbow" joint="elbow" class="elbow"/>
    <position name="wrist" joint="wrist" class="wrist"/>
  </actuator>

  <keyframe>
    <!-- home: arm to the side, elbow bent 45 deg; park: forearm across the front -->
    <key name="home" qpos="0 0.7853982 0" ctrl="0 0.7853982 0"/>
    <key name="park" qpos="1.2 1.5 0" ctrl="1.2 1.5 0"/>
  </keyframe>
</mujoco>
