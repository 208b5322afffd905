"""The shell element in UFL: local frames, materials, the bar-consistent membrane, the linear
energy forms and the nonlinear kinematics."""
