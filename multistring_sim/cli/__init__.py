"""multistring_sim.cli layer."""
