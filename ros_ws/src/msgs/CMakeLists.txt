cmake_minimum_required(VERSION 3.8)
project(delta_wing_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/GustChunk.msg"
  "msg/WingStateChunk.msg"
  "msg/ModeShapes.msg"
  "msg/VibrometerRecord.msg"
  "msg/ScanPointResult.msg"
  "msg/RigStatus.msg"
  "msg/PlantProgress.msg"
  "msg/ChannelChunk.msg"
  "msg/IngestStatus.msg"
  "msg/TwinResidual.msg"
  "msg/FlutterMargin.msg"
  "srv/SetAirspeed.srv"
  "srv/SetGust.srv"
  "srv/SetScan.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
