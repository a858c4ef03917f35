<?xml version="1.0"?>
<!-- The recorder of a run: the graph's joint states, commands and TINMAN's state (no images)
     into one rosbag2 bag directory (record_file/ with metadata.yaml and record_file_0.mcap,
     as ros2 bag record -o record_file -s mcap writes it). Included by apprentice_2d and
     apprentice_3d when record:=true. The main job records the cameras and the eyes too. -->
<launch>
  <arg name="record_file" description="rosbag2 bag directory to record the run to (written under record_file.part until the recorder stops)"/>
  <arg name="record_topics" default="[/apprentice/joint_states, /master/joint_states, /apprentice/command, /eye_arm/master_command, /eye_arm/own_command, /tinman/state]" description="topics to record"/>
  <arg name="params" default="$(find-pkg-share eye_arm_nodes)/config/scenario_$(var scenario).yaml" description="parameter file (the including file's)"/>
  <arg name="use_sim_time" default="false" description="stamp the recording with the simulated clock (/clock)"/>
  <node pkg="eye_arm_nodes" exec="recorder" name="recorder" output="screen">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="output" value="$(var record_file)" type="str"/>
    <param name="topics" value="$(var record_topics)"/>
  </node>
</launch>
