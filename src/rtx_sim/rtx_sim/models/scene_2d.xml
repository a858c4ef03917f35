<!--
  2D scene (thesis sec. 5.2.3, Figs. 5.5 and 5.7): the apprentice UMI RTX and a person's right
  arm side by side, each under its own ceiling camera. Both arms share one convention: seen
  from their camera, the shoulder is at the bottom centre of the image, the arm held to the
  side points up the image, the front is image left and the back image right.
  The human camera is 10 % higher (above the arm plane) so that the person's shoulder-wrist
  length (0.54 m) and the robot's (0.507 m) look about the same length in the two images.
-->
<mujoco model="rtx_scene_2d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <visual>
    <global offwidth="1024" offheight="768"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.15 0.15 0.15" specular="0 0 0"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <model name="umi_rtx" file="umi_rtx/umi_rtx.xml"/>
    <model name="human_arm" file="human_arm/human_arm.xml"/>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.95 0.95 0.95" rgb2="0.95 0.95 0.95"
             width="32" height="32"/>
    <material name="floor" rgba="0.86 0.86 0.85 1" specular="0" shininess="0"/>
    <material name="table" rgba="0.93 0.93 0.92 1" specular="0" shininess="0"/>
  </asset>

  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" material="floor"/>
    <light name="ceiling" pos="0.25 1 3.2" dir="0 0 -1" directional="true"
           diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1" castshadow="false"/>

    <!-- apprentice: column on the floor; in 2D its zed stays at 0.85 m (arm plane 1.18 m) -->
    <frame name="apprentice_base" pos="0 0 0">
      <attach model="umi_rtx" body="base" prefix="apprentice/"/>
    </frame>
    <!-- 256 x 192 camera: 1.2 m x 0.9 m of the arm plane seen from 2.0 m above it -->
    <camera name="apprentice_overhead" pos="0.25 0 3.18" xyaxes="0 -1 0 1 0 0" fovy="25.361"/>

    <!-- the person stands at -x of the table, right shoulder 0.10 m above the table top -->
    <body name="human_table" pos="0.25 2 0.73">
      <geom name="human_table_top" type="box" size="0.6 0.75 0.02" material="table"/>
    </body>
    <frame name="human_base" pos="0 2 0.85">
      <attach model="human_arm" body="shoulder" prefix="human/"/>
    </frame>
    <camera name="human_overhead" pos="0.275 2 3.05" xyaxes="0 -1 0 1 0 0" fovy="25.361"/>
  </worldbody>
</mujoco>
