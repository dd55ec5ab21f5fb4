# KUKA KR 6 R900 sixx in the placement convention (each joint: its URDF origin xyz/rpy, then a
# rotation about its axis). Lengths in m; angles in rad, or in degrees where the key ends in _deg.
# Format: docs/robot-description.md.
name: KR6R900sixx
notes: >
  KUKA KR 6 R900 sixx (KR AGILUS), written by `pa10cal describe` from robots/public/kr6r900sixx.urdf
  (ros-industrial/kuka_experimental, base_link to flange; docs/own-arm.md) and completed by hand.
  The joints are KUKA's A1..A6 with the controller's signs and zeros (A1, A4, A6 turn about -z, -x,
  -x of the URDF's frames), so a KRL program's E6AXIS and Turn bits are these joints; the flange
  frame is KUKA's $FLANGE (x out of the flange), the frame TOOL_DATA is given in. Joint limits: the
  URDF's (the datasheet's working range). Gear ratios are not published (100 is a placeholder,
  used only by the digital twin); the URDF has no masses, so no compliance is modelled. The
  reflector sits on a bracket 50 mm out from the flange and 40 mm off axis 6 (nominal;
  calibrated). Tolerances: typical of a serial arm of this size, not a vendor figure;
  unmodelled: 20 um per coordinate (the datasheet's 0.02 mm repeatability).
convention: standard_dh
joints:
  - {name: joint_a1, convention: placement, xyz: [0, 0, 0.40000000000000002], rpy: [0, -0, 0], axis: [0, 0, -1], lower: -2.9670597283903604, upper: 2.9670597283903604, gear_ratio: 100}
  - {name: joint_a2, convention: placement, xyz: [0.025000000000000001, 0, 0], rpy: [0, -0, 0], axis: [0, 1, 0], lower: -3.3161255787892263, upper: 0.78539816339744828, gear_ratio: 100}
  - {name: joint_a3, convention: placement, xyz: [0.45500000000000002, 0, 0], rpy: [0, -0, 0], axis: [0, 1, 0], lower: -2.0943951023931953, upper: 2.7227136331111539, gear_ratio: 100}
  - {name: joint_a4, convention: placement, xyz: [0, 0, 0.035000000000000003], rpy: [0, -0, 0], axis: [-1, 0, 0], lower: -3.2288591161895095, upper: 3.2288591161895095, gear_ratio: 100}
  - {name: joint_a5, convention: placement, xyz: [0.41999999999999998, 0, 0], rpy: [0, -0, 0], axis: [0, 1, 0], lower: -2.0943951023931953, upper: 2.0943951023931953, gear_ratio: 100}
  - {name: joint_a6, convention: placement, xyz: [0.080000000000000002, 0, 0], rpy: [0, -0, 0], axis: [-1, 0, 0], lower: -6.1086523819801535, upper: 6.1086523819801535, gear_ratio: 100}
# The tracker stands 2 m in front of the robot, facing it: base pose in the tracker frame.
base_in_tracker: {x: 2.0, y: 0.3, z: -0.2, roll_deg: 0, pitch_deg: 0, yaw_deg: 180}
reflector_in_flange: {x: 0.05, y: 0.04, z: 0}
# IK reference posture (KUKA's A1..A6): upper arm 30 deg forward of upright, forearm 40 deg below level, flange facing down.
reference_posture_deg: [0, -60, 100, 0, 50, 0]
tolerances: {dh_length: 0.0005, dh_angle: 0.0005, base_length: 0.002, base_angle: 0.005, reflector: 0.001, unmodelled: 0.00002}
