"""Following an equilibrium path: the arc length, leaving an unstable equilibrium and the
checkpoints of the snap path."""
