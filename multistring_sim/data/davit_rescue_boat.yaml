# A davit-launched rescue boat hanging from its davit head by four slings (thesis Sec. III
# geometry, support frame = davit head, x forward, y left, z up).  Support motion: set by the
# sweep (irregular_sea through the davit_vessel RAO table); here a calm default.
name: davit_rescue_boat
geometry:
  preset: four_string
  height_m: 3.0          # H: davit head sling points to the boat's lifting point
  length_front_m: 2.2    # L_front: lateral spacing of the sling points, m
  length_side_m: 4.5     # L_side: fore-aft spacing of the sling points, m
mass_kg: 1500.0          # boat, crew and gear
strings:
  model: rigid
  restitution: 0.0
support:
  profile: fixed
gravity_mps2: 9.81
