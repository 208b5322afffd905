"""Linear algebra of the shell problems: the direct solve and SolverError, the LDL^T with
its inertia."""
