# Thesis Sec. II.D (Figs 74-79): alpha = 45 deg, r = 0. The first switch takes all the load's
# kinetic energy: both strings take an impulse and the load stops dead at its rest point.
name: thesis_two_string_rest
geometry: {preset: two_string, alpha_deg: 45.0, drop_m: 1.0}
mass_kg: 1.0
strings: {model: rigid, restitution: 0.0}
initial: {swing_angle_deg: 18.0, swing_rate_deg_s: 0.0}
support: {profile: fixed}
gravity_mps2: 9.81
