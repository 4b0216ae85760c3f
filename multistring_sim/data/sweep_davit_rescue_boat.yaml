# Operability sweep of a davit-launched rescue boat (four slings) on a ~50 m support vessel
# with the davit_vessel RAO table: the vessel's hull by BEM (multistring_sim/data/davit_vessel_rao_capytaine.py;
# 0.1-5 rad/s, so Tp 4 s holds 99.2 % of its energy; rao_table: davit_vessel_synthetic runs it on the synthetic table).
#   multistring-sim sweep davit_rescue_boat --out sweep_out
# The full grid is 8 Hs x 6 Tp x 2 headings x 2 designs = 192 cases of 120 s (6.4 h simulated).
# Measured with the compiled kernel, --workers 2 on a shared 2-core machine: on the synthetic table 337-350
# CPU s in all (~67 simulated s per CPU s), 4.0 min wall at load average 1-3, 8.5 min at load average 4-5; on
# the BEM table (2026-12-24, nice'd, load average 5-9) 4 min 41 s wall, 146 of the 192 cases operable (the
# synthetic table in the same hour: 3 min 29 s, 150 operable).
name: davit_rescue_boat
scenario: davit_rescue_boat.yaml
duration_s: 120.0
sample_dt_s: 0.05
sea:
  hs_m: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
  tp_s: [4.0, 6.0, 8.0, 10.0, 12.0, 14.0]
  heading_deg: [180.0, 120.0]     # head seas, and waves 60 deg off the bow from starboard
  gamma: 3.3
  rao_table: davit_vessel
  lever_arm_m: [-12.0, 7.0, 10.0] # davit head: 12 m aft of the MRP, 7 m to port, 10 m up
  n_frequencies: 128
designs:
  - name: narrow_H3
    set: {geometry.length_front_m: 2.2, geometry.length_side_m: 4.5, geometry.height_m: 3.0}
  - name: wide_H2
    set: {geometry.length_front_m: 3.0, geometry.length_side_m: 6.0, geometry.height_m: 2.0}
seeds: [1]
criteria:
  slack_fraction: 0.1             # DNV slack-sling criterion: keep >= 10 % of static tension
  safe_working_load_n: 9000.0     # per sling
