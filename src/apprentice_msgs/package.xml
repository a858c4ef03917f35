<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>apprentice_msgs</name>
  <version>0.1.0</version>
  <description>
    Interfaces of the robot apprentice: the normalised arm command of the thesis (shoulder,
    elbow, z in [0,1]), the low-resolution eye image, training examples, the TINMAN state, and
    the services to set the behaviour, add and clear examples, train and evaluate models, save
    and load memory, and move home; the training also as an action with feedback and cancel.
  </description>
  <maintainer email="apprentice@example.org">Robot apprentice maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>action_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
