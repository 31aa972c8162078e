cmake_minimum_required(VERSION 3.8)
project(coordinator_msgs)

# Interface package of leg_controller: the state every leg publishes each tick, with the
# threshold shifts of the coordination mechanisms it applied (LegState), and the ground
# contacts of a hexapod's feet (FootContacts).

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/LegState.msg"
  "msg/FootContacts.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
