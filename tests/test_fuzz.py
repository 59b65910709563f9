"""Fuzzing the readers: random and mutated scripts and data files either run
or stop with a DemError (one clean ERROR line) — never another exception."""

import os

import pytest
from mpi4py import MPI

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from scenes import ROOT  # noqa: E402,F401
from dem2d import styles  # noqa: E402,F401
from dem2d.errors import DemError  # noqa: E402
from dem2d.simulation import Simulation  # noqa: E402
from test_errors import GOOD_DATA  # noqa: E402

SCRIPT = """units lj
dimension 2
atom_style line
boundary p p p
read_data {data}
pair_style line/lj 2.5
pair_coeff * * 1 1 1 1 2.5
neighbor 0.3 bin
fix 1 all nve/line
variable a equal 2*step+1
thermo_style custom step temp pe v_a
thermo 1
run 2
"""

WORDS = ["units", "lj", "run", "-1", "1e400", "nan", "inf", "${a}", "$(1/0)", "v_a",
         "pair_coeff", "*", "fix", "all", "&", "'", '"', "#", "include", "jump",
         "label", "SELF", "variable", "equal", "0", "-0.5", "1:3", "<>", "NULL",
         "thermo_style", "custom", "c_x[2]", "dump", "velocity", "create", "group"]


def mutate(text, edits):
    """Apply (position, action, payload) edits to a text, line-wise or char-wise."""
    lines = text.split("\n")
    for pos, action, payload in edits:
        k = pos % max(len(lines), 1)
        if action == "drop":
            lines.pop(k)
        elif action == "dup":
            lines.insert(k, lines[k])
        elif action == "word":
            words = lines[k].split()
            words.insert(pos % (len(words) + 1), payload)
            lines[k] = " ".join(words)
        elif action == "replace":
            words = lines[k].split()
            if words:
                words[pos % len(words)] = payload
            lines[k] = " ".join(words)
        elif action == "chars":
            line = lines[k]
            i = pos % (len(line) + 1)
            lines[k] = line[:i] + payload + line[i:]
        if not lines:
            lines = [""]
    return "\n".join(lines)


edit = st.tuples(st.integers(0, 10 ** 6),
                 st.sampled_from(["drop", "dup", "word", "replace", "chars"]),
                 st.one_of(st.sampled_from(WORDS),
                           st.text(alphabet="0123456789.-+eE#&$'\" \tx", max_size=6)))


def run_in_process(tmp, script, data):
    with open(os.path.join(tmp, "data.f"), "w") as fh:
        fh.write(data)
    with open(os.path.join(tmp, "in.f"), "w") as fh:
        fh.write(script.replace("{data}", os.path.join(tmp, "data.f")))
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    try:
        sim.input.file(os.path.join(tmp, "in.f"))
    except DemError as err:
        assert err.line().startswith("ERROR: ") and "\n" not in err.message
    finally:
        sim.close()


@settings(max_examples=600, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(edit, max_size=4), st.lists(edit, max_size=4))
def test_mutated_script_and_data(tmp_path, script_edits, data_edits):
    run_in_process(str(tmp_path), mutate(SCRIPT, script_edits),
                   mutate(GOOD_DATA, data_edits))


@settings(max_examples=60, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.lists(st.sampled_from(WORDS), min_size=1, max_size=5), max_size=6))
def test_random_command_soup(tmp_path, lines):
    script = "\n".join(" ".join(words) for words in lines)
    run_in_process(str(tmp_path), script, GOOD_DATA)


def test_unmutated_base_scene_runs_to_the_end(tmp_path):
    """The fuzzer mutates a scene that is valid and reaches `run`."""
    with open(tmp_path / "data.f", "w") as fh:
        fh.write(GOOD_DATA)
    sim = Simulation(world=MPI.COMM_SELF, screen=None, logname=None)
    for line in SCRIPT.replace("{data}", str(tmp_path / "data.f")).splitlines():
        sim.input.one(line)
    assert sim.update.ntimestep == 2
    sim.close()
