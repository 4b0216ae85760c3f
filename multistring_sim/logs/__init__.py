"""multistring_sim.logs layer."""
