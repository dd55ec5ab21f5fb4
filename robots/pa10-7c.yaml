# Mitsubishi PA10-7C, standard DH (T_i = Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)).
# Lengths in m; angles in rad, or in degrees where the key ends in _deg.
# Frames: docs/frames.md. Format: docs/robot-description.md.
name: PA10-7C
# Moved by pa10cal's PA10 driver over CAN (drivers/; docs/can-protocol.md).
driver: pa10-can
convention: standard_dh
notes: >
  Link lengths d1 = 317, d3 = 450, d5 = 480, d7 = 70 mm (PA10-7C). Some sources give
  315 / 450 / 500 / 80 mm: those are the later PA10-7CE; use a copy of this file with those
  values for that arm. Gear reduction ratios are not published per joint; the values below
  (harmonic drives, 1:160 on the shoulder, 1:120 on the elbow, 1:100 on the wrist) are
  assumptions and are used only by the digital twin's motor-side ripple.
  The reflector sits on a bracket at (50, 0, 80) mm in the flange frame (nominal; calibrated).
joints:
  - {name: S1, theta_deg: 0, d: 0.317, a: 0, alpha_deg: -90, lower_deg: -177, upper_deg: 177, gear_ratio: 160}
  - {name: S2, theta_deg: 0, d: 0.0,   a: 0, alpha_deg:  90, lower_deg:  -94, upper_deg:  94, gear_ratio: 160}
  - {name: S3, theta_deg: 0, d: 0.450, a: 0, alpha_deg: -90, lower_deg: -174, upper_deg: 174, gear_ratio: 120}
  - {name: E1, theta_deg: 0, d: 0.0,   a: 0, alpha_deg:  90, lower_deg: -137, upper_deg: 137, gear_ratio: 120}
  - {name: E2, theta_deg: 0, d: 0.480, a: 0, alpha_deg: -90, lower_deg: -255, upper_deg: 255, gear_ratio: 100}
  - {name: W1, theta_deg: 0, d: 0.0,   a: 0, alpha_deg:  90, lower_deg: -165, upper_deg: 165, gear_ratio: 100}
  - {name: W2, theta_deg: 0, d: 0.070, a: 0, alpha_deg:   0, lower_deg: -255, upper_deg: 255, gear_ratio: 100}
# Gravity compliance of the shoulder (S2) and the elbow (E1), the paper's Eq. 3-4:
# dq2 = c1 sin q2 + c2 sin(q2 + q4), dq4 = c3 sin(q2 + q4).
compliance: [2, 4]
# The tracker stands 2 m in front of the robot, facing it: base pose in the tracker frame.
base_in_tracker: {x: 2.0, y: 0.3, z: -0.2, roll_deg: 0, pitch_deg: 0, yaw_deg: 180}
reflector_in_flange: {x: 0.05, y: 0.0, z: 0.08}
# IK reference posture (elbow up, wrist pointing down-forward): the posture family of the paper.
reference_posture_deg: [0, 30, 0, 90, 0, 60, 0]
# The paper's teaching volume (base frame, m): its 5 x 5 x 4 grid, its trial circles and the
# ISO 9283 cube are laid in this box.
workspace: {lo: [0.3, -0.1, 0.45], hi: [0.7, 0.3, 0.75]}
