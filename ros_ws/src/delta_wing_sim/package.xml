<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>delta_wing_sim</name>
  <version>0.1.0</version>
  <description>Aeroelastic reduced-order plant of the cantilevered delta wing (von Karman plate + vortex-lattice ROM), its batch analyses (plain Python) and its ROS 2 node.</description>
  <maintainer email="maintainers@deltawing-rig.org">deltawing-rig maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>delta_wing_msgs</exec_depend>
  <exec_depend>deltawing_contract</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
