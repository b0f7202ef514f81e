"""Orbital dynamics: gravity, perturbations, atmosphere, integrators, Kepler elements and frames."""
