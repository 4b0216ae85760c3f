"""multistring_sim.ros layer."""
