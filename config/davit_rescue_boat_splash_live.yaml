# The rescue boat of davit_rescue_boat_splash.yaml hung in the wave zone on a fixed fall, for the live node that is
# its own sea: the same davit (head 10 m above the waterline, 12 m aft of the vessel's MRP and 7 m to port), 35 kg
# hook, four 2.5 m slings, the 1500 kg boat as a box 6.0 x 2.4 x 1.0 m for the water, the JONSWAP sea (Hs 1.5 m,
# Tp 7 s, head seas) through the davit_vessel RAO and the same sea at the boat -- but no winch: a 6.0 m fall puts
# the boat's lifting point 8.5 m below the davit head and its bottom at the still-water level at rest, so the
# crests lift it off its slings (slack, free flight, water_entry, the fall's impact) and the troughs let it fall
# back and snatch them taut (on the shipped BEM davit_vessel table: water_exit at 2.97 s, the first water_entry at
# 4.95 s, slack s1..s4 and free flight at 5.36 s, the fall's impact at 6.42 s).  The step cap 1 ms is the node's 1 / physics_rate_hz, so that the offline run
# and the node integrate with the same settings (lock-stepped on /clock their messages are equal to the bit:
# tests/test_node_live_water.py).
#   simulator --ros-args -p scenario_file:=config/davit_rescue_boat_splash_live.yaml -p input:=scenario
#   multistring-sim simulate config/davit_rescue_boat_splash_live.yaml --duration 40 --out splash_live_bag
name: davit_rescue_boat_splash_live
description: rescue boat hung in the wave zone on a fixed fall in an irregular sea (water at the boat; the live node's)
geometry:
  preset: hook
  fall_anchor_m: [0.0, 0.0, 0.0]
  fall_length_m: 6.0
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
integrator:
  max_step_s: 0.001
gravity_mps2: 9.81
