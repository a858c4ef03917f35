<?xml version="1.0"?>
<!-- The recorder of a run: the graph's joint states, commands and TINMAN's state (no images)
     into one MCAP file. Included by apprentice_2d and apprentice_3d when record:=true. -->
<launch>
  <arg name="record_file" description="MCAP file to record the run to"/>
  <node pkg="eye_arm_nodes" exec="recorder" name="recorder" output="screen">
    <param from="$(find-pkg-share eye_arm_nodes)/config/scenario_$(var scenario).yaml"/>
    <param name="output" value="$(var record_file)" type="str"/>
    <param name="topics" value="[/apprentice/joint_states, /master/joint_states, /apprentice/command, /eye_arm/master_command, /eye_arm/own_command, /tinman/state]"/>
  </node>
</launch>
