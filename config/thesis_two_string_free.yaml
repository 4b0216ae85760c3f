# Thesis Sec. II: the V pendulum swinging freely from a fixed support (Figs 47-57).
# alpha 10 deg, drop 1 m (string length l = 1 / cos 10 deg = 1.0154 m), 1 kg, released from 18 deg;
# plastic switches (r = 0): each multiplies the load speed by cos(2 alpha) = 0.9397, and the
# switches accumulate at a finite time (~19.55 s) where the load comes to rest.
name: thesis_two_string_free
geometry: {preset: two_string, alpha_deg: 10.0, drop_m: 1.0}
mass_kg: 1.0
strings: {model: rigid, restitution: 0.0}
initial: {swing_angle_deg: 18.0, swing_rate_deg_s: 0.0}
support: {profile: fixed}
gravity_mps2: 9.81
