# Example ros2_control controller configuration for a hexapod driven by hexapod_bridge
# (a params file for the controller_manager: `ros2_control_node --ros-args --params-file
# config/ros2_controllers.yaml`, or the robot's own bring-up). Both controllers list the 18
# joints in the bridge's command order (config/hexapod.yaml: legs L1 L2 L3 R1 R2 R3, each
# coxa femur tibia); rename them here and in hexapod.yaml together. Activate ONE of the two
# command controllers at a time (they claim the same position interfaces); the bridge
# publishes to the group controller by default and to the trajectory controller with
# publish_trajectory:=true. Not run by this project's tests (ros2_control is not available
# as wheels); test/test_hexapod_bridge.py checks that these joint lists match hexapod.yaml.

controller_manager:
  ros__parameters:
    update_rate: 200  # Hz: at least the bridge's command rate

    joint_state_broadcaster:
      type: joint_state_broadcaster/JointStateBroadcaster

    joint_group_position_controller:
      type: position_controllers/JointGroupPositionController

    joint_trajectory_controller:
      type: joint_trajectory_controller/JointTrajectoryController

# std_msgs/Float64MultiArray on /joint_group_position_controller/commands: 18 positions
# (rad) in this order, forwarded to the position interfaces as they arrive.
joint_group_position_controller:
  ros__parameters:
    joints:
      - L1_coxa_joint
      - L1_femur_joint
      - L1_tibia_joint
      - L2_coxa_joint
      - L2_femur_joint
      - L2_tibia_joint
      - L3_coxa_joint
      - L3_femur_joint
      - L3_tibia_joint
      - R1_coxa_joint
      - R1_femur_joint
      - R1_tibia_joint
      - R2_coxa_joint
      - R2_femur_joint
      - R2_tibia_joint
      - R3_coxa_joint
      - R3_femur_joint
      - R3_tibia_joint

# trajectory_msgs/JointTrajectory on /joint_trajectory_controller/joint_trajectory: one
# point per message, time_from_start one control period ahead, stamp zero (each message
# replaces the previous trajectory and starts at once), positions only.
joint_trajectory_controller:
  ros__parameters:
    joints:
      - L1_coxa_joint
      - L1_femur_joint
      - L1_tibia_joint
      - L2_coxa_joint
      - L2_femur_joint
      - L2_tibia_joint
      - L3_coxa_joint
      - L3_femur_joint
      - L3_tibia_joint
      - R1_coxa_joint
      - R1_femur_joint
      - R1_tibia_joint
      - R2_coxa_joint
      - R2_femur_joint
      - R2_tibia_joint
      - R3_coxa_joint
      - R3_femur_joint
      - R3_tibia_joint
    command_interfaces:
      - position
    state_interfaces:
      - position
      - velocity
    allow_nonzero_velocity_at_trajectory_end: false  # the bridge sends no end velocity
