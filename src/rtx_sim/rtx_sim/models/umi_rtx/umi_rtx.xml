<!--
  UMI RTX SCARA arm (zed column, shoulder, elbow, wrist yaw, parallel gripper).
  Dimensions and ranges: see README.md in this folder. SI units, angles in radians.
  Frame: base origin on the floor at the column axis; +x is the direction the arm points at
  shoulder = 0 ("to the side" in the thesis, sec. 6.1.3), +y is "front", +z up.
  The wrist pitch and roll of the real robot are not modelled (fixed, gripper pointing down).
-->
<mujoco model="umi_rtx">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="rtx">
      <joint damping="2" armature="0.02"/>
      <position kp="1500" dampratio="1" inheritrange="1"/>
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" material="rtx_black"
              density="0"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" material="rtx_collision" density="800"/>
      </default>
      <default class="zed">
        <joint type="slide" axis="0 0 1" range="0 0.925" damping="200" armature="2"/>
        <position kp="60000" forcerange="-1500 1500"/>
      </default>
      <default class="shoulder">
        <joint axis="0 0 1" range="-1.5707963 1.5707963" damping="8" armature="0.1"/>
        <position kp="2000" forcerange="-300 300"/>
      </default>
      <default class="elbow">
        <joint axis="0 0 1" range="-3.1415927 2.6354471" damping="4" armature="0.05"/>
        <position kp="900" forcerange="-150 150"/>
      </default>
      <default class="yaw">
        <joint axis="0 0 1" range="-1.9198622 1.9198622" damping="0.5" armature="0.01"/>
        <position kp="60" forcerange="-15 15"/>
      </default>
      <default class="gripper">
        <joint type="slide" axis="0 1 0" range="0 0.09" damping="5" armature="0.05"/>
        <position kp="600" forcerange="-40 40"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="rtx_black" rgba="0.09 0.09 0.10 1" specular="0.3" shininess="0.4"/>
    <material name="rtx_dark" rgba="0.16 0.16 0.17 1" specular="0.4" shininess="0.5"/>
    <material name="rtx_metal" rgba="0.30 0.30 0.32 1" specular="0.6" shininess="0.7"/>
    <material name="rtx_collision" rgba="0.8 0.2 0.2 0.4"/>
  </asset>

  <worldbody>
    <body name="base" childclass="rtx">
      <!-- column housing: 130 x 130 mm, 1.34 m high, on a 300 x 300 mm foot plate -->
      <geom name="foot_visual" class="visual" size="0.15 0.15 0.01" pos="0 0 0.01"
            material="rtx_dark"/>
      <geom name="column_visual" class="visual" size="0.065 0.065 0.67" pos="0 0 0.67"/>
      <geom name="column_collision" class="collision" size="0.065 0.065 0.67" pos="0 0 0.67"/>
      <geom name="foot_collision" class="collision" size="0.15 0.15 0.01" pos="0 0 0.01"/>
      <!-- zed carriage: its origin is the upper-arm mid-plane, 0.33 m above the floor at
           zed = 0 (95 mm above the carriage reference at 0.235 m) -->
      <body name="carriage" pos="0 0 0.33" gravcomp="1">
        <joint name="zed" class="zed"/>
        <geom name="collar_visual" class="visual" size="0.09 0.09 0.04" material="rtx_dark"/>
        <geom name="collar_collision" class="collision" size="0.09 0.09 0.04" density="3000"/>
        <body name="upper_arm" gravcomp="1">
          <joint name="shoulder" class="shoulder"/>
          <geom name="shoulder_hub_visual" class="visual" type="cylinder" size="0.1 0.032"/>
          <geom name="upper_arm_visual" class="visual" size="0.13 0.05 0.03" pos="0.14 0 0"/>
          <geom name="elbow_hub_visual" class="visual" type="cylinder" size="0.055 0.03"
                pos="0.2535 0 0"/>
          <geom name="upper_arm_collision" class="collision" size="0.155 0.055 0.032"
                pos="0.155 0 0"/>
          <site name="elbow" pos="0.2535 0 0.03" size="0.01" group="4"/>
          <!-- forearm hangs 80 mm below the upper arm (elbow offset) -->
          <body name="forearm" pos="0.2535 0 -0.08" gravcomp="1">
            <joint name="elbow" class="elbow"/>
            <geom name="elbow_cap_visual" class="visual" type="cylinder" size="0.05 0.025"
                  material="rtx_dark"/>
            <geom name="forearm_visual" class="visual" size="0.127 0.04 0.025"
                  pos="0.127 0 0"/>
            <geom name="wrist_hub_visual" class="visual" type="cylinder" size="0.045 0.025"
                  pos="0.2535 0 0" material="rtx_dark"/>
            <geom name="forearm_collision" class="collision" size="0.15 0.045 0.025"
                  pos="0.127 0 0"/>
            <body name="hand" pos="0.2535 0 -0.03" gravcomp="1">
              <joint name="yaw" class="yaw"/>
              <site name="hand" pos="0 0 0.055" size="0.01" group="4"/>
              <geom name="wrist_visual" class="visual" size="0.04 0.035 0.045" pos="0 0 -0.045"/>
              <geom name="palm_visual" class="visual" size="0.025 0.07 0.015" pos="0 0.005 -0.105"
                    material="rtx_metal"/>
              <geom name="fixed_jaw_visual" class="visual" size="0.015 0.008 0.035"
                    pos="0 -0.05 -0.155" material="rtx_metal"/>
              <geom name="hand_collision" class="collision" size="0.04 0.07 0.075"
                    pos="0 0.005 -0.075"/>
              <geom name="fixed_jaw_collision" class="collision" size="0.015 0.008 0.035"
                    pos="0 -0.05 -0.155"/>
              <body name="moving_jaw" pos="0 -0.034 -0.155">
                <joint name="gripper" class="gripper"/>
                <geom name="moving_jaw_visual" class="visual" size="0.015 0.008 0.035"
                      material="rtx_metal"/>
                <geom name="moving_jaw_collision" class="collision" size="0.015 0.008 0.035"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- the collar slides on the column, the shoulder hub turns around it, the forearm passes
         under the collar (the base is welded to the world, so the parent-child filter does
         not apply to it) -->
    <exclude body1="base" body2="carriage"/>
    <exclude body1="base" body2="upper_arm"/>
    <exclude body1="carriage" body2="forearm"/>
    <exclude body1="upper_arm" body2="hand"/>
  </contact>

  <actuator>
    <position name="zed" joint="zed" class="zed"/>
    <position name="shoulder" joint="shoulder" class="shoulder"/>
    <position name="elbow" joint="elbow" class="elbow"/>
    <position name="yaw" joint="yaw" class="yaw"/>
    <position name="gripper" joint="gripper" class="gripper"/>
  </actuator>

  <keyframe>
    <!-- home: zed 0.85 m (the 2D working height), arm to the side (thesis shoulder 90 deg), elbow 45 deg
         bent (thesis elbow 135 deg) -->
    <key name="home" qpos="0.85 0 0.7853982 0 0.03" ctrl="0.85 0 0.7853982 0 0.03"/>
    <!-- park: zed 800 mm, shoulder -90 deg, elbow 0 (DESIGN.md facts table) -->
    <key name="park" qpos="0.8 -1.5707963 0 0 0" ctrl="0.8 -1.5707963 0 0 0"/>
  </keyframe>
</mujoco>
