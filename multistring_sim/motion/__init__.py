"""multistring_sim.motion layer."""
