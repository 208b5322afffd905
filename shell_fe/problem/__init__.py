"""The FE problems on a mesh: meshes, supports and loads, the linear solve and the nonlinear
shell (residual, tangent, reactions, probes)."""
