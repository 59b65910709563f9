"""Script variables and the equal/atom-style formula language (LAMMPS ``variable``).

Styles follow LAMMPS: ``index`` and ``loop`` variables hold a list of strings
walked by ``next`` and are never redefined, so ``-var`` on the command line
beats the script; ``string``, ``equal``, ``atom`` and ``internal`` variables may
be redefined with the same style.  A formula is parsed once into a small tree
(cached per formula string) and evaluated on demand: with scalars for equal
style, with NumPy arrays over the owned atoms for atom style.  Operator
precedence and associativity are those of LAMMPS: unary ``-`` and ``!`` bind
tightest (``-2^2`` is 4) and every binary operator, ``^`` included, is
left-associative (``2^3^2`` is 64).
"""

import math
import re
import sys

import numpy as np

from .args import integer, number
from .errors import DemError

# Bare words that name per-atom quantities (``sim.atom.peratom``) in atom-style formulas.
ATOM_WORDS = frozenset(
    "id type mol mass radius x y z vx vy vz fx fy fz".split())

_CONSTANTS = {"PI": math.pi, "on": 1.0, "off": 0.0, "true": 1.0,
              "false": 0.0, "yes": 1.0, "no": 0.0}

_NAME = re.compile(r"[A-Za-z0-9_]+\Z")
DEEPEST = 40000     # Python frames a formula may use (~4 per parenthesis level)


# ---- operators and math functions ------------------------------------------
# Every operation goes through NumPy so one tree serves both a scalar (equal
# style) and arrays over atoms (atom style); errors fire if any element is bad.

def _truth(x):
    return np.where(x, 1.0, 0.0)


def _divide(a, b):
    if np.any(b == 0):
        raise DemError("Divide by 0 in variable formula")
    return np.divide(a, b)


def _modulo(a, b):
    if np.any(b == 0):
        raise DemError("Modulo 0 in variable formula")
    return np.fmod(a, b)


def _power(a, b):
    if np.any((a == 0) & (b < 0)):
        raise DemError("Invalid power expression in variable formula")
    return np.power(a, b)


# operator -> (precedence, function); higher binds tighter, all left-assoc.
_BINARY = {
    "||": (1, lambda a, b: _truth((a != 0) | (b != 0))),
    "|^": (1, lambda a, b: _truth((a != 0) != (b != 0))),
    "&&": (2, lambda a, b: _truth((a != 0) & (b != 0))),
    "==": (3, lambda a, b: _truth(a == b)),
    "!=": (3, lambda a, b: _truth(a != b)),
    "<": (4, lambda a, b: _truth(a < b)),
    "<=": (4, lambda a, b: _truth(a <= b)),
    ">": (4, lambda a, b: _truth(a > b)),
    ">=": (4, lambda a, b: _truth(a >= b)),
    "+": (5, np.add),
    "-": (5, np.subtract),
    "*": (6, np.multiply),
    "/": (6, _divide),
    "%": (6, _modulo),
    "^": (7, _power),
}


def _checked(fn, bad, message):
    """Wrap a NumPy function so an out-of-domain argument is a user error, not NaN."""
    def call(x):
        if np.any(bad(x)):
            raise DemError(message)
        return fn(x)
    return call


def _round(x):
    # LAMMPS rounds halves up (towards +inf), not to even as NumPy does.
    return np.where(x - np.floor(x) >= 0.5, np.ceil(x), np.floor(x))


_LOG_ERROR = "Log of zero/negative value in variable formula"

# name -> (number of arguments, function)
_FUNCTIONS = {
    "sqrt": (1, _checked(np.sqrt, lambda x: x < 0,
                         "Sqrt of negative value in variable formula")),
    "exp": (1, np.exp),
    "ln": (1, _checked(np.log, lambda x: x <= 0, _LOG_ERROR)),
    "log": (1, _checked(np.log10, lambda x: x <= 0, _LOG_ERROR)),
    "abs": (1, np.abs),
    "sin": (1, np.sin),
    "cos": (1, np.cos),
    "tan": (1, np.tan),
    "asin": (1, _checked(np.arcsin, lambda x: np.abs(x) > 1,
                         "Arcsin of invalid value in variable formula")),
    "acos": (1, _checked(np.arccos, lambda x: np.abs(x) > 1,
                         "Arccos of invalid value in variable formula")),
    "atan": (1, np.arctan),
    "atan2": (2, np.arctan2),
    "ceil": (1, np.ceil),
    "floor": (1, np.floor),
    "round": (1, _round),
    "sign": (1, lambda x: np.where(x >= 0, 1.0, -1.0)),
    "min": (2, np.minimum),
    "max": (2, np.maximum),
}

# Group functions take a group name, not a formula, as their argument.
_GROUP_FUNCTIONS = ("count", "mass")


# ---- formula tree -----------------------------------------------------------
# Each node evaluates with ``ev(var, peratom)``: ``var`` is the Variable owning
# the lookups, ``peratom`` is True inside an atom-style formula.

class _Num:
    __slots__ = ("value",)

    def __init__(self, value):
        self.value = value

    def ev(self, var, peratom):
        return self.value


class _Unary:
    __slots__ = ("fn", "arg")

    def __init__(self, fn, arg):
        self.fn, self.arg = fn, arg

    def ev(self, var, peratom):
        return self.fn(self.arg.ev(var, peratom))


class _Binary:
    __slots__ = ("fn", "left", "right")

    def __init__(self, fn, left, right):
        self.fn, self.left, self.right = fn, left, right

    def ev(self, var, peratom):
        return self.fn(self.left.ev(var, peratom), self.right.ev(var, peratom))


class _Call:
    __slots__ = ("fn", "args")

    def __init__(self, fn, args):
        self.fn, self.args = fn, args

    def ev(self, var, peratom):
        return self.fn(*[a.ev(var, peratom) for a in self.args])


class _Ternary:
    __slots__ = ("cond", "yes", "no")

    def __init__(self, cond, yes, no):
        self.cond, self.yes, self.no = cond, yes, no

    def ev(self, var, peratom):
        cond = self.cond.ev(var, peratom)
        if np.ndim(cond) == 0:  # only the chosen branch runs, e.g. ternary(n,1/n,0)
            return (self.yes if cond != 0 else self.no).ev(var, peratom)
        return np.where(cond != 0, self.yes.ev(var, peratom),
                        self.no.ev(var, peratom))


class _Group:
    __slots__ = ("fn", "group")

    def __init__(self, fn, group):
        self.fn, self.group = fn, group

    def ev(self, var, peratom):
        return float(getattr(var.sim.group, self.fn)(self.group))


class _VarRef:
    __slots__ = ("name",)

    def __init__(self, name):
        self.name = name

    def ev(self, var, peratom):
        return var._reference(self.name, peratom)


class _StyleRef:
    """``c_ID``, ``c_ID[i]``, ``f_ID``, ``f_ID[i]``."""
    __slots__ = ("kind", "ident", "index")

    def __init__(self, kind, ident, index):
        self.kind, self.ident, self.index = kind, ident, index

    def ev(self, var, peratom):
        return var._style_value(self.kind, self.ident, self.index, peratom)


class _Word:
    """A per-atom quantity or a thermo keyword."""
    __slots__ = ("word",)

    def __init__(self, word):
        self.word = word

    def ev(self, var, peratom):
        return var._word(self.word, peratom)


# ---- tokenizer and precedence-climbing parser ------------------------------

_TOKEN = re.compile(
    r"\s*(?:(?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_]*)(?:\[(?P<index>[^\]]*)\])?"
    r"|(?P<op>==|!=|<=|>=|&&|\|\||\|\^|[-+*/^%<>!(),]))")


class _Parser:
    def __init__(self, text):
        self.text = text
        self.tokens = []  # (kind, value, index)
        pos = 0
        while text[pos:].strip():
            m = _TOKEN.match(text, pos)
            if m is None:
                raise self.syntax()
            kind = m.lastgroup if m.lastgroup != "index" else "name"
            self.tokens.append((kind, m.group(kind), m.group("index")))
            pos = m.end()
        self.pos = 0

    def syntax(self):
        return DemError(f"Invalid syntax in variable formula: {self.text}")

    def peek_op(self, op):
        return (self.pos < len(self.tokens)
                and self.tokens[self.pos][:2] == ("op", op))

    def take(self):
        if self.pos >= len(self.tokens):
            raise self.syntax()
        self.pos += 1
        return self.tokens[self.pos - 1]

    def expect(self, op):
        if not self.peek_op(op):
            raise self.syntax()
        self.pos += 1

    def parse(self):
        tree = self.expr(1)
        if self.pos != len(self.tokens):
            raise self.syntax()
        return tree

    def expr(self, min_prec):
        left = self.unary()
        while self.pos < len(self.tokens):
            kind, op, _ = self.tokens[self.pos]
            if kind != "op" or op not in _BINARY or _BINARY[op][0] < min_prec:
                break
            self.pos += 1
            prec, fn = _BINARY[op]
            left = _Binary(fn, left, self.expr(prec + 1))
        return left

    def unary(self):
        if self.peek_op("-"):
            self.pos += 1
            return _Unary(np.negative, self.unary())
        if self.peek_op("!"):
            self.pos += 1
            return _Unary(lambda a: _truth(a == 0), self.unary())
        return self.primary()

    def primary(self):
        kind, value, index = self.take()
        if kind == "num":
            return _Num(float(value))
        if kind == "op":
            if value != "(":
                raise self.syntax()
            tree = self.expr(1)
            self.expect(")")
            return tree
        if index is None and self.peek_op("("):
            self.pos += 1
            return self.call(value)
        return self.reference(value, index)

    def call(self, name):
        if name in _GROUP_FUNCTIONS:
            kind, group, index = self.take()
            if kind != "name" or index is not None:
                raise self.syntax()
            self.expect(")")
            return _Group(name, group)
        if name == "ternary":
            nargs, fn = 3, _Ternary
        elif name in _FUNCTIONS:
            nargs, fn = _FUNCTIONS[name]
        else:
            raise DemError(f"Invalid math function in variable formula: {name}()")
        args = [self.expr(1)]
        while self.peek_op(","):
            self.pos += 1
            args.append(self.expr(1))
        self.expect(")")
        if len(args) != nargs:
            raise DemError(f"Math function {name}() takes {nargs} argument(s) "
                           f"in variable formula, got {len(args)}")
        return _Ternary(*args) if fn is _Ternary else _Call(fn, args)

    def reference(self, word, index):
        prefix, ident = word[:2], word[2:]
        if prefix == "v_" and ident:
            if index is not None:
                raise DemError(f"Indexed variable reference is not supported in "
                               f"variable formula: {word}[{index}]")
            return _VarRef(ident)
        if prefix in ("c_", "f_") and ident:
            if index is None:
                return _StyleRef(word[0], ident, None)
            if not index.isdigit() or int(index) < 1:
                raise self.syntax()
            return _StyleRef(word[0], ident, int(index))
        if index is not None:
            raise DemError(f"Indexed reference is not supported in variable "
                           f"formula: {word}[{index}]")
        if word in _CONSTANTS:
            return _Num(_CONSTANTS[word])
        return _Word(word)


# ---- variables --------------------------------------------------------------

class _Var:
    """One variable: ``data`` is a list (index), range (loop), formula text
    (equal, atom), text (string) or float (internal)."""
    __slots__ = ("style", "data", "which", "pad")

    def __init__(self, style, data, pad=0):
        self.style, self.data, self.which, self.pad = style, data, 0, pad

    def text(self):
        if self.style == "string":
            return self.data
        value = self.data[self.which]
        return str(value).zfill(self.pad) if self.style == "loop" else value


def _one_arg(style, rest):
    if len(rest) != 1:
        raise DemError(f"Illegal variable {style} command: expected one "
                       f"argument (quote it if it contains spaces)")
    return rest[0]


class Variable:
    def __init__(self, sim):
        self.sim = sim
        self._vars = {}
        self._trees = {}     # formula text -> parsed tree
        self._active = set()  # variables being evaluated, to catch cycles

    # ---- definition -------------------------------------------------------
    def set(self, args):
        """The ``variable NAME STYLE ARGS...`` command."""
        if len(args) < 2:
            raise DemError("Illegal variable command: expected NAME STYLE ...")
        name, style, rest = args[0], args[1], list(args[2:])
        if style == "delete":
            if rest:
                raise DemError("Illegal variable delete command: extra arguments")
            self._vars.pop(name, None)
            return
        if not _NAME.match(name):
            raise DemError(f"Variable name '{name}' must have only letters, "
                           f"numbers, or underscores")
        var = self._build(style, rest)
        old = self._vars.get(name)
        if old is not None:
            if style in ("index", "loop"):
                return  # first definition wins, e.g. from -var
            if old.style != style:
                raise DemError(f"Cannot redefine variable {name} as a different style")
        self._vars[name] = var

    def _build(self, style, rest):
        if style == "index":
            if not rest:
                raise DemError("Illegal variable index command: no values")
            return _Var("index", rest)
        if style == "loop":
            return self._loop(rest)
        if style in ("string", "equal", "atom"):
            return _Var(style, _one_arg(style, rest))
        if style == "internal":
            word = _one_arg(style, rest)
            return _Var("internal", number(word, "value", "variable internal"))
        raise DemError(f"Unknown variable style: {style}")

    @staticmethod
    def _loop(rest):
        pad = bool(rest) and rest[-1] == "pad"
        bounds = [integer(w, "loop bound", "variable loop") for w in (rest[:-1] if pad else rest)]
        if len(bounds) == 1:
            bounds.insert(0, 1)
        if len(bounds) != 2:
            raise DemError("Illegal variable loop command: expected N, N1 N2, "
                           "optionally followed by pad")
        first, last = bounds
        if first < 0 or last < first or last < 1:
            raise DemError(f"Illegal variable loop range {first} to {last}")
        return _Var("loop", range(first, last + 1),
                    pad=len(str(last)) if pad else 0)

    def set_from_cli(self, name, values):
        """``-var NAME v1 v2 ...``: an index variable the script cannot redefine."""
        self.set([name, "index", *values])

    def set_internal(self, name, value):
        """Create or update an internal-style variable from code."""
        self.set([name, "internal", repr(float(value))])

    def next(self, names):
        """Advance index/loop variables; True if any ran out (it is deleted)."""
        if not names:
            raise DemError("Illegal next command: no variables given")
        found = []
        for name in names:
            var = self._vars.get(name)
            if var is None:
                raise DemError(f"Invalid variable name in next command: {name}")
            if var.style not in ("index", "loop"):
                raise DemError(f"Invalid variable style with next command: "
                               f"{name} is {var.style}-style")
            found.append((name, var))
        if len({var.style for _, var in found}) > 1:
            raise DemError("All variables in next command must have same style")
        exhausted = False
        for name, var in found:
            var.which += 1
            if var.which >= len(var.data):
                del self._vars[name]
                exhausted = True
        return exhausted

    # ---- introspection ----------------------------------------------------
    def exists(self, name):
        return name in self._vars

    def is_atom_style(self, name):
        var = self._vars.get(name)
        return var is not None and var.style == "atom"

    def style_of(self, name):
        """Style word of an existing variable (``equal``, ``internal``, ...)."""
        return self._lookup(name).style

    def names(self):
        return list(self._vars)

    def style(self, name):
        """Style of variable ``name`` (equal, atom, string, ...), or None."""
        var = self._vars.get(name)
        return None if var is None else var.style

    # ---- values -----------------------------------------------------------
    def retrieve(self, name):
        """Text for ``${name}`` substitution, or None if there is no such variable."""
        var = self._vars.get(name)
        if var is None:
            return None
        if var.style in ("index", "loop", "string"):
            return var.text()
        return "%.15g" % self.compute_equal(name)

    def evaluate(self, expr):
        """Value of an equal-style formula given as text, e.g. for ``$(...)``."""
        return float(self._eval(expr, peratom=False))

    def compute_equal(self, name):
        """Scalar value of a variable: equal/internal, or numeric index/loop/string text."""
        var = self._lookup(name)
        return self._named(name, lambda: self._scalar(name, var))

    def compute_atom(self, name):
        """Per-atom values (length ``sim.atom.nlocal``) of an atom-style variable."""
        var = self._lookup(name)
        if var.style != "atom":
            raise DemError(f"Variable {name} is not atom-style")

        def run():
            values = np.asarray(self._eval(var.data, peratom=True), dtype=float)
            return np.array(np.broadcast_to(values, (self.sim.atom.nlocal,)))
        return self._named(name, run)

    def _lookup(self, name):
        var = self._vars.get(name)
        if var is None:
            raise DemError(f"Variable {name} does not exist")
        return var

    def _scalar(self, name, var):
        if var.style == "equal":
            return float(self._eval(var.data, peratom=False))
        if var.style == "internal":
            return var.data
        if var.style == "atom":
            raise DemError(f"Variable {name}: atom-style variable in scalar context")
        text = var.text()
        try:
            return float(text)
        except ValueError:
            raise DemError(f"Variable {name}: value '{text}' is not a number") from None

    def _named(self, name, compute):
        """Run ``compute`` for variable ``name``: refuse cycles such as
        ``variable a equal v_a`` and say which variable an error came from."""
        if name in self._active:
            raise DemError(f"Variable {name}: circular reference in variable formula")
        self._active.add(name)
        try:
            return compute()
        except DemError as err:
            if not err.message.startswith("Variable "):
                err.message = f"Variable {name}: {err.message}"
                err.args = (err.message,)
            raise
        finally:
            self._active.discard(name)

    def _eval(self, formula, peratom):
        # the parser and the tree recurse once per nesting level: allow the
        # thousands of levels LAMMPS evaluates (Python calls, not C stack),
        # and name a deeper formula instead of a RecursionError
        limit = sys.getrecursionlimit()
        sys.setrecursionlimit(max(limit, DEEPEST))
        try:
            tree = self._trees.get(formula)
            if tree is None:
                tree = self._trees[formula] = _Parser(formula).parse()
            with np.errstate(all="ignore"):
                return tree.ev(self, peratom)
        except RecursionError:
            raise DemError(f"Variable formula is nested too deeply (more than "
                           f"{DEEPEST // 4} levels): {formula[:40]}...") from None
        finally:
            sys.setrecursionlimit(limit)

    # ---- lookups used by formula nodes --------------------------------------
    def _reference(self, name, peratom):
        var = self._vars.get(name)
        if var is None:
            raise DemError(f"Invalid variable name in variable formula: v_{name}")
        if var.style == "atom":
            if not peratom:
                raise DemError(f"Variable {name}: atom-style variable in scalar context")
            return self.compute_atom(name)
        return self.compute_equal(name)

    def _style_value(self, kind, ident, index, peratom):
        modify = self.sim.modify
        obj = (modify.get_compute if kind == "c" else modify.get_fix)(ident)
        label = f"{kind}_{ident}"
        if peratom:
            data = np.asarray(obj.peratom(), dtype=float)
            if index is None:
                if data.ndim != 1:
                    raise DemError(f"Per-atom array {label} needs an index "
                                   f"in variable formula, e.g. {label}[1]")
                return data
            if data.ndim != 2 or index > data.shape[1]:
                raise DemError(f"Index out of range in variable formula: {label}[{index}]")
            return data[:, index - 1]
        if index is None:
            return float(obj.scalar())
        vector = obj.vector()
        if index > len(vector):
            raise DemError(f"Index out of range in variable formula: {label}[{index}]")
        return float(vector[index - 1])

    def _word(self, word, peratom):
        if word in ATOM_WORDS:
            if not peratom:
                raise DemError(f"Per-atom quantity '{word}' in equal-style "
                               f"variable formula")
            return np.asarray(self.sim.atom.peratom(word), dtype=float)
        return self.sim.output.thermo.keyword_value(word)
