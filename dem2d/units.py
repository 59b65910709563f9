"""Unit systems (LAMMPS ``units``): only the constants a rod simulation needs."""

from .errors import DemError

# name: (boltz, ftm2v, mvv2e, nktv2p, default dt, default skin)
UNITS = {
    "lj": dict(boltz=1.0, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=0.005, skin=0.3),
    "si": dict(boltz=1.380649e-23, ftm2v=1.0, mvv2e=1.0, nktv2p=1.0, dt=1.0e-8,
               skin=0.001),
}


def set_units(sim, name):
    if name not in UNITS:
        raise DemError(f"Unknown units style {name} (dem2d knows: lj, si)")
    sim.units = name
    for key, value in UNITS[name].items():
        setattr(sim, key, value)
    sim.update.dt = UNITS[name]["dt"]
    sim.neighbor.skin = UNITS[name]["skin"]
