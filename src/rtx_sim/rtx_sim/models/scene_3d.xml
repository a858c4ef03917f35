<!--
  3D scene (thesis sec. 6.7, Figs. 5.8-5.10, 6.34): two identical UMI RTX side by side, the
  master and the apprentice, 4 m apart along x (each camera of one robot looks away from the
  other: no camera sees the other robot, which tests/test_world.py checks). One camera at about a person's eye position (1.8 m),
  1.2 m from the middle of the master's workspace on the side its arm reaches to, looks down
  obliquely at that workspace (master_oblique); its look-at point and fovy frame the volume
  swept by the master's arm over the 3D teaching range (all of it in view, 8 % margin). The
  placement is a design choice: experiment 6 of eye_arm_nodes (experiments/camera_search.py)
  re-runs a cross-validated search over person's-eye placements at every run and reports
  whether this camera is its pick, with both scores (a verdict that can say no).
  apprentice_oblique has the same placement relative to the apprentice (4 m along x), so that
  one model reads both views: closed-loop follow compares the model's command for the
  master's image with its command for the apprentice's own image, and examples of the
  apprentice's own arm (learn) are examples for the master's images. master_side (below) is
  a second view of the master, beyond the thesis, and apprentice_side the same view of the
  apprentice. (Until issue 19 the apprentice stood 3 m along -y, behind master_side, where
  an apprentice_side would have seen the master.)
-->
<mujoco model="rtx_scene_3d">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast"/>

  <visual>
    <global offwidth="1024" offheight="768"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.15 0.15 0.15" specular="0 0 0"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <model name="umi_rtx" file="umi_rtx/umi_rtx.xml"/>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.95 0.95 0.95" rgb2="0.95 0.95 0.95"
             width="32" height="32"/>
    <material name="floor" rgba="0.86 0.86 0.85 1" specular="0" shininess="0"/>
  </asset>

  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.1" material="floor"/>
    <light name="ceiling" pos="0.5 -1.5 3.2" dir="0 0 -1" directional="true"
           diffuse="0.55 0.55 0.55" specular="0.1 0.1 0.1" castshadow="false"/>

    <frame name="master_base" pos="0 0 0">
      <attach model="umi_rtx" body="base" prefix="master/"/>
    </frame>
    <frame name="apprentice_base" pos="4 0 0">
      <attach model="umi_rtx" body="base" prefix="apprentice/"/>
    </frame>

    <!-- the point each oblique camera looks at: the middle of the arm's workspace -->
    <body name="master_view" pos="0.17 0.02 0.76"/>
    <body name="apprentice_view" pos="4.17 0.02 0.76"/>
    <camera name="master_oblique" pos="1.2 0.62 1.8" mode="targetbody" target="master_view"
            fovy="39"/>
    <camera name="apprentice_oblique" pos="5.2 0.62 1.8" mode="targetbody"
            target="apprentice_view" fovy="39"/>
    <!-- master_side: beyond the thesis (it used one camera). A fixed camera on a tripod,
         0.75 m high (the middle of the arm's height over the z stroke), 2 m from the master's
         column on the side facing the apprentice, looking horizontally along +y at the column:
         z moves the arm up and down in this image, where in master_oblique z and the reach
         towards the camera both move it along the image's vertical. fovy 31 frames the arm's
         whole height over the stroke (about 1.1 m). It has the apprentice behind it and sees
         only the master. A design choice, like master_oblique: experiment 6 re-runs a
         cross-validated search over side and overhead placements and reports whether this
         camera is its pick. -->
    <camera name="master_side" pos="0.15 -2 0.75" xyaxes="1 0 0 0 0 1" fovy="31"/>
    <!-- apprentice_side: master_side's placement relative to the apprentice -->
    <camera name="apprentice_side" pos="4.15 -2 0.75" xyaxes="1 0 0 0 0 1" fovy="31"/>
  </worldbody>
</mujoco>
