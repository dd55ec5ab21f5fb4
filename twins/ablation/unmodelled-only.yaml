# Ablation of twins/default.yaml (docs/observability.md): the unmodelled smooth field only (geometric
# deviations kept, exact measurements). Lengths m, angles rad, 1 sigma.
robot: ../../robots/pa10-7c.yaml
seed: 1
# geometric deviations
dh_length_sigma_m: 0.012
dh_angle_sigma_rad: 0.012
base_length_sigma_m: 0.04
base_angle_sigma_rad: 0.04
reflector_sigma_m: 0.01
geometric_scale: 1.0
# gear transmission error (Eq. 2): first harmonic amplitude; the second is half of it.
# motor_ripple: at 2 x gear_ratio x q, unmodelled
gear_amplitude_rad: 0.001
motor_ripple_rad: 0.00001
gear_scale: 0
# compliance of joints 2 and 4 (Eq. 3-4)
compliance_rad: [0.004, 0.002, 0.003]   # c1 sin q2 + c2 sin(q2 + q4) on joint 2, c3 sin(q2 + q4) on joint 4
compliance_scale: 0
# smooth configuration-dependent errors that no model of pa10cal names
unmodelled_amplitude_rad: 0.0015
unmodelled_terms: 3
unmodelled_scale: 1.0
# tracker (SMART310 class)
repeatability_ppm: 5
accuracy_ppm: 10
tracker_scale: 0
