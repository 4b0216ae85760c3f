# Thesis Sec. II.D.3 (Figs 95-99): the support is driven forward and upward by a variable
# acceleration, then stopped violently; the load is thrown into free flight (both strings slack),
# flies an exact parabola once the support is at rest, and is caught again by a string (impact).
name: thesis_two_string_jump
geometry: {preset: two_string, alpha_deg: 10.0, drop_m: 1.0}
mass_kg: 1.0
strings: {model: rigid, restitution: 0.0}
support:
  profile: sudden_stop
  cruise_velocity_mps: [1.0, 0.0, 1.0]
  build_s: 3.0
  coast_s: 0.5
  stop_duration_s: 0.05
gravity_mps2: 9.81
