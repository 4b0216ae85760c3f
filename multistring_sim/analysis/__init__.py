"""multistring_sim.analysis layer."""
