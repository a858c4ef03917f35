<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fuzzy_core</name>
  <version>0.1.0</version>
  <description>
    Fuzzy neural theory of Stoica (1996) as a pure numpy library: the fundamental (Frank)
    t-norms and eleven other t-norm/s-norm pairs, S-T compositions, solvers of fuzzy
    relational equations (alpha, alpha_m, alpha_0, MAX-T, minimal solutions), fundamental
    fuzzy neurons with gradient learning of weights and of synaptic/somatic parameters,
    fuzzy neurons with shared weights, MBMS, COAT, fuzzy Hebbian learning and the classic
    sigmoid neuron. No ROS import.
  </description>
  <maintainer email="apprentice@example.org">Robot apprentice maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-numpy</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
