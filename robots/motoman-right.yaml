# Yaskawa Motoman dual-arm robot, right arm with the external turntable as joint 1, as in
# ../shared/data/motoman-right-leica/README.md (from ctu-vras/multirobot-calibration,
# loadMotomanLeica.m, rightArm). Standard DH: T_i = Rz(q_i + theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
name: Motoman-right-leica
convention: standard_dh
notes: >
  Joint limits are not in the source; those below are the manufacturer's typical ranges for
  this class of arm and are wide enough for the data set. Gear ratios are unknown (set to 100;
  used only by the digital twin). The tracker frame is unknown: base_in_tracker is a placeholder;
  calibration starts from a rigid registration of the nominal model onto the measurements.
  The turntable (joint 1) is held still through the campaign: locked (its column q1_rad is read
  and checked to stay within 1 mrad of 0). The arm is the six joints S L U R B T. L and U
  (joints 3 and 4) carry the arm against gravity (compliance) and are anti-parallel; link 3
  stays in standard DH here: the Hayati form (`convention: hayati` on L) lowers the 5-fold CV of
  the geometric model on the right arm from 2.21 to 2.10 mm but leaves the shipped residual
  model where it is (0.80 mm), docs/robot-description.md has the numbers.
  The reflector is the source's last DH row (a = 0.045, d = 0.245, offset -0.38 rad) in frame 7.
joints:
  - {name: turntable, locked: true, theta: -1.5707963267948966, d: -0.263, a: 0.0, alpha_deg: 15, lower_deg: -170, upper_deg: 170, gear_ratio: 100}
  - {name: S, theta: 0.0, d: 1.4159, a: 0.150, alpha: -1.5707963267948966, lower_deg: -180, upper_deg: 180, gear_ratio: 100}
  - {name: L, theta: -1.5707963267948966, d: 0.0, a: 0.614, alpha: 3.141592653589793, lower_deg: -110, upper_deg: 130, gear_ratio: 100}
  - {name: U, theta: 0.0, d: 0.0, a: 0.200, alpha: -1.5707963267948966, lower_deg: -170, upper_deg: 170, gear_ratio: 100}
  - {name: R, theta: 0.0, d: -0.640, a: 0.0, alpha: 1.5707963267948966, lower_deg: -180, upper_deg: 180, gear_ratio: 100}
  - {name: B, theta: -1.5707963267948966, d: 0.0, a: 0.030, alpha: 1.5707963267948966, lower_deg: -110, upper_deg: 170, gear_ratio: 100}
  - {name: T, theta: 0.0, d: 0.200, a: 0.0, alpha: 0.0, lower_deg: -180, upper_deg: 180, gear_ratio: 100}
compliance: [3, 4]
base_in_tracker: {x: 0, y: 0, z: 0, roll: 0, pitch: 0, yaw: 0}
reflector_in_flange: {x: 0.04181, y: -0.01669, z: 0.245}
reference_posture: [0.0, 0.0, 0.3, 0.0, 0.0, 0.8, 0.0]
# Manufacturing tolerances (1 sigma), the prior of a geometric calibration (docs/robot-description.md):
# typical of a serial arm of this size (joint lengths 0.5 mm, joint angles 0.5 mrad; the base pose
# after the rigid registration 2 mm / 5 mrad; the reflector's adapter 1 mm). `unmodelled` is what a
# geometric model cannot explain on this arm, per coordinate: the 5-fold cross-validated RMS of the
# geometric fit on the shared poses (non-geometric errors dominate here). It is a smooth field, not
# independent per pose: the correlogram of the geometric fit's residuals on the shared poses
# (`pa10cal calibrate` prints it, fit.unmodelled_field) gives a correlation length of 377 mm with
# 31 % of the variance independent per pose (unmodelled_nugget); point selection uses it.
tolerances: {dh_length: 0.0005, dh_angle: 0.0005, base_length: 0.002, base_angle: 0.005, reflector: 0.001, unmodelled: 0.0015,
             unmodelled_length: 0.38, unmodelled_nugget: 0.3}
