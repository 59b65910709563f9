"""Importing this module registers every command and style with the registry.

Each style and command registers itself (``@register``) in its own module; this
imports every module of the style and command packages, so a new one needs no
entry anywhere else.
"""

import importlib
import pkgutil

PACKAGES = ("commands", "compute", "dump", "fix", "pair", "restart", "update")


def _import_all():
    for name in PACKAGES:
        mod = importlib.import_module(f"{__package__}.{name}")
        for info in pkgutil.iter_modules(getattr(mod, "__path__", [])):
            importlib.import_module(f"{mod.__name__}.{info.name}")


_import_all()
