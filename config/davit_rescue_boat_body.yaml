# The davit rescue boat of multistring_sim/data/davit_rescue_boat.yaml (1500 kg) as a rigid body hanging
# from the davit head: a fall, a 35 kg hook and four slings to lifting points at the bow and the stern
# (issue 14 item 6).  Support frame = the davit head's sheave, x forward, y to port, z up; the davit head
# is 10 m above the waterline, 12 m aft of the vessel's motion reference point and 7 m to port.
#
# The boat: a box of 6.0 m x 2.4 m x 1.1 m (length, beam, depth: a 6 m rigid-hull rescue boat) whose CoG
# sits 0.15 m aft of amidships and 0.15 m below mid-depth (engine aft, hull low).  Its inertia is given
# (a boat is not a uniform box): radii of gyration 0.35 B in roll and 0.25 L in pitch and yaw, the usual
# naval-architecture estimates -- I_xx = 1500 * 0.84^2 = 1058.4, I_yy = I_zz = 1500 * 1.5^2 = 3375 kg m^2.
# Lifting points on the gunwale (z = +0.55 m from the box's centre) 1.8 m fore and aft of amidships and
# 0.5 m either side of the centreline (the boat's lifting eyes, inboard of the gunwale).
#
# At rest the CoG hangs right below the hook: the boat trims by the stern (the CoG aft of the lifting
# points' centre), atan(0.15 / (0.7 + sqrt(2.5^2 - 1.8^2 - 0.5^2))) = 3.6 deg -- statics.body_rest gives the
# attitude and the four sling tensions (the aft slings carry more).  The sea: a regular 1 m (amplitude 0.5 m) head wave of 8 s through the davit vessel's RAO table.
#   multistring-sim design check config/davit_rescue_boat_body.yaml --envelope 'x=-2:2,y=-1.5:1.5,z=-2:2'
#   multistring-sim simulate config/davit_rescue_boat_body.yaml --duration 20 [--out BAG]   (NetworkSimulation: the
#   boat's rest, its attitude every 0.1 s and its largest tilt; then multistring-sim analyze BAG --out DIR)
name: davit_rescue_boat_body
description: rescue boat as a rigid body on a fall, a hook and four slings to bow and stern lifting points
geometry:
  preset: hook
  fall_anchor_m: [0.0, 0.0, 0.0]
  fall_length_m: 0.5
  hook_mass_kg: 35.0
  slings:
    - {name: bow_stbd, length_m: 2.5, lifting_point: bow_stbd}
    - {name: stern_stbd, length_m: 2.5, lifting_point: stern_stbd}
    - {name: stern_port, length_m: 2.5, lifting_point: stern_port}
    - {name: bow_port, length_m: 2.5, lifting_point: bow_port}
mass_kg: 1500.0
load:
  body:
    shape: box
    length_m: 6.0
    width_m: 2.4
    height_m: 1.1
    cog_m: [-0.15, 0.0, -0.15]
    inertia_kgm2: [[1058.4, 0.0, 0.0], [0.0, 3375.0, 0.0], [0.0, 0.0, 3375.0]]
    lifting_points:
      - {name: bow_stbd, position_m: [1.8, -0.5, 0.55]}
      - {name: stern_stbd, position_m: [-1.8, -0.5, 0.55]}
      - {name: stern_port, position_m: [-1.8, 0.5, 0.55]}
      - {name: bow_port, position_m: [1.8, 0.5, 0.55]}
strings:
  model: rigid
  restitution: 0.0
support:
  profile: regular_wave
  rao_table: davit_vessel
  lever_arm_m: [-12.0, 7.0, 10.0]
  wave: {amplitude_m: 0.5, period_s: 8.0, heading_deg: 180.0}
gravity_mps2: 9.81
