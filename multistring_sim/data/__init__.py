"""Data shipped with multistring_sim: example RAO tables (see multistring_sim.motion.rao)."""
