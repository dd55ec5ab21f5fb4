# Three 1.5" reflectors on a bracket on the PA10's flange (docs/file-formats.md "Tool file").
# Flange frame, mm, nominal (the calibration estimates every nest). smr 0 is the robot file's
# reflector_in_flange (50, 0, 80) mm; the other two complete an equilateral triangle of 50 mm
# radius around the flange axis, 86.6 mm apart, far beyond the tracker's capture radius.
reflectors:
  - smr: 1
    offset_mm: [-25, 43.301, 80]
  - smr: 2
    offset_mm: [-25, -43.301, 80]
