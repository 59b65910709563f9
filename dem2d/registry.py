"""Style registry: script keywords -> classes, as LAMMPS's ``PairStyle(line/lj, ...)``.

Kinds: "command", "pair", "fix", "compute", "dump".  Adding a style is one
module with one ``@register`` line plus an import in ``dem2d/styles.py``.
"""

from .errors import DemError

_REGISTRY = {}


def register(kind, name):
    def deco(obj):
        _REGISTRY.setdefault(kind, {})[name] = obj
        return obj
    return deco


def lookup(kind, name):
    table = _REGISTRY.get(kind, {})
    if name not in table:
        label = {"command": "command"}.get(kind, f"{kind} style")
        raise DemError(f"Unknown {label}: {name}")
    return table[name]


def known(kind):
    return sorted(_REGISTRY.get(kind, {}))
