<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>deltawing_contract</name>
  <version>0.1.0</version>
  <description>The rig's graph contract, written once: topic names and QoS, stamps, status constants, node parameters, shared limits and geometry, strict settings files, the node entry point and the start gate.</description>
  <maintainer email="maintainers@deltawing-rig.org">deltawing-rig maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>delta_wing_msgs</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
