# A 6-DoF probe (Leica T-Mac class) on the PA10's flange (docs/file-formats.md "Tool file"). Its
# origin is the robot file's reflector_in_flange (smr 0); its axes, nominally the flange's, are
# estimated by the calibration (R_flange_probe).
probe:
  rpy_rad: [0, 0, 0]
