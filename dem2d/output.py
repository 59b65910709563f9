"""Thermo output and the dump schedule (LAMMPS's Output + Thermo)."""

from . import thermo_layout as layout
from .args import Args, integer, yes_no
from .errors import DemError

HEADER = {"step": "Step", "elapsed": "Elapsed", "time": "Time", "dt": "Dt",
          "temp": "Temp", "ke": "KinEng", "pe": "PotEng", "etotal": "TotEng",
          "press": "Press", "atoms": "Atoms", "cpu": "CPU", "tpcpu": "T/CPU",
          "spcpu": "S/CPU", "cpuremain": "CPULeft", "part": "Part", "epair": "E_pair", "emol": "E_mol", "evdwl": "E_vdwl",
          "vol": "Volume", "lx": "Lx", "ly": "Ly", "erotate": "E_rot",
          "xy": "Xy", "xlo": "Xlo", "xhi": "Xhi", "ylo": "Ylo", "yhi": "Yhi",
          "pxx": "Pxx", "pyy": "Pyy", "pxy": "Pxy", "ebond": "E_bond",
          "eangle": "E_angle", "edihed": "E_dihed", "eimp": "E_impro",
          "ecoul": "E_coul", "elong": "E_long"}
INTEGER = ("step", "elapsed", "atoms", "part")
EXTENSIVE = ("ke", "pe", "etotal", "epair", "emol", "evdwl", "erotate")
NO_TERMS = ("ebond", "eangle", "edihed", "eimp", "ecoul", "elong")   # rods have none
_TERMS = ["ebond", "eangle", "edihed", "eimp", "evdwl", "ecoul", "elong", "press"]
STYLES = {"one": ["step", "temp", "epair", "emol", "etotal", "press"],
          "multi": ["etotal", "ke", "temp", "pe"] + _TERMS,
          "yaml": ["step", "temp", "ke", "pe"] + _TERMS}


class Thermo:
    def __init__(self, sim):
        self.sim = sim
        self.every = 0
        self.style = "one"
        self.keywords = list(STYLES["one"])
        self.reset_modify()

    def reset_modify(self):
        """thermo_modify defaults; a new thermo_style resets them, as in LAMMPS."""
        self.normuser = None
        self.flush = False
        self.lost = "error"
        self.lostbefore = False
        self.format_float = None
        self.format_int = None
        self.format_line = None
        self.temp_id = "thermo_temp"
        self.press_id = "thermo_press"
        self.layout = self.style if self.style in layout.LAYOUTS else "one"
        self.link_press()

    def link_press(self):
        """thermo_press takes its kinetic part from thermo's temperature compute."""
        comps = getattr(getattr(self.sim, "modify", None), "computes", {})
        if "thermo_press" in comps:
            comps["thermo_press"].temp_id = self.temp_id

    # ---- commands --------------------------------------------------------
    def set_style(self, args):
        a = Args(args, "thermo_style")
        style = a.choice("style", ("one", "multi", "yaml", "custom"))
        if style == "custom":
            if not a.more():
                raise DemError("Illegal thermo_style custom command: no keywords")
            for word in a.remaining():
                if word not in HEADER and word[:2] not in ("c_", "f_", "v_"):
                    raise DemError(f"Unknown thermo keyword: {word}")
            self.keywords = a.remaining()
        else:
            a.done()
            self.keywords = list(STYLES[style])
        self.style = style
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
            elif key == "line":
                self.layout = Args([val], "thermo_modify").choice("line", layout.LAYOUTS)
            elif key in ("lost/bond", "warn"):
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
        if word in NO_TERMS:
            return 0.0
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
        if idx is not None:
            if obj.extlist:
                ext = obj.extlist[idx - 1]
            elif obj.extvector is not None:
                ext = obj.extvector
        if ext and self.normflag:
            value /= max(sim.atom.natoms, 1)
        return float(value)

    # ---- printing -------------------------------------------------------------
    def fields(self):
        """The keywords, plus Volume for a changing box unless custom (as LAMMPS)."""
        deform = any(getattr(f, "style", "") == "deform"
                     for f in self.sim.modify.fixes.values())
        if deform and self.style != "custom" and "vol" not in self.keywords:
            return self.keywords + ["vol"]
        return self.keywords

    def header(self):
        """Printed at a run's setup: column names (one), keywords: (yaml), none (multi)."""
        words = self.fields()
        text = layout.header(self.layout, [HEADER.get(w, w) for w in words],
                             [w in INTEGER for w in words])
        if text is not None:
            self.sim.message(text)

    def footer(self):
        text = layout.footer(self.layout)
        if text is not None:
            self.sim.message(text)

    def compute(self, first=False):
        sim = self.sim
        self.check_lost()
        words = self.fields()
        isint = [w in INTEGER for w in words]
        values = [self.keyword_value(w) if w in HEADER else self.reference_value(w)
                  for w in words]
        formats = layout.cell_formats(self.layout, isint, self.format_float,
                                      self.format_int, self.format_line)
        cpu = 0.0 if first else sim.update.cpu_value("cpu")
        sim.message(layout.line(self.layout, [HEADER.get(w, w) for w in words], values,
                                isint, formats, sim.update.ntimestep, cpu))
        if self.flush:
            sim.flush()

    def check_lost(self):
        """LAMMPS's Thermo::lost_check (collective): error, or warn once, or
        ignore; unless it is an error the count becomes the current one (as
        LAMMPS's thermo sets natoms from it whatever the lost setting)."""
        sim = self.sim
        before = sim.atom.natoms
        now = sim.atom.count_owned()
        if now == before:
            return
        if self.lost == "ignore":
            sim.atom.natoms = now
            return
        step = sim.update.ntimestep
        if self.lost == "error":
            hints = [f.lost_atoms_hint() for f in sim.modify.fixes.values()]
            hint = next((h for h in hints if h), "")
            raise DemError(f"Lost atoms: original {before} current {now} at step "
                           f"{step}{hint}")
        if not self.lostbefore:
            sim.warning(f"Lost atoms: original {before} current {now} at step {step}")
        self.lostbefore = True
        sim.atom.natoms = now


class Output:
    def __init__(self, sim):
        self.sim = sim
        self.thermo = Thermo(sim)
        self.dumps = {}
        self.restart = None        # `restart N FILE...` schedule (dem2d/restart/writer.py)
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
        self.thermo.compute(first=True)
        if self.sim.update.laststep == step:
            self.thermo.footer()

    def due(self, step):
        """Whether ``write(step)`` writes anything (thermo, a dump, a restart)."""
        return (self.thermo_step(step) and step != self.sim.update.firststep) or \
            any(d.due(step) for d in self.dumps.values()) or \
            (self.restart is not None and self.restart.due(step))

    def write(self, step):
        if self.due(step):
            self.thermo.check_lost()        # before any output of this step
        wrote = False
        for dump in self.dumps.values():
            if dump.due(step):
                dump.write()
                wrote = True
        if step != self.sim.update.firststep and self.thermo_step(step):
            self.thermo.compute()
            if step == self.sim.update.laststep:
                self.thermo.footer()
            wrote = True
        if self.restart is not None and self.restart.due(step):
            self.restart.write(self.sim)
            wrote = True
        self.progress.tick(step)
        return wrote

    def needs_energy(self, step):
        """Thermo steps, and steps a fix samples (print, ave/time, halt)."""
        return self.thermo_step(step) or any(
            f.wants_energy(step) for f in self.sim.modify.fixes.values()
            if hasattr(f, "wants_energy"))

    def needs_virial_atom(self, step):
        """Whether the force computation of ``step`` tallies the per-rod virial
        (LAMMPS's vflag_atom): a compute needing it (``pressatomflag``) exists
        and the step has output or a fix sampling (what could invoke it)."""
        if not any(c.pressatomflag for c in self.sim.modify.computes.values()):
            return False
        return self.needs_energy(step) or any(d.due(step) for d in self.dumps.values())

    def close(self):
        for dump in self.dumps.values():
            dump.close()
