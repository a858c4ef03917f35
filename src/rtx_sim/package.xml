<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rtx_sim</name>
  <version>0.1.0</version>
  <description>
    MuJoCo models of the UMI RTX SCARA arm (apprentice and a second one as master) and of a
    human arm in several appearances, 2D and 3D scenes with overhead and oblique cameras
    rendered offscreen, forward kinematics, the human-imitates-robot model and the
    low-resolution robot eye. A ROS-free Python API.
  </description>
  <maintainer email="apprentice@example.org">Robot apprentice maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <!-- MuJoCo comes from PyPI (mujoco); rosdep key: python3-mujoco-pip -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
