"""Unit tests for dem2d.input against a small fake simulation."""

from types import SimpleNamespace

import pytest

from dem2d import registry
from dem2d.errors import DemError
from dem2d.input import Input, split_words, strip_comment
from dem2d.variable import Variable

CALLS = []  # (args, where) for every testcmd run


@registry.register("command", "testcmd")
def _testcmd(sim, args):
    CALLS.append((args, sim.input.where()))


@registry.register("command", "failcmd")
def _failcmd(sim, args):
    raise DemError("boom")


@registry.register("command", "runone")
def _runone(sim, args):
    """Stands in for commands such as `if` that run their own command lines."""
    sim.input.one(args[0])


class FakeThermo:
    def keyword_value(self, word):
        if word != "step":
            raise DemError(f"Unknown thermo keyword: {word}")
        return 1000.0


class FakeCompute:
    def scalar(self):
        return 4.0

    def vector(self):
        return [1.0, 2.0]


class FakeSim:
    def __init__(self, me=0):
        self.me = me
        self.messages = []  # (text, screen, log)
        self.logs = []      # (path, append)
        self.variable = Variable(self)
        self.input = Input(self)
        self.modify = SimpleNamespace(get_compute=lambda ident: FakeCompute())
        self.output = SimpleNamespace(thermo=FakeThermo())
        self.group = SimpleNamespace(count=lambda name: 7)

    def message(self, text, screen=True, log=True):
        self.messages.append((text, screen, log))

    def open_log(self, path, append=False):
        self.logs.append((path, append))

    def printed(self):
        """Lines that reached the screen."""
        return [text for text, screen, _ in self.messages if screen]


@pytest.fixture
def sim(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    CALLS.clear()
    return FakeSim()


def args_seen():
    return [args for args, _ in CALLS]


def write(name, text):
    with open(name, "w") as f:
        f.write(text)
    return name


def run_script(sim, text, name="in.test"):
    sim.input.file(write(name, text))


# ---- line syntax ---------------------------------------------------------------

def test_comments_and_blank_lines(sim):
    run_script(sim, "# a comment\n\n   \ntestcmd a b # trailing\ntestcmd 'x # y' \"#z\"\n")
    assert args_seen() == [["a", "b"], ["x # y", "#z"]]


def test_continuation_lines(sim):
    run_script(sim, "testcmd a &\n   b &\n c\ntestcmd d\n")
    assert args_seen() == [["a", "b", "c"], ["d"]]
    assert [where for _, where in CALLS] == [("in.test", 1), ("in.test", 4)]


def test_quotes(sim):
    run_script(sim, "testcmd 'one two' \"three 'four'\" \"\"\"five \"six\" 'x'\"\"\" seven\n")
    assert args_seen() == [["one two", "three 'four'", "five \"six\" 'x'", "seven"]]


def test_triple_quotes_span_lines(sim):
    run_script(sim, 'testcmd """line1\n# not a comment\nline3""" after\ntestcmd next\n')
    assert args_seen() == [["line1\n# not a comment\nline3", "after"], ["next"]]
    assert CALLS[1][1] == ("in.test", 4)


def test_split_and_strip_helpers():
    assert split_words("  a  'b c'  d ") == ["a", "b c", "d"]
    assert split_words("") == []
    assert strip_comment("a 'b # c' # d") == "a 'b # c' "
    with pytest.raises(DemError, match="Unbalanced quotes in input line"):
        split_words("a 'b c")
    with pytest.raises(DemError, match="Input line quote not followed by whitespace"):
        split_words("a 'b'c")


# ---- substitution ---------------------------------------------------------------

def test_substitution_forms(sim):
    sim.input.one("variable a equal 2.5*2")
    sim.input.one("variable name string hello")
    sim.input.one("variable x index 7")
    sim.input.one("testcmd $x ${name} ${a} $(1+2) $(v_a/3:%.3f) pre${x}post")
    assert args_seen() == [["7", "hello", "5", "3", "1.667", "pre7post"]]


def test_immediate_uses_20_digits(sim):
    sim.input.one("testcmd $(1/3) $(0.5) $(step+c_t[2]) $(count(all))")
    assert args_seen() == [["0.33333333333333331483", "0.5", "1002", "7"]]


def test_equal_substitution_uses_15_digits(sim):
    sim.input.one("variable third equal 1/3")
    sim.input.one("testcmd ${third}")
    assert args_seen() == [["0.333333333333333"]]


def test_immediate_with_parentheses_inside(sim):
    sim.input.one("testcmd $((1+2)*(3+4))x")
    assert args_seen() == [["21x"]]


def test_no_substitution_inside_quotes(sim):
    sim.input.one("variable a string A")
    sim.input.one("""testcmd '$a' "${a}" \"\"\"$(1+1)\"\"\" $a""")
    assert args_seen() == [["$a", "${a}", "$(1+1)", "A"]]


def test_substituted_text_becomes_separate_words(sim):
    sim.input.one('variable opts string "x y z"')
    sim.input.one("testcmd ${opts}")
    assert args_seen() == [["x", "y", "z"]]


def test_string_variable_substitutes_its_quoted_value(sim):
    sim.input.one("variable a string base")
    sim.input.one('variable b string "${a}_$(2*3) it\'s"')
    assert sim.variable.retrieve("b") == "base_6 it's"


@pytest.mark.parametrize("line, message", [
    ("testcmd ${nope}", "Substitution for illegal variable nope"),
    ("testcmd $q", "Substitution for illegal variable q"),
    ("testcmd ${a", "Invalid variable name: missing '}' after '${'"),
    ("testcmd $(1+2", "Invalid immediate variable: missing ')' after '$('"),
    ("testcmd $", "Invalid variable substitution: '$' at end of line"),
    ("testcmd $(1/0)", "Divide by 0 in variable formula"),
    ("testcmd $(1:%q)", "Invalid format '%q' in immediate variable"),
])
def test_substitution_errors(sim, line, message):
    with pytest.raises(DemError) as info:
        sim.input.one(line)
    assert info.value.message == message
    assert info.value.where == ("<string>", 1)
    assert info.value.command == line
    assert CALLS == []


# ---- errors and locations ---------------------------------------------------------

def test_error_location_from_command_in_file(sim):
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd 1\n# comment\n\nfailcmd x &\n  y\ntestcmd never\n")
    err = info.value
    assert err.where == ("in.test", 4)
    assert err.command == "failcmd x   y"
    assert err.line() == "ERROR: boom (in.test:4)"
    assert args_seen() == [["1"]]


def test_error_location_uses_path_as_typed(sim, tmp_path):
    (tmp_path / "sub").mkdir()
    write("sub/in.x", "testcmd ok\nfailcmd\n")
    with pytest.raises(DemError) as info:
        sim.input.file("sub/in.x")
    assert info.value.where == ("sub/in.x", 2)


def test_unknown_command_has_location(sim):
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd 1\nfrobnicate 3\n")
    assert info.value.message == "Unknown command: frobnicate"
    assert info.value.line() == "ERROR: Unknown command: frobnicate (in.test:2)"


def test_one_outside_file_reports_string_location(sim):
    sim.input.one("testcmd a")
    assert CALLS == [(["a"], ("<string>", 1))]
    assert sim.input.where() is None
    with pytest.raises(DemError) as info:
        sim.input.one("failcmd")
    assert info.value.where == ("<string>", 1)


def test_one_inside_file_reports_file_location(sim):
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd a\nrunone 'testcmd b'\nrunone failcmd\n")
    assert CALLS == [(["a"], ("in.test", 1)), (["b"], ("in.test", 2))]
    assert info.value.where == ("in.test", 3)
    assert info.value.command == "failcmd"


def test_missing_script(sim):
    with pytest.raises(DemError) as info:
        sim.input.file("nope.in")
    assert info.value.message == "Cannot open input script nope.in: No such file or directory"
    assert info.value.where is None


# ---- include ---------------------------------------------------------------

def test_include(sim):
    write("in.inner", "testcmd inner1\ntestcmd inner2\n")
    run_script(sim, "testcmd before\ninclude in.inner\ntestcmd after\n")
    assert CALLS == [(["before"], ("in.test", 1)), (["inner1"], ("in.inner", 1)),
                     (["inner2"], ("in.inner", 2)), (["after"], ("in.test", 3))]


def test_error_inside_include_points_at_included_file(sim):
    write("in.inner", "testcmd ok\n\nfailcmd\n")
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd a\ninclude in.inner\n")
    assert info.value.line() == "ERROR: boom (in.inner:3)"


def test_include_missing_file(sim):
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd a\ninclude missing.in\n")
    assert info.value.line() == ("ERROR: Cannot open input script missing.in: "
                                 "No such file or directory (in.test:2)")


def test_include_loop(sim):
    write("in.a", "testcmd a\ninclude in.b\n")
    write("in.b", "testcmd b\ninclude in.a\n")
    with pytest.raises(DemError) as info:
        sim.input.file("in.a")
    assert info.value.message == "Include loop: in.a"
    assert info.value.where == ("in.b", 2)
    assert args_seen() == [["a"], ["b"]]


def test_same_file_may_be_included_twice_in_sequence(sim):
    write("in.inner", "testcmd inner\n")
    run_script(sim, "include in.inner\ninclude in.inner\n")
    assert args_seen() == [["inner"], ["inner"]]


# ---- label / jump / next -------------------------------------------------------

def test_loop_variable_runs_body_three_times(sim):
    run_script(sim, "variable i loop 3\n"
                    "label top\n"
                    "testcmd $i\n"
                    "next i\n"
                    "jump SELF top\n"
                    "testcmd done\n")
    assert args_seen() == [["1"], ["2"], ["3"], ["done"]]
    assert [where[1] for _, where in CALLS] == [3, 3, 3, 6]
    assert not sim.variable.exists("i")


def test_index_variable_loop(sim):
    run_script(sim, "variable f index a b c\n"
                    "label loop\n"
                    "testcmd ${f}\n"
                    "next f\n"
                    "jump in.test loop\n")
    assert args_seen() == [["a"], ["b"], ["c"]]


def test_loop_without_label_reruns_whole_file(sim):
    # the `variable` line is not redefined on re-reading: index variables stick
    run_script(sim, "variable n index 1 2\ntestcmd $n\nnext n\njump SELF\n")
    assert args_seen() == [["1"], ["2"]]


def test_nested_loops(sim):
    run_script(sim, "variable i loop 2\n"
                    "label outer\n"
                    "variable j loop 2\n"
                    "label inner\n"
                    "testcmd $i $j\n"
                    "next j\n"
                    "jump SELF inner\n"
                    "next i\n"
                    "jump SELF outer\n")
    assert args_seen() == [["1", "1"], ["1", "2"], ["2", "1"], ["2", "2"]]


def test_jump_forward_skips_lines_without_substitution(sim):
    run_script(sim, "jump SELF end\n"
                    "testcmd skipped ${undefined}\n"
                    "label other\n"
                    "label end\n"
                    "testcmd after\n")
    assert args_seen() == [["after"]]


def test_jump_inside_include_stays_in_included_file(sim):
    write("in.inner", "variable k loop 2\nlabel again\ntestcmd k$k\nnext k\njump SELF again\n")
    run_script(sim, "testcmd start\ninclude in.inner\ntestcmd end\n")
    assert args_seen() == [["start"], ["k1"], ["k2"], ["end"]]


def test_jump_from_command_run_by_another_command(sim):
    # LAMMPS idiom: if "..." then "jump SELF end"
    run_script(sim, "runone 'jump SELF end'\ntestcmd skipped\nlabel end\ntestcmd after\n")
    assert args_seen() == [["after"]]


def test_jump_to_other_file_replaces_current_one(sim):
    write("in.other", "testcmd other\n")
    run_script(sim, "testcmd first\njump in.other\ntestcmd never\n")
    assert args_seen() == [["first"], ["other"]]


def test_jump_label_not_found(sim):
    with pytest.raises(DemError) as info:
        run_script(sim, "testcmd a\njump SELF nowhere\ntestcmd b\n")
    assert info.value.line() == "ERROR: Label nowhere not found in input script in.test (in.test:2)"
    assert args_seen() == [["a"]]
    run_script(sim, "testcmd fresh\n", name="in.fresh")  # no label search left over
    assert args_seen() == [["a"], ["fresh"]]


def test_jump_outside_file(sim):
    with pytest.raises(DemError, match="jump command used outside an input script"):
        sim.input.one("jump SELF")


def test_cli_var_overrides_script_index(sim):
    sim.variable.set_from_cli("n", ["5"])
    run_script(sim, "variable n index 1\nvariable m index 2\ntestcmd $n $m\n")
    assert args_seen() == [["5", "2"]]


def test_cli_var_with_several_values_drives_a_loop(sim):
    sim.variable.set_from_cli("t", ["0.5", "1.0"])
    run_script(sim, "variable t index 9\nlabel l\ntestcmd $t\nnext t\njump SELF l\n")
    assert args_seen() == [["0.5"], ["1.0"]]


# ---- print / log / echo / quit ---------------------------------------------------

def test_print(sim):
    sim.input.set_echo("none")
    sim.input.one("variable a equal 6/4")
    sim.input.one('print "a is ${a} and $(v_a*2)"')
    sim.input.one("print 'quiet' screen no")
    assert sim.messages == [("a is 1.5 and 3", True, True), ("quiet", False, True)]


def test_print_file_and_append(sim, tmp_path):
    sim.input.one("print first file out.txt")
    sim.input.one('print "second line" append out.txt')
    assert (tmp_path / "out.txt").read_text() == "first\nsecond line\n"
    sim.input.one("print again file out.txt universe yes")
    assert (tmp_path / "out.txt").read_text() == "again\n"


def test_print_file_only_on_rank_zero(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    other = FakeSim(me=1)
    other.input.one("print hello file out.txt")
    assert not (tmp_path / "out.txt").exists()


@pytest.mark.parametrize("line, message", [
    ("print", "Illegal print command: missing text"),
    ("print a b", "Illegal print command: missing value after b"),
    ("print a screen maybe", "Illegal print command: screen must be yes or no"),
    ("print a color red", "Illegal print command: unknown keyword color"),
])
def test_print_errors(sim, line, message):
    with pytest.raises(DemError, match=message):
        sim.input.one(line)


def test_log(sim):
    sim.input.one("log log.run")
    sim.input.one("log log.more append")
    assert sim.logs == [("log.run", False), ("log.more", True)]
    with pytest.raises(DemError, match="Illegal log command"):
        sim.input.one("log a b")


def test_echo_defaults_to_log(sim):
    sim.input.one("variable x index 3")
    sim.input.one("testcmd $x   # comment")
    assert sim.messages == [("variable x index 3", False, True), ("testcmd 3", False, True)]


@pytest.mark.parametrize("mode, screen, log", [("screen", True, False), ("both", True, True)])
def test_echo_modes(sim, mode, screen, log):
    # the echo command itself is still echoed under the old (default) mode
    run_script(sim, f"echo {mode}\ntestcmd a\n")
    assert sim.messages == [("echo " + mode, False, True), ("testcmd a", screen, log)]


def test_echo_none(sim):
    sim.input.one("echo none")
    sim.input.one("testcmd a")
    assert sim.messages == [("echo none", False, True)]
    with pytest.raises(DemError, match="Illegal echo command: loud"):
        sim.input.set_echo("loud")


def test_quit_stops_all_input(sim):
    write("in.inner", "testcmd inner\nquit 3\ntestcmd inner-after\n")
    run_script(sim, "testcmd a\ninclude in.inner\ntestcmd after\n")
    assert args_seen() == [["a"], ["inner"]]
    assert sim.input.stop is True
    assert sim.input.exit_status == 3
    with pytest.raises(DemError, match="Illegal quit command"):
        sim.input.one("quit soon")
