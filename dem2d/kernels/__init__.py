"""Numba kernels: pure functions of arrays and scalars (no classes, no MPI)."""
