"""multistring_sim.physics layer."""
