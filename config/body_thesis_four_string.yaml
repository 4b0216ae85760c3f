# Thesis Sec. III.A's four-string ramp (config/thesis_four_string_ramp.yaml) with the load a rigid body
# whose four lifting points are all at its CoG (the centre of a 0.2 m cube of 1 kg): no lever arm, so
# it is the point load -- the same rest point, static tensions m g / (4 cos theta), margin
# (tests/test_statics_body_scenarios.py) and, through `simulate` (NetworkSimulation against the point load's
# Simulation), the same events (T3 = 0 at 8t = g / H, t = 0.613125 s), peaks and final state
# (tests/test_app_simulate_body.py).
name: body_thesis_four_string
geometry:
  preset: four_string
  height_m: 2.0
  length_front_m: 2.0
  length_side_m: 1.0
  lifting_points: [centre, centre, centre, centre]
mass_kg: 1.0
load:
  body:
    shape: box
    length_m: 0.2
    width_m: 0.2
    height_m: 0.2
    lifting_points:
      - {name: centre, position_m: [0.0, 0.0, 0.0]}
strings: {model: rigid, restitution: 0.0}
support: {profile: ramp, rate_mps3: [2.0, -4.0, 0.0]}
gravity_mps2: 9.81
