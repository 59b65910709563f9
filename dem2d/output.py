"""Thermo output and the dump schedule (LAMMPS's Output + Thermo)."""

from .args import integer, yes_no
from .errors import DemError

HEADER = {"step": "Step", "elapsed": "Elapsed", "time": "Time", "dt": "Dt",
          "temp": "Temp", "ke": "KinEng", "pe": "PotEng", "etotal": "TotEng",
          "press": "Press", "atoms": "Atoms", "cpu": "CPU", "tpcpu": "T/CPU",
          "spcpu": "S/CPU", "cpuremain": "CPULeft", "part": "Part", "epair": "E_pair", "emol": "E_mol", "evdwl": "E_vdwl",
          "vol": "Volume", "lx": "Lx", "ly": "Ly", "erotate": "E_rot",
          "xy": "Xy", "xlo": "Xlo", "xhi": "Xhi", "ylo": "Ylo", "yhi": "Yhi",
          "pxx": "Pxx", "pyy": "Pyy", "pxy": "Pxy"}
INTEGER = ("step", "elapsed", "atoms", "part")
EXTENSIVE = ("ke", "pe", "etotal", "epair", "emol", "evdwl", "erotate")
STYLES = {"one": ["step", "temp", "epair", "emol", "etotal", "press"]}


class Thermo:
    def __init__(self, sim):
        self.sim = sim
        self.every = 0
        self.keywords = list(STYLES["one"])
        self.reset_modify()

    def reset_modify(self):
        """thermo_modify defaults; a new thermo_style resets them, as in LAMMPS."""
        self.normuser = None
        self.flush = False
        self.lost = "error"
        self.format_float = None
        self.format_int = None
        self.format_line = None
        self.temp_id = "thermo_temp"
        self.press_id = "thermo_press"
        self.link_press()

    def link_press(self):
        """thermo_press takes its kinetic part from thermo's temperature compute."""
        comps = getattr(getattr(self.sim, "modify", None), "computes", {})
        if "thermo_press" in comps:
            comps["thermo_press"].temp_id = self.temp_id

    # ---- commands --------------------------------------------------------
    def set_style(self, args):
        if not args:
            raise DemError("Illegal thermo_style command")
        if args[0] == "one" or args[0] == "multi":
            if len(args) != 1:
                raise DemError(f"Illegal thermo_style {args[0]} command")
            self.keywords = list(STYLES["one"])
        elif args[0] == "custom":
            if len(args) < 2:
                raise DemError("Illegal thermo_style custom command: no keywords")
            for word in args[1:]:
                if word not in HEADER and word[:2] not in ("c_", "f_", "v_"):
                    raise DemError(f"Unknown thermo keyword: {word}")
            self.keywords = list(args[1:])
        else:
            raise DemError(f"Illegal thermo_style {args[0]}")
        self.reset_modify()

    def modify(self, args):
        i = 0
        while i < len(args):
            key = args[i]
            val = args[i + 1] if i + 1 < len(args) else None
            if val is None:
                raise DemError(f"Illegal thermo_modify {key}: missing value")
            if key == "norm":
                self.normuser = yes_no(val, "norm", "thermo_modify")
            elif key == "flush":
                self.flush = yes_no(val, "flush", "thermo_modify")
            elif key == "lost":
                if val not in ("error", "warn", "ignore"):
                    raise DemError("Illegal thermo_modify lost value")
                self.lost = val
            elif key == "format":
                if val in ("float", "int", "line"):
                    if i + 2 >= len(args):
                        raise DemError("Illegal thermo_modify format command")
                    setattr(self, "format_" + val, args[i + 2])
                    i += 1
                elif val == "none":
                    self.format_float = self.format_int = self.format_line = None
                else:
                    raise DemError("thermo_modify format N is not supported; "
                                   "use float, int or line")
            elif key in ("temp", "press"):
                comp = self.sim.modify.computes.get(val)
                if comp is None:
                    raise DemError(f"Could not find thermo_modify {key} ID {val}")
                if key == "temp":
                    if not comp.tempflag:
                        raise DemError(f"Thermo_modify temperature ID {val} does not "
                                       "compute temperature")
                    self.temp_id = val
                    self.link_press()
                else:
                    if not comp.pressflag:
                        raise DemError(f"Thermo_modify pressure ID {val} does not "
                                       "compute pressure")
                    self.press_id = val
            elif key in ("lost/bond", "line", "warn"):
                pass
            else:
                raise DemError(f"Illegal thermo_modify keyword {key}")
            i += 2

    # ---- values -------------------------------------------------------------
    @property
    def normflag(self):
        if self.normuser is not None:
            return self.normuser
        return self.sim.units == "lj"

    def keyword_value(self, word):
        """Current value of a thermo keyword (also used by variables)."""
        sim = self.sim
        update = sim.update
        natoms = max(sim.atom.natoms, 1)
        norm = self.normflag
        modify = sim.modify
        if word == "step":
            return float(update.ntimestep)
        if word == "elapsed":
            return float(update.ntimestep - update.firststep)
        if word == "time":
            return update.atime + (update.ntimestep - update.atimestep) * update.dt
        if word == "dt":
            return update.dt
        if word == "atoms":
            return float(sim.atom.natoms)
        if word == "vol":
            return sim.domain.volume
        if word in ("lx", "ly"):
            return float(sim.domain.prd[0 if word == "lx" else 1])
        if word == "xy":
            return float(sim.domain.xy)
        if word in ("xlo", "xhi", "ylo", "yhi"):
            d = 0 if word[0] == "x" else 1
            return float((sim.domain.boxlo if word[1:] == "lo" else sim.domain.boxhi)[d])
        if word in ("pxx", "pyy", "pxy"):
            k = {"pxx": 0, "pyy": 1, "pxy": 3}[word]
            return float(modify.get_compute(self.press_id).vector()[k])
        if word in ("cpu", "tpcpu", "spcpu"):
            return update.cpu_value(word)
        if word == "cpuremain":
            done = update.ntimestep - update.firststep
            left = update.laststep - update.ntimestep
            return update.cpu_value("cpu") * left / done if done > 0 else 0.0
        if word == "part":
            return 0.0          # one partition: dem2d has no -partition
        if word == "temp":
            return modify.get_compute(self.temp_id).scalar()
        if word == "press":
            return modify.get_compute(self.press_id).scalar()
        if word in ("ke", "pe", "etotal", "epair", "evdwl", "emol", "erotate"):
            temp = modify.get_compute(self.temp_id)
            value = 0.0
            if word in ("ke", "etotal"):
                t = temp.scalar()
                value += 0.5 * temp.dof * sim.boltz * t
            if word in ("pe", "etotal", "epair", "evdwl"):
                value += modify.get_compute("thermo_pe").scalar()
            if word == "erotate":
                value = modify.get_compute("thermo_erotate").scalar()
            return value / natoms if norm else value
        raise DemError(f"Unknown thermo keyword in variable formula: {word}")

    def reference_value(self, word):
        """c_ID, c_ID[i], f_ID, f_ID[i], v_name, normalised like LAMMPS."""
        sim = self.sim
        kind, rest = word[:2], word[2:]
        name, idx = rest, None
        if rest.endswith("]") and "[" in rest:
            name, inner = rest[:-1].split("[", 1)
            try:
                idx = int(inner)
            except ValueError:
                raise DemError(f"Invalid thermo keyword {word}")
        if kind == "v_":
            return sim.variable.compute_equal(name)
        obj = sim.modify.get_compute(name) if kind == "c_" else sim.modify.get_fix(name)
        value = obj.scalar() if idx is None else obj.vector()[idx - 1]
        ext = obj.extensive
        if idx is not None and obj.extvector is not None:
            ext = obj.extvector
        if ext and self.normflag:
            value /= max(sim.atom.natoms, 1)
        return float(value)

    # ---- printing -------------------------------------------------------------
    def header(self):
        """Column names centred over LAMMPS's column widths (11 int, 14 float)."""
        cols = [f"{HEADER.get(w, w):^11}" if w in INTEGER else f"{HEADER.get(w, w):^14}"
                for w in self.keywords]
        self.sim.message(" ".join(cols))

    def compute(self):
        sim = self.sim
        self.check_lost()
        parts = []
        for k, w in enumerate(self.keywords):
            value = self.keyword_value(w) if w in HEADER else self.reference_value(w)
            if w in INTEGER:
                text = _fmt(self.format_int, int(value), "{:10d} ")
                parts.append(text if k == 0 else " " + text)
            else:
                parts.append(" " + _fmt(self.format_float, value, None))
        sim.message("".join(parts))
        if self.flush:
            sim.flush()

    def check_lost(self):
        sim = self.sim
        before = sim.atom.natoms
        now = sim.atom.count_global()
        if now == before or self.lost == "ignore":
            return
        if self.lost == "error":
            hints = [f.lost_atoms_hint() for f in sim.modify.fixes.values()]
            hint = next((h for h in hints if h), "")
            raise DemError(f"Lost atoms: original {before} current {now}{hint}")
        sim.warning(f"Lost atoms: original {before} current {now}")


def _fmt(user, value, default):
    """LAMMPS's thermo cells: ints right-aligned in 10, floats '% .8g' in 14."""
    if user:
        try:
            return user % value
        except (TypeError, ValueError):
            raise DemError(f"Invalid thermo_modify format {user}")
    if default is None:
        return f"{'% .8g' % value:<14}"
    return default.format(value)


class Output:
    def __init__(self, sim):
        self.sim = sim
        self.thermo = Thermo(sim)
        self.dumps = {}
        self.restart = None        # `restart N FILE...` schedule (dem2d/restart.py)
        from .progress import Progress
        self.progress = Progress(sim)
        self.defaults_made = False

    def ensure_default_computes(self):
        """thermo_temp, thermo_press, thermo_pe, as LAMMPS creates them."""
        if self.defaults_made:
            return
        modify = self.sim.modify
        modify.add_compute(["thermo_temp", "all", "temp"])
        modify.add_compute(["thermo_press", "all", "pressure", self.thermo.temp_id])
        modify.add_compute(["thermo_pe", "all", "pe"])
        modify.add_compute(["thermo_erotate", "all", "erotate/asphere"])
        self.defaults_made = True

    def set_thermo_every(self, args):
        if len(args) != 1:
            raise DemError("Illegal thermo command: expected N")
        n = integer(args[0], "N", "thermo", lo=0)
        self.thermo.every = n

    # ---- schedule ---------------------------------------------------------------
    def thermo_step(self, step):
        update = self.sim.update
        every = self.thermo.every
        return step == update.laststep or step == update.firststep or \
            (every > 0 and step % every == 0)

    def setup(self):
        step = self.sim.update.ntimestep
        self.progress.start(step, self.sim.update.laststep)
        for dump in self.dumps.values():
            dump.setup()
            if dump.due(step):
                dump.write()
        self.thermo.header()
        self.thermo.compute()

    def write(self, step):
        wrote = False
        for dump in self.dumps.values():
            if dump.due(step):
                dump.write()
                wrote = True
        if step != self.sim.update.firststep and self.thermo_step(step):
            self.thermo.compute()
            wrote = True
        if self.restart is not None and self.restart.due(step):
            self.restart.write(self.sim)
            wrote = True
        self.progress.tick(step)
        return wrote

    def needs_energy(self, step):
        return self.thermo_step(step)

    def close(self):
        for dump in self.dumps.values():
            dump.close()
