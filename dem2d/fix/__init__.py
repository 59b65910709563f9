"""Fix styles, one module each, registered by LAMMPS keyword."""
