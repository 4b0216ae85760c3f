# The davit rescue boat of davit_rescue_boat_lowering.yaml lowered through the splash zone in an irregular sea:
# the same davit (head 10 m above the waterline, 12 m aft of the vessel's MRP and 7 m to port), winch, fall,
# 35 kg hook and four 2.5 m slings, the vessel moved by the JONSWAP sea (Hs 1.5 m, Tp 7 s, head seas) through
# the davit_vessel RAO table -- and the same sea at the boat (motion/water.py: the realisation that moves the
# vessel is the water the boat meets, in one seakeeping frame).
#
# The boat for the water (load_shape): a box 6.0 m x 2.4 m x 1.0 m (hull length, beam, depth), its bottom
# 1.5 m below the lifting point where the slings meet (the load node), default coefficients (physics/hydro.py:
# A33(inf) from DNV-RP-H103 Table A-2 and 4.6.3, ~2.98e4 kg, growing with the submerged volume; C_D 1.05).
# A crude hull: a real boat's V-bottom slams less and its added mass is smaller -- give added_mass_kg,
# cd_vertical or an added_mass_table from model tests or BEM for a real check.  1500 kg floats at a draft of
# 1500 / (1025 x 14.4) = 0.10 m.
#
# Profile: from t = 2 s pay out at 0.5 m/s (0.25 m/s^2), brake at 13.7 s (0.5 m/s^2): 5.6 m paid out in all,
# the boat's lifting point 8.6 m below the davit head -- the boat afloat at its draft in still water.  The
# bottom meets the still-water level at ~13 s; in the waves it enters, leaves and re-enters (events
# water_entry / water_exit), the slings go slack when the boat is lifted by a crest and snatch taut in the
# trough (rigid strings: plastic impacts on the boat's mass and added mass).
#   multistring-sim simulate config/davit_rescue_boat_splash.yaml --duration 40 --out splash_bag
#   multistring-sim analyze splash_bag --out splash_report
name: davit_rescue_boat_splash
description: rescue boat lowered through the splash zone on the davit winch in an irregular sea (water at the boat)
geometry:
  preset: hook
  fall_anchor_m: [0.0, 0.0, 0.0]
  fall_winch: davit
  hook_mass_kg: 35.0
  slings:
    - {name: s1, length_m: 2.5}
    - {name: s2, length_m: 2.5}
    - {name: s3, length_m: 2.5}
    - {name: s4, length_m: 2.5}
mass_kg: 1500.0
strings:
  model: rigid
  restitution: 0.0
winches:
  - name: davit
    initial_paid_out_m: 0.5
    speed_limit_mps: 0.5
    accel_limit_mps2: 0.25
    brake_decel_mps2: 0.5
    min_paid_out_m: 0.3
    max_paid_out_m: 8.0
    commands:
      - {t_s: 2.0, speed_mps: 0.5}
      - {t_s: 13.7, brake: true}
support:
  profile: irregular_sea
  hs_m: 1.5
  tp_s: 7.0
  heading_deg: 180.0
  seed: 0
  n_frequencies: 128
  rao_table: davit_vessel
  lever_arm_m: [-12.0, 7.0, 10.0]
water:
  mrp_above_swl_m: 0.0
  stretching: wheeler
load_shape:
  kind: box
  length_m: 6.0
  width_m: 2.4
  height_m: 1.0
  bottom_below_ref_m: 1.5
gravity_mps2: 9.81
