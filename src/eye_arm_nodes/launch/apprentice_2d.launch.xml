<?xml version="1.0"?>
<!-- The 2D scenario of the thesis: the apprentice RTX imitates a person's arm seen from
     above. The graph's one definition: `ros2 run eye_arm_nodes bringup` with scenario 2d and
     the main job start these nodes; parameters come from config/scenario_2d.yaml (or the
     `params` file given), the arguments below override some of them.
     Every node but the recorder and arm_state_publisher is written twice: with respawn:=false
     it ends the launch when it exits (on_exit="shutdown"), with respawn:=true it is started
     again. One node cannot say both: the real launch runs a node's on_exit actions on every
     exit, a respawned one's too, so respawn="true" with on_exit="shutdown" would end the
     launch at the first death. -->
<launch>
  <arg name="memory_dir" default="" description="TINMAN's memory directory ('' = none: sleep and wake are refused)"/>
  <arg name="appearance" default="skin" description="the person's arm as the cameras see it: skin | grey | black | arm2"/>
  <arg name="follow_mode" default="open_loop" description="TINMAN's follow mode: open_loop | closed_loop"/>
  <arg name="respawn" default="false" description="start a node again, from a warm spare, when its process dies (all but the recorder)"/>
  <arg name="record" default="false" description="record the run (joint states, commands, TINMAN's state) with the recorder"/>
  <arg name="record_file" default="apprentice_2d.mcap" description="rosbag2 bag directory the recorder writes when record:=true"/>
  <arg name="visualize" default="false" description="also start arm_state_publisher: the arms' URDF on /robot_description and their markers for RViz or Foxglove (optional: its exit does not end the launch)"/>
  <arg name="use_sim_time" default="false" description="run the graph on the simulated clock (/clock from sim_clock), as fast as the graph keeps up, instead of the wall clock"/>
  <arg name="real_time_factor" default="0.0" description="with use_sim_time: the most simulated seconds per wall second (0: as fast as the graph keeps up; 1: real time)"/>
  <let name="scenario" value="2d"/>
  <arg name="params" default="$(find-pkg-share eye_arm_nodes)/config/scenario_2d.yaml" description="parameter file of every node (the main job and bringup pass one with their overrides merged in)"/>
  <arg name="record_topics" default="[/apprentice/joint_states, /master/joint_states, /apprentice/command, /eye_arm/master_command, /eye_arm/own_command, /tinman/state]" description="topics the recorder records when record:=true"/>

  <!-- the simulated clock, when the graph runs on it (it paces itself by these topics) -->
  <group if="$(var use_sim_time)">
    <node pkg="eye_arm_nodes" exec="sim_clock" name="sim_clock" output="screen" on_exit="shutdown"
          unless="$(var respawn)">
      <param from="$(var params)"/>
      <param name="real_time_factor" value="$(var real_time_factor)" type="float"/>
      <param name="stamped_topics" value="[/apprentice/joint_states, /master/joint_states]"/>
      <param name="pace_topics" value="[/apprentice/joint_states, /master/joint_states, /human_overhead/camera_info, /apprentice_overhead/camera_info]"/>
    </node>
    <node pkg="eye_arm_nodes" exec="sim_clock" name="sim_clock" output="screen" respawn="true"
          if="$(var respawn)">
      <param from="$(var params)"/>
      <param name="real_time_factor" value="$(var real_time_factor)" type="float"/>
      <param name="stamped_topics" value="[/apprentice/joint_states, /master/joint_states]"/>
      <param name="pace_topics" value="[/apprentice/joint_states, /master/joint_states, /human_overhead/camera_info, /apprentice_overhead/camera_info]"/>
    </node>
  </group>
  <node pkg="eye_arm_nodes" exec="rtx_driver" name="rtx_driver" namespace="apprentice"
        output="screen" on_exit="shutdown" unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
  </node>
  <node pkg="eye_arm_nodes" exec="rtx_driver" name="rtx_driver" namespace="apprentice"
        output="screen" respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
  </node>
  <node pkg="eye_arm_nodes" exec="master_arm" name="master_arm" namespace="master"
        output="screen" on_exit="shutdown" unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="appearance" value="$(var appearance)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="master_arm" name="master_arm" namespace="master"
        output="screen" respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="appearance" value="$(var appearance)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="camera" name="human_overhead" namespace="human_overhead"
        output="screen" on_exit="shutdown" unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="camera" value="human_overhead"/>
    <param name="appearance" value="$(var appearance)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="camera" name="human_overhead" namespace="human_overhead"
        output="screen" respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="camera" value="human_overhead"/>
    <param name="appearance" value="$(var appearance)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="camera" name="apprentice_overhead"
        namespace="apprentice_overhead" output="screen" on_exit="shutdown"
        unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="camera" value="apprentice_overhead"/>
  </node>
  <node pkg="eye_arm_nodes" exec="camera" name="apprentice_overhead"
        namespace="apprentice_overhead" output="screen" respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="camera" value="apprentice_overhead"/>
  </node>
  <node pkg="eye_arm_nodes" exec="eye_arm_neuron" name="eye_arm_neuron" namespace="eye_arm"
        output="screen" on_exit="shutdown" unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
  </node>
  <node pkg="eye_arm_nodes" exec="eye_arm_neuron" name="eye_arm_neuron" namespace="eye_arm"
        output="screen" respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
  </node>
  <node pkg="eye_arm_nodes" exec="tinman" name="tinman" namespace="tinman" output="screen"
        on_exit="shutdown" unless="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="memory_dir" value="$(var memory_dir)" type="str"/>
    <param name="follow_mode" value="$(var follow_mode)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="tinman" name="tinman" namespace="tinman" output="screen"
        respawn="true" if="$(var respawn)">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="memory_dir" value="$(var memory_dir)" type="str"/>
    <param name="follow_mode" value="$(var follow_mode)" type="str"/>
  </node>
  <node pkg="eye_arm_nodes" exec="arm_state_publisher" name="arm_state_publisher"
        if="$(var visualize)" output="screen">
    <param from="$(var params)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <param name="scene" value="2d" type="str"/>
      <param name="appearance" value="$(var appearance)" type="str"/>
  </node>
  <include file="$(dirname)/recorder.launch.xml" if="$(var record)">
    <arg name="record_file" value="$(var record_file)"/>
    <arg name="record_topics" value="$(var record_topics)"/>
    <arg name="params" value="$(var params)"/>
    <arg name="use_sim_time" value="$(var use_sim_time)"/>
  </include>
</launch>
