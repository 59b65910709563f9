"""Thermo line layouts (LAMMPS's ``thermo_style one|multi|yaml`` and ``thermo_modify line``).

A thermo line is a list of (keyword, value, is_int) cells; each layout turns
it into LAMMPS's text: ``one`` a row of columns, ``multi`` a step banner and
three ``Name = value`` cells per line, ``yaml`` one YAML list per step
between a ``keywords:`` header and a ``...`` footer.
"""

from .errors import DemError

LAYOUTS = ("one", "multi", "yaml")

# LAMMPS's default cell formats per layout: (float, int)
DEFAULTS = {"one": ("% -14.8g", "%10d "), "multi": ("%14.4f", "%14d"),
            "yaml": ("%.15g", "%d")}

MULTI_BANNER = "------------ Step {:14} ----- CPU = {:12.7g} (sec) -------------"


def cell_formats(layout, isint, user_float, user_int, user_line):
    """Per-cell printf formats: a float/int user format beats ``format line``
    words, which beat the layout's default, as in LAMMPS's Thermo::init."""
    words = user_line.split() if user_line else []
    out = []
    for i, is_int in enumerate(isint):
        user = user_int if is_int else user_float
        if not user and i < len(words):
            user = words[i]
        out.append(user or DEFAULTS[layout][1 if is_int else 0])
    return out


def _cell(fmt, value, is_int):
    try:
        return fmt % (int(value) if is_int else value)
    except (TypeError, ValueError):
        raise DemError(f"Invalid thermo_modify format {fmt}")


def header(layout, names, isint):
    """The header printed before a run's first thermo line (None for multi)."""
    if layout == "multi":
        return None
    if layout == "yaml":
        return "---\nkeywords: [" + "".join(f"'{n}', " for n in names) + "]\ndata:"
    return " ".join(f"{n:^11}" if i else f"{n:^14}" for n, i in zip(names, isint))


def line(layout, names, values, isint, formats, step, cpu):
    cells = [_cell(f, v, i) for f, v, i in zip(formats, values, isint)]
    if layout == "yaml":
        return "  - [" + "".join(c + ", " for c in cells) + "]"
    if layout == "multi":
        text = MULTI_BANNER.format(step, cpu)
        for k, (name, cell) in enumerate(zip(names, cells)):
            text += ("\n" if k % 3 == 0 else "") + f"{name:<8} = {cell} "
        return text[:-1]
    return " ".join(cells)


def footer(layout):
    return "..." if layout == "yaml" else None
