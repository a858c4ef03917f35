<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>eye_arm_nodes</name>
  <version>0.1.0</version>
  <description>
    The robot apprentice node graph: camera, master_arm, rtx_driver, eye_arm_neuron and the
    TINMAN behaviour state machine (learn, watch, follow, repeat, test, sleep) as separate
    rclpy nodes, thin adapters over fuzzy_core and rtx_sim, plus bringup and recording.
  </description>
  <maintainer email="apprentice@example.org">Robot apprentice maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>apprentice_msgs</exec_depend>
  <exec_depend>fuzzy_core</exec_depend>
  <exec_depend>rtx_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
