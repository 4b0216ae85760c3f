# Parameters of the simulator node (ROS 2 params file; `/**` matches the node in any namespace).
#   ros2 run multistring_sim simulator --ros-args --params-file config/simulator_params.yaml
#   ros2 launch multistring_sim simulator.launch.py namespace:=/crane
# Units are in the names. Every key of a scenario YAML is a parameter under its dotted name, with
# the same default and range (one schema: multistring_sim/app/schema.py; `simulator --help` and the
# README list them); support motion comes from the input topics instead of support.*.
# A scenario YAML can give the scenario keys instead: scenario_file: /path/to/scenario.yaml
# (keys set here or with -p win over it).
/**:
  ros__parameters:
    geometry:
      preset: two_string        # two_string | four_string | custom
      alpha_deg: 30.0           # two_string: characteristic angle of the V, (0, 90) deg
      drop_m: 1.0               # two_string: support line to load, m
    mass_kg: 2.0
    strings:
      model: rigid              # rigid | elastic
      restitution: 0.0          # rigid: [0, 1]
    initial:
      swing_angle_deg: 0.0
      swing_rate_deg_s: 0.0
    gravity_mps2: 9.81
    physics_rate_hz: 1000.0     # largest integrator step 1 ms (events located exactly)
    publish_rate_hz: 100.0
    frame_id: support
    input: accel                # accel (support/accel, AccelStamped) | imu (support/imu, Imu)
    margin_warn: 0.1            # WARN below this margin (DNV: keep 10 % of the static tension)
    swl_n: 1000.0               # safe working load of each string, N
    input_timeout_s: 0.5        # WARN and hold the last sample after this long without input
