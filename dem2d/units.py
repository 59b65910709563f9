"""Unit systems (LAMMPS ``units``): the constants a rod simulation needs.

Values are LAMMPS 22Jul2025's (src/update.cpp, checked against its library's
``extract_global``): Boltzmann's constant [energy/temperature], mvv2e (mass
velocity² to energy), ftm2v (force time / mass to velocity), nktv2p
(N k T / volume to pressure), and each style's default timestep and neighbor
skin.
"""

from .errors import DemError

_REAL_V = 48.88821291           # real units: sqrt(kcal/mol / (g/mol)) in Angstrom/fs

UNITS = {
    "lj": dict(boltz=1.0, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=0.005, skin=0.3),
    "real": dict(boltz=0.0019872067, ftm2v=1.0 / _REAL_V / _REAL_V,
                 mvv2e=_REAL_V * _REAL_V, nktv2p=68568.415, dt=1.0, skin=2.0),
    "metal": dict(boltz=8.617343e-5, ftm2v=1.0 / 1.0364269e-4, mvv2e=1.0364269e-4,
                  nktv2p=1.6021765e6, dt=0.001, skin=2.0),
    "si": dict(boltz=1.3806504e-23, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=1.0e-8,
               skin=0.001),
    "cgs": dict(boltz=1.3806504e-16, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=1.0e-8,
                skin=0.1),
    "electron": dict(boltz=3.16681534e-6, ftm2v=0.937582899, mvv2e=1.06657236,
                     nktv2p=2.94210108e13, dt=0.001, skin=2.0),
    "micro": dict(boltz=1.3806504e-8, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=2.0,
                  skin=0.1),
    "nano": dict(boltz=0.013806504, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=0.00045,
                 skin=0.1),
}


def set_units(sim, name):
    if name not in UNITS:
        raise DemError(f"Illegal units command: unknown style {name} "
                       f"(one of {', '.join(UNITS)})")
    sim.units = name
    for key, value in UNITS[name].items():
        setattr(sim, key, value)
    sim.update.dt = UNITS[name]["dt"]
    sim.neighbor.skin = UNITS[name]["skin"]
