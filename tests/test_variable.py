"""Unit tests for dem2d.variable against a small fake simulation."""

from types import SimpleNamespace

import numpy as np
import pytest

import dem2d.variable as variable_module
from dem2d.errors import DemError
from dem2d.variable import Variable


class FakeCompute:
    def __init__(self, scalar=0.0, vector=(), peratom=None):
        self._scalar, self._vector, self._peratom = scalar, list(vector), peratom

    def scalar(self):
        return self._scalar

    def vector(self):
        return self._vector

    def peratom(self):
        return self._peratom


class FakeThermo:
    values = {"step": 100.0, "dt": 0.005, "temp": 1.5, "atoms": 3.0}

    def keyword_value(self, word):
        if word not in self.values:
            raise DemError(f"Unknown thermo keyword: {word}")
        return self.values[word]


class FakeGroup:
    def count(self, name):
        return {"all": 3, "top": 1}[name]

    def mass(self, name):
        return {"all": 6.0, "top": 2.5}[name]


class FakeAtom:
    nlocal = 3

    def __init__(self):
        self.data = {
            "id": np.array([1.0, 2.0, 3.0]),
            "type": np.array([1.0, 2.0, 1.0]),
            "x": np.array([0.0, 1.0, 2.0]),
            "vx": np.array([-1.0, 0.0, 1.0]),
        }

    def peratom(self, word):
        return self.data[word]


class FakeModify:
    def __init__(self):
        self.computes, self.fixes = {}, {}

    def get_compute(self, ident):
        if ident not in self.computes:
            raise DemError(f"Could not find compute ID {ident}")
        return self.computes[ident]

    def get_fix(self, ident):
        if ident not in self.fixes:
            raise DemError(f"Could not find fix ID {ident}")
        return self.fixes[ident]


class FakeSim:
    me = 0

    def __init__(self):
        self.messages = []
        self.variable = Variable(self)
        self.modify = FakeModify()
        self.output = SimpleNamespace(thermo=FakeThermo())
        self.group = FakeGroup()
        self.atom = FakeAtom()

    def message(self, text, screen=True, log=True):
        self.messages.append((text, screen, log))

    def open_log(self, path, append=False):
        pass


@pytest.fixture
def sim():
    return FakeSim()


@pytest.fixture
def var(sim):
    return sim.variable


# ---- formula language --------------------------------------------------------

@pytest.mark.parametrize("expr, expected", [
    ("1+2*3", 7.0),
    ("(1+2)*3", 9.0),
    ("10-4-3", 3.0),
    ("2*3/4", 1.5),
    ("7 % 3", 1.0),
    ("-7 % 3", -1.0),          # fmod keeps the sign of the dividend
    ("-2^2", 4.0),             # LAMMPS: unary minus binds tighter than ^
    ("2^3^2", 64.0),           # LAMMPS: ^ is left-associative
    ("2^-2", 0.25),
    ("3 - -2", 5.0),
    ("2*3^2", 18.0),
    ("1e-3*1000", 1.0),
    ("1.5E2", 150.0),
    (".5+.25", 0.75),
    ("PI", np.pi),
    ("1 < 2", 1.0), ("2 <= 1", 0.0), ("3 > 2", 1.0), ("2 >= 2", 1.0),
    ("1 == 1", 1.0), ("1 != 1", 0.0),
    ("1+1 == 2", 1.0),          # arithmetic before comparison
    ("1 < 2 == 1", 1.0),        # < before ==
    ("1 && 0", 0.0), ("1 && 2", 1.0), ("0 || 0", 0.0), ("0 || 3", 1.0),
    ("1 |^ 1", 0.0), ("0 |^ 1", 1.0),
    ("1 || 0 && 0", 1.0),       # && before ||
    ("!0", 1.0), ("!5", 0.0), ("!0 + 1", 2.0),
    ("sqrt(16)", 4.0), ("exp(0)", 1.0), ("ln(exp(2))", 2.0), ("log(1000)", 3.0),
    ("abs(-3)", 3.0), ("sin(0)", 0.0), ("cos(0)", 1.0), ("tan(0)", 0.0),
    ("asin(1)", np.pi / 2), ("acos(1)", 0.0), ("atan(1)", np.pi / 4),
    ("atan2(1,1)", np.pi / 4), ("ceil(1.2)", 2.0), ("floor(-1.2)", -2.0),
    ("round(2.5)", 3.0), ("round(-2.5)", -2.0), ("round(2.4)", 2.0),
    ("min(3,4)", 3.0), ("max(3,4)", 4.0),
    ("ternary(1,2,3)", 2.0), ("ternary(0,2,3)", 3.0),
    ("ternary(0, 1/0, 5)", 5.0),   # the branch not taken is not evaluated
    ("sign(-2)", -1.0), ("sign(0)", 1.0), ("sign(3)", 1.0),
    ("2^0", 1.0),
    ("yes + on + true", 3.0),
    ("  2 * ( 3 + 4 )  ", 14.0),
])
def test_evaluate_values(var, expr, expected):
    assert var.evaluate(expr) == pytest.approx(expected)


@pytest.mark.parametrize("expr, message", [
    ("1/0", "Divide by 0 in variable formula"),
    ("1/(2-2)", "Divide by 0 in variable formula"),
    ("5 % 0", "Modulo 0 in variable formula"),
    ("0^-1", "Invalid power expression in variable formula"),
    ("sqrt(-1)", "Sqrt of negative value in variable formula"),
    ("ln(0)", "Log of zero/negative value in variable formula"),
    ("log(-1)", "Log of zero/negative value in variable formula"),
    ("asin(2)", "Arcsin of invalid value in variable formula"),
    ("acos(-2)", "Arccos of invalid value in variable formula"),
    ("foo(1)", "Invalid math function in variable formula: foo()"),
    ("atan2(1)", "Math function atan2() takes 2 argument(s) in variable formula, got 1"),
    ("(1+2", "Invalid syntax in variable formula: (1+2"),
    ("1+2)", "Invalid syntax in variable formula: 1+2)"),
    ("2*", "Invalid syntax in variable formula: 2*"),
    ("", "Invalid syntax in variable formula: "),
    ("1 2", "Invalid syntax in variable formula: 1 2"),
    ("1 = 2", "Invalid syntax in variable formula: 1 = 2"),
    ("+1", "Invalid syntax in variable formula: +1"),
    ("v_x", "Invalid variable name in variable formula: v_x"),
    ("x + 1", "Per-atom quantity 'x' in equal-style variable formula"),
    ("bogus", "Unknown thermo keyword: bogus"),
    ("c_nope", "Could not find compute ID nope"),
    ("f_nope[1]", "Could not find fix ID nope"),
])
def test_evaluate_errors(var, expr, message):
    with pytest.raises(DemError) as info:
        var.evaluate(expr)
    assert info.value.message == message


def test_parsed_formula_is_cached(var, monkeypatch):
    parses = []
    real = variable_module._Parser

    def counting(text):
        parses.append(text)
        return real(text)

    monkeypatch.setattr(variable_module, "_Parser", counting)
    var.set(["a", "equal", "step*2"])
    assert [var.compute_equal("a") for _ in range(3)] == [200.0, 200.0, 200.0]
    assert parses == ["step*2"]


def test_thermo_keywords_and_group_functions(var):
    assert var.evaluate("step*dt") == pytest.approx(0.5)
    assert var.evaluate("temp + atoms") == 4.5
    assert var.evaluate("count(all) + count(top)") == 4.0
    assert var.evaluate("mass(all)/count(all)") == 2.0
    assert var.evaluate("mass(top)") == 2.5


def test_compute_and_fix_references(sim, var):
    sim.modify.computes["t"] = FakeCompute(scalar=2.5, vector=[10.0, 20.0])
    sim.modify.fixes["f"] = FakeCompute(scalar=-1.0, vector=[7.0])
    assert var.evaluate("c_t") == 2.5
    assert var.evaluate("c_t[1] + c_t[2]") == 30.0
    assert var.evaluate("f_f * f_f[1]") == -7.0
    with pytest.raises(DemError, match=r"Index out of range in variable formula: c_t\[3\]"):
        var.evaluate("c_t[3]")
    with pytest.raises(DemError, match="Invalid syntax"):
        var.evaluate("c_t[0]")


def test_variable_references(var):
    var.set(["a", "equal", "2*3"])
    var.set(["b", "equal", "v_a + 1"])
    var.set(["n", "index", "4", "x"])
    var.set(["s", "string", "2.5"])
    var.set(["w", "string", "abc"])
    var.set(["i", "loop", "3"])
    assert var.evaluate("v_b") == 7.0
    assert var.evaluate("v_n * v_s") == 10.0
    assert var.evaluate("v_i") == 1.0
    with pytest.raises(DemError, match="Variable w: value 'abc' is not a number"):
        var.evaluate("v_w")
    var.next(["n"])
    with pytest.raises(DemError, match="Variable n: value 'x' is not a number"):
        var.evaluate("v_n")


def test_error_names_the_variable_once(var):
    var.set(["inner", "equal", "1/0"])
    var.set(["outer", "equal", "v_inner + 1"])
    with pytest.raises(DemError) as info:
        var.compute_equal("outer")
    assert info.value.message == "Variable inner: Divide by 0 in variable formula"
    assert str(info.value) == info.value.message


def test_circular_reference(var):
    var.set(["a", "equal", "v_b"])
    var.set(["b", "equal", "v_a + 1"])
    with pytest.raises(DemError, match="Variable a: circular reference"):
        var.compute_equal("a")
    var.set(["b", "equal", "3"])  # the failed evaluation left no residue
    assert var.compute_equal("a") == 3.0


def test_atom_style_in_equal_context(var):
    var.set(["ax", "atom", "x*2"])
    with pytest.raises(DemError) as info:
        var.evaluate("v_ax + 1")
    assert info.value.message == "Variable ax: atom-style variable in scalar context"
    with pytest.raises(DemError, match="Variable ax: atom-style variable in scalar context"):
        var.retrieve("ax")
    with pytest.raises(DemError, match="Variable ax: atom-style variable in scalar context"):
        var.compute_equal("ax")


# ---- variable styles -----------------------------------------------------------

def test_index_next_and_exhaustion(var):
    var.set(["f", "index", "a", "b", "c"])
    assert var.retrieve("f") == "a"
    assert var.next(["f"]) is False
    assert var.retrieve("f") == "b"
    assert var.next(["f"]) is False
    assert var.retrieve("f") == "c"
    assert var.next(["f"]) is True
    assert not var.exists("f")
    assert var.retrieve("f") is None


def test_loop_forms(var):
    var.set(["a", "loop", "3"])
    var.set(["b", "loop", "8", "10"])
    var.set(["c", "loop", "10", "pad"])
    var.set(["d", "loop", "98", "100", "pad"])
    seen = {name: [] for name in "abcd"}
    for name in seen:
        while var.exists(name):
            seen[name].append(var.retrieve(name))
            var.next([name])
    assert seen["a"] == ["1", "2", "3"]
    assert seen["b"] == ["8", "9", "10"]
    assert seen["c"][:3] == ["01", "02", "03"] and seen["c"][-1] == "10"
    assert seen["d"] == ["098", "099", "100"]


@pytest.mark.parametrize("args, message", [
    (["a", "loop", "0"], "Illegal variable loop range 1 to 0"),
    (["a", "loop", "5", "2"], "Illegal variable loop range 5 to 2"),
    (["a", "loop", "x"], "Illegal variable loop command: expected an integer for loop bound, got 'x'"),
    (["a", "loop", "1", "2", "3"], "Illegal variable loop command"),
    (["a", "index"], "Illegal variable index command: no values"),
    (["a", "equal", "1", "+", "2"], "Illegal variable equal command: expected one argument"),
    (["a", "string"], "Illegal variable string command"),
    (["a", "internal", "abc"], "Illegal variable internal command: expected a number for value, got 'abc'"),
    (["a", "bogus", "1"], "Unknown variable style: bogus"),
    (["a-b", "equal", "1"], "Variable name 'a-b' must have only letters"),
    (["a"], "Illegal variable command"),
    (["a", "delete", "x"], "Illegal variable delete command"),
])
def test_set_errors(var, args, message):
    with pytest.raises(DemError, match=message):
        var.set(args)


def test_next_errors(var):
    var.set(["e", "equal", "1"])
    var.set(["i", "index", "1"])
    var.set(["l", "loop", "2"])
    with pytest.raises(DemError, match="Invalid variable name in next command: nope"):
        var.next(["nope"])
    with pytest.raises(DemError, match="Invalid variable style with next command: e is equal-style"):
        var.next(["e"])
    with pytest.raises(DemError, match="All variables in next command must have same style"):
        var.next(["i", "l"])
    with pytest.raises(DemError, match="Illegal next command"):
        var.next([])


def test_next_over_several_variables_deletes_only_exhausted(var):
    var.set(["a", "index", "1"])
    var.set(["b", "index", "x", "y"])
    assert var.next(["a", "b"]) is True
    assert var.names() == ["b"]
    assert var.retrieve("b") == "y"


def test_index_and_loop_are_not_redefined(var):
    var.set(["n", "index", "1", "2"])
    var.set(["n", "index", "7"])
    var.set(["n", "loop", "5"])
    assert var.retrieve("n") == "1"
    with pytest.raises(DemError, match="Cannot redefine variable n as a different style"):
        var.set(["n", "string", "oops"])
    var.next(["n"])
    assert var.retrieve("n") == "2"


def test_cli_var_overrides_script_index(var):
    var.set_from_cli("temp", ["2.0", "3.0"])
    var.set(["temp", "index", "1.0"])
    assert var.retrieve("temp") == "2.0"
    assert var.compute_equal("temp") == 2.0


def test_string_equal_atom_internal_are_redefined(var):
    var.set(["s", "string", "one"])
    var.set(["s", "string", "two"])
    var.set(["e", "equal", "1"])
    var.set(["e", "equal", "2"])
    var.set(["q", "internal", "1.5"])
    var.set(["q", "internal", "2.5"])
    assert var.retrieve("s") == "two"
    assert var.compute_equal("e") == 2.0
    assert var.retrieve("q") == "2.5"
    with pytest.raises(DemError, match="Cannot redefine variable s as a different style"):
        var.set(["s", "equal", "1"])
    with pytest.raises(DemError, match="Cannot redefine variable e as a different style"):
        var.set(["e", "atom", "x"])


def test_equal_is_reevaluated_each_use(sim, var):
    var.set(["t", "equal", "step"])
    assert var.retrieve("t") == "100"
    sim.output.thermo.values = dict(FakeThermo.values, step=250.0)
    assert var.retrieve("t") == "250"


def test_retrieve_formats_with_15_digits(var):
    var.set(["third", "equal", "1/3"])
    var.set(["big", "equal", "2^60"])
    var.set(["two", "equal", "4/2"])
    var.set_internal("k", 0.1)
    assert var.retrieve("third") == "0.333333333333333"
    assert var.retrieve("big") == "1.15292150460685e+18"
    assert var.retrieve("two") == "2"
    assert var.retrieve("k") == "0.1"
    assert var.retrieve("missing") is None


def test_internal_settable_from_code(var):
    var.set_internal("k", 3)
    assert var.evaluate("v_k * 2") == 6.0
    var.set_internal("k", 4.5)
    assert var.compute_equal("k") == 4.5
    var.set(["s", "string", "x"])
    with pytest.raises(DemError, match="Cannot redefine variable s"):
        var.set_internal("s", 1.0)


def test_delete_and_introspection(var):
    var.set(["a", "equal", "1"])
    var.set(["b", "atom", "x"])
    assert var.names() == ["a", "b"]
    assert var.exists("a") and var.is_atom_style("b")
    assert not var.is_atom_style("a") and not var.is_atom_style("zzz")
    var.set(["a", "delete"])
    var.set(["never", "delete"])  # deleting an unknown name is harmless
    assert var.names() == ["b"]
    with pytest.raises(DemError, match="Variable a does not exist"):
        var.compute_equal("a")


# ---- atom style -----------------------------------------------------------------

def test_atom_style_arrays(sim, var):
    sim.modify.computes["pe"] = FakeCompute(peratom=np.array([[1.0, 10.0],
                                                              [2.0, 20.0],
                                                              [3.0, 30.0]]))
    sim.modify.computes["ke"] = FakeCompute(scalar=9.0, peratom=np.array([0.5, 1.0, 1.5]))
    var.set(["scale", "equal", "2"])
    var.set(["a", "atom", "x*v_scale + vx"])
    var.set(["b", "atom", "c_pe[2] + c_ke"])
    var.set(["c", "atom", "type == 1"])
    var.set(["d", "atom", "ternary(x > 0.5, id, -id) + step"])
    var.set(["e", "atom", "abs(vx) + sqrt(x) + count(all)"])
    var.set(["f", "atom", "v_a * 10"])
    var.set(["g", "atom", "5"])
    np.testing.assert_array_equal(var.compute_atom("a"), [-1.0, 2.0, 5.0])
    np.testing.assert_array_equal(var.compute_atom("b"), [10.5, 21.0, 31.5])
    np.testing.assert_array_equal(var.compute_atom("c"), [1.0, 0.0, 1.0])
    np.testing.assert_array_equal(var.compute_atom("d"), [99.0, 102.0, 103.0])
    np.testing.assert_allclose(var.compute_atom("e"), [4.0, 4.0, 4.0 + np.sqrt(2.0)])
    np.testing.assert_array_equal(var.compute_atom("f"), [-10.0, 20.0, 50.0])
    g = var.compute_atom("g")
    assert g.shape == (3,) and g.dtype == float and list(g) == [5.0, 5.0, 5.0]
    g[0] = -1.0  # callers get their own array
    assert list(var.compute_atom("g")) == [5.0, 5.0, 5.0]


def test_atom_style_errors(sim, var):
    sim.modify.computes["pe"] = FakeCompute(peratom=np.ones((3, 2)))
    var.set(["div", "atom", "1/vx"])
    var.set(["sq", "atom", "sqrt(vx)"])
    var.set(["arr", "atom", "c_pe"])
    var.set(["col", "atom", "c_pe[3]"])
    var.set(["e", "equal", "1"])
    with pytest.raises(DemError, match="Variable div: Divide by 0 in variable formula"):
        var.compute_atom("div")
    with pytest.raises(DemError, match="Variable sq: Sqrt of negative value"):
        var.compute_atom("sq")
    with pytest.raises(DemError, match=r"Per-atom array c_pe needs an index"):
        var.compute_atom("arr")
    with pytest.raises(DemError, match=r"Index out of range in variable formula: c_pe\[3\]"):
        var.compute_atom("col")
    with pytest.raises(DemError, match="Variable e is not atom-style"):
        var.compute_atom("e")
