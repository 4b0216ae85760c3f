# Thesis Sec. III.A (Figs 112-113): m = 1 kg, L_front = 2 m, L_side = 1 m, H = 2 m, support
# acceleration X'' = 2t, Z'' = 4t m/s^2 in the thesis's axes (its lateral Z points right), that is
# xdd = 2t, ydd = -4t in the support frame. Eq. (3.9) gives T3 = 0 at 8t = g / H, t = 0.613125 s;
# after it three strings hold the load.
name: thesis_four_string_ramp
geometry: {preset: four_string, height_m: 2.0, length_front_m: 2.0, length_side_m: 1.0}
mass_kg: 1.0
strings: {model: rigid, restitution: 0.0}
support: {profile: ramp, rate_mps3: [2.0, -4.0, 0.0]}
gravity_mps2: 9.81
