"""The one argument parser: every bad word is one DemError naming the command and the argument."""

import pytest

from dem2d.args import Args, integer, number, yes_no
from dem2d.errors import DemError


@pytest.mark.parametrize("word", ["inf", "-inf", "nan", "1e400", "abc", ""])
def test_number_refuses_non_finite_and_garbage(word):
    with pytest.raises(DemError, match=r"Illegal fix gravity command: .*magnitude"):
        number(word, "magnitude", "fix gravity")


def test_number_bounds_and_values():
    assert number("2.5e-3", "dt") == 2.5e-3
    assert number("inf", "cut", finite=False) == float("inf")
    with pytest.raises(DemError, match="must be >= 0"):
        number("-1", "skin", "neighbor", lo=0)
    with pytest.raises(DemError, match="must be > 0"):
        number("0", "dt", "timestep", lo=0, lo_open=True)
    with pytest.raises(DemError, match="must be a number"):
        number("nan", "x", finite=False)


def test_integer_and_yes_no():
    assert integer("12", "N") == 12
    for bad in ("1.5", "1e3", "x"):
        with pytest.raises(DemError, match="expected an integer for N"):
            integer(bad, "N", "run")
    assert yes_no("yes", "mom") is True and yes_no("no", "mom") is False
    with pytest.raises(DemError, match="mom must be yes or no"):
        yes_no("on", "mom", "velocity")


def test_cursor_keyword_loop():
    a = Args(["9.8", "vector", "0", "-1", "0", "extra"], "fix gravity")
    assert a.number("magnitude") == 9.8
    assert a.word("keyword") == "vector"
    assert [a.number("component") for _ in range(3)] == [0.0, -1.0, 0.0]
    with pytest.raises(DemError, match="unexpected argument 'extra'"):
        a.done()
    b = Args(["v_g", "NULL", "1"], "fix wall/gran")
    assert b.number_or_variable("lo") == ("v", "g")
    assert b.number_or_null("hi") is None
    assert b.number_or_variable("x", null=True) == 1.0
    with pytest.raises(DemError, match="missing keyword"):
        b.word("keyword")
    assert Args(["nsq"], "neighbor").choice("style", ("bin", "nsq")) == "nsq"
    with pytest.raises(DemError, match="style must be one of bin, nsq, got 'bin2'"):
        Args(["bin2"], "neighbor").choice("style", ("bin", "nsq"))
