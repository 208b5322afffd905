"""Verification problems with closed-form or published answers (linear, nonlinear, snap-through)."""
