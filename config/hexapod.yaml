# Robot description of a generic 3-DOF hexapod (read by leg_controller.kinematics.description:
# load_description). Not a ROS params file: a plain mapping. Units are in the names.
#
# Frames: body frame x forward, y left, z up, origin at the body centre; in stance the
# ground is z = -stance_height_m. Each leg: coxa yaw at mount_m (mount frame rotated by
# mount_yaw_rad, x' outward), femur and tibia pitch; all angles 0 = leg straight and
# horizontal; positive femur/tibia angles raise the link. Every key is optional (missing
# keys take these defaults). Command order of the 18 joints: legs L1 L2 L3 R1 R2 R3, each
# coxa femur tibia, unless joint_order lists the names in the controller's order.
#
# Proportions: mounts at x = +0.12 / 0 / -0.12 m (the model's segment_origin_mm
# (0, -20, -40) centred and scaled by 6), 0.30 m body, 1.5 kg + 6 x 0.05 kg legs.

stride_scale: 3.0         # robot mm of foot travel per model mm (20 mm stroke -> 60 mm)
stance_height_m: 0.09     # body centre above the ground
step_height_m: 0.03       # peak lift of a full swing
max_lift_ratio: 0.5       # lift at most this fraction of the swing length (short swings)

body:
  length_m: 0.30
  width_m: 0.12
  height_m: 0.04
  mass_kg: 1.5

leg_defaults:             # max_velocity_rad_s 12: about a Dynamixel AX-12A's no-load speed
  coxa_m: 0.05
  femur_m: 0.08
  tibia_m: 0.12
  joints:
    coxa: {min_rad: -0.9, max_rad: 0.9, max_velocity_rad_s: 12.0}
    femur: {min_rad: -1.5, max_rad: 1.5, max_velocity_rad_s: 12.0}
    tibia: {min_rad: -2.8, max_rad: 0.0, max_velocity_rad_s: 12.0}

legs:
  L1:
    mount_m: [0.12, 0.06, 0.0]
    mount_yaw_rad: 1.5707963267948966
    neutral_foot_m: [0.12, 0.16]
    joints:
      coxa: {name: L1_coxa_joint}
      femur: {name: L1_femur_joint}
      tibia: {name: L1_tibia_joint}
  L2:
    mount_m: [0.0, 0.06, 0.0]
    mount_yaw_rad: 1.5707963267948966
    neutral_foot_m: [0.0, 0.16]
    joints:
      coxa: {name: L2_coxa_joint}
      femur: {name: L2_femur_joint}
      tibia: {name: L2_tibia_joint}
  L3:
    mount_m: [-0.12, 0.06, 0.0]
    mount_yaw_rad: 1.5707963267948966
    neutral_foot_m: [-0.12, 0.16]
    joints:
      coxa: {name: L3_coxa_joint}
      femur: {name: L3_femur_joint}
      tibia: {name: L3_tibia_joint}
  R1:
    mount_m: [0.12, -0.06, 0.0]
    mount_yaw_rad: -1.5707963267948966
    neutral_foot_m: [0.12, -0.16]
    joints:
      coxa: {name: R1_coxa_joint}
      femur: {name: R1_femur_joint}
      tibia: {name: R1_tibia_joint}
  R2:
    mount_m: [0.0, -0.06, 0.0]
    mount_yaw_rad: -1.5707963267948966
    neutral_foot_m: [0.0, -0.16]
    joints:
      coxa: {name: R2_coxa_joint}
      femur: {name: R2_femur_joint}
      tibia: {name: R2_tibia_joint}
  R3:
    mount_m: [-0.12, -0.06, 0.0]
    mount_yaw_rad: -1.5707963267948966
    neutral_foot_m: [-0.12, -0.16]
    joints:
      coxa: {name: R3_coxa_joint}
      femur: {name: R3_femur_joint}
      tibia: {name: R3_tibia_joint}

# joint_order: [L1_coxa_joint, ...]   # optional: the 18 names in the controller's order

sim:                       # the MuJoCo simulator only
  timestep_s: 0.001        # physics step
  kp_nm_rad: 30.0          # position servo stiffness
  damping_nm_s_rad: 0.5    # joint damping
  force_limit_nm: 2.5      # actuator torque limit
  foot_friction: 1.0       # sliding friction of the feet
  foot_radius_m: 0.01      # foot sphere
  leg_mass_kg: 0.05        # one leg (coxa + femur + tibia)
