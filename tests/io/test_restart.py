"""write_restart / read_restart: 2N steps equal N + write_restart + (a new Simulation)
read_restart + `run N pre no`, dump frames byte for byte, on the packing tutorial (insert/pack
with two templates, fix adapt growth, six walls, dense contacts with shear history)."""

from __future__ import annotations

import io
import pathlib
import re

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file
from pyliggghts.io import restart as fmt

ROOT = pathlib.Path(__file__).resolve().parents[2]
FORMAT = 'dump_modify d sort id format "%d %d' + " %.17g" * 19 + '"\n'
COLUMNS = "id type mass radius x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz"


def _head() -> str:
    """The packing tutorial up to its growth run, with a text dump instead of the vtk one."""
    text = (ROOT / "inputs/tutorials/packing/in.packing").read_text()
    text = re.sub(r"dump\s+dmp all custom/vtk .*\n", f"dump d all custom 100 dump.DECK {COLUMNS}\n" + FORMAT, text)
    head = text.split("#run\n")[0]
    return head.replace("growts equal 50000", "growts equal 800")


def _run(tmp_path, name: str, text: str):
    (tmp_path / f"in.{name}").write_text(text.replace("DECK", name))
    return run_file(f"in.{name}", cwd=str(tmp_path), log_file=str(tmp_path / f"log.{name}"), screen=io.StringIO())


def _frames(path: pathlib.Path) -> dict[int, str]:
    parts = path.read_text().split("ITEM: TIMESTEP\n")[1:]
    return {int(p.split("\n", 1)[0]): p for p in parts}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("restart")
    head = _head()
    _run(tmp, "full", head + "run 800\n")
    first = _run(tmp, "first", head + "run 400\nwrite_restart restart.*\n")
    second = _run(tmp, "second", "read_restart restart.*\n" + f"dump d all custom 100 dump.DECK {COLUMNS}\n"
                  + FORMAT + "run 400 pre no\n")
    return tmp, first, second


def test_continued_run_equals_uninterrupted(runs):
    tmp, _, second = runs
    full, cont = _frames(tmp / "dump.full"), _frames(tmp / "dump.second")
    assert sorted(cont) == [500, 600, 700, 800]
    for step in cont:
        assert cont[step] == full[step], f"frame {step} differs after the restart"
    # a dense bed: contact histories carried across the restart matter
    eng = second.system.run_state
    assert second.system.state.n > 300
    assert int(np.count_nonzero(eng.touch)) > 100
    assert np.abs(eng.history).max() > 0.0


def test_insertion_after_the_restart_is_the_same(tmp_path):
    """The cohesion tutorial inserts every 3000 steps: a restart at 2001 must carry the
    inserter's schedule and generator so the insertion at 3001 places the same particles."""
    text = (ROOT / "inputs/tutorials/cohesion/in.cohesion").read_text()
    text = re.sub(r"dump\s+dmp all custom/vtk .*\n", f"dump d all custom 500 dump.DECK {COLUMNS}\n" + FORMAT, text)
    head = text.split("#insert particles\n")[0]
    _run(tmp_path, "full", head + "run 3600\n")
    _run(tmp_path, "first", head + "run 2000\nwrite_restart r.npz\n")
    second = _run(tmp_path, "second", "read_restart r.npz\n" + f"dump d all custom 500 dump.DECK {COLUMNS}\n"
                  + FORMAT + "run 1600 pre no\n")
    full, cont = _frames(tmp_path / "dump.full"), _frames(tmp_path / "dump.second")
    assert sorted(cont) == [2500, 3000, 3500]
    for step in cont:
        assert cont[step] == full[step], f"frame {step} differs after the restart"
    assert second.system.state.n == 500  # 250 at step 1, 250 more at 3001 (after the restart)


def test_restart_stores_what_the_deck_set_up(runs):
    tmp, first, second = runs
    a, b = first.system, second.system
    assert a.step == 401 and b.step == 801  # restart at 401, then 400 steps
    assert [f.id for f in b.fixes] == [f.id for f in a.fixes]
    assert b.pair == a.pair and b.dt == a.dt and b.groups == a.groups
    assert np.array_equal(b.materials.values["youngs_modulus"], a.materials.values["youngs_modulus"])
    assert set(second.regions) == {"reg"} and "rad" in second.computes
    assert second.variables.text("growevery", second) == "40"  # variables travel too
    adapt = next(f for f in b.fixes if f.id == "grow")
    assert adapt.sim is second  # the interpreter link is rebuilt, not copied


def test_bad_restart_files_are_deck_errors(tmp_path):
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    np.savez(tmp_path / "plain.npz", x=np.zeros(3))
    for name, message in (("missing.npz", "Cannot open restart file"), ("junk.npz", "is neither a pyliggghts restart file nor one of LIGGGHTS 3.8"),
                          ("plain.npz", "no description"), ("nothing.*", "Found no restart file")):
        with pytest.raises(DeckError) as info:
            _run(tmp_path, "bad", f"read_restart {name}\n")
        assert message in str(info.value) and "in.bad:1" in str(info.value)


def test_read_restart_after_box_and_write_before_box(tmp_path):
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "early", "write_restart r.npz\n")
    assert "before simulation box" in str(info.value)
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "late", "region r block 0 1 0 1 0 1\ncreate_box 1 r\nread_restart r.npz\n")
    assert "after simulation box" in str(info.value)


def test_format_round_trip_and_schema(tmp_path):
    from pyliggghts.config.contact import NormalModel

    shared = np.arange(6.0).reshape(2, 3)
    root = {"a": (1, 2.5, float("inf"), None, "s"), "b": {(1, 2): shared, "k": [shared, NormalModel.HERTZ]},
            "c": np.int32(7)}
    fmt.save(str(tmp_path / "r.npz"), root)
    back = fmt.load(str(tmp_path / "r.npz"))
    assert back["a"] == (1, 2.5, float("inf"), None, "s")
    assert back["b"][(1, 2)] is back["b"]["k"][0]  # one array, referenced twice
    assert np.array_equal(back["b"][(1, 2)], shared) and back["b"]["k"][1] == NormalModel.HERTZ == "hertz"
    assert back["c"] == 7 and back["c"].dtype == np.int32
    with pytest.raises(fmt.RestartError, match=r"cannot store x\['f'\]: a builtins"):
        fmt.save(str(tmp_path / "x.npz"), {"x": {"f": open}})
    with pytest.raises(fmt.RestartError, match="cannot store h: a .*_Holder"):
        fmt.save(str(tmp_path / "x.npz"), {"h": _Holder()})
    bumped = dict(np.load(tmp_path / "r.npz"))
    meta = bumped.pop("__meta__").tobytes().decode().replace(f'"schema": {fmt.SCHEMA}', '"schema": 99')
    np.savez(tmp_path / "old.npz", __meta__=np.frombuffer(meta.encode(), dtype=np.uint8), **bumped)
    with pytest.raises(fmt.RestartError, match="schema 99"):
        fmt.load(str(tmp_path / "old.npz"))


class _Holder:
    """Not a pyliggghts class: refused."""

    def __init__(self):
        self.f = open


# regression decks covering periodic ghosts, rolling-friction and cohesion histories, cylinder
# walls with lost atoms, wall histories, fix freeze, delayed neighbour checks
SPLIT_CASES = ["many_periodic", "many_hertz_sjkr2_epsd2", "many_cylinder_lost", "wall_cdt", "freeze",
               "history_smallskin_delay9_every3"]


@pytest.mark.parametrize("case", SPLIT_CASES)
def test_split_regression_deck_at_half_its_run(case, tmp_path):
    """The deck's last `run N` as N/2 + write_restart, then a new deck: read_restart, the same
    dump, `run N/2 pre no`: every frame after the restart equals the uninterrupted run's."""
    import shutil

    src = next((ROOT / "inputs" / case).glob("in.*"))
    shutil.copytree(src.parent, tmp_path, dirs_exist_ok=True)
    text = src.read_text()
    last = list(re.finditer(r"^run\s+(\d+)\s*$", text, re.M))[-1]
    n = int(last.group(1))
    dump = re.search(r"^dump\s+\S+\s+\S+\s+custom\s+(\d+)\s+(\S+)", text, re.M)
    every, name = int(dump.group(1)), dump.group(2)
    half = (n // 2 // every) * every
    dump_lines = "\n".join(re.findall(r"^dump(?:_modify)?\s.*$", text, re.M))

    def deck(label: str, body: str):
        (tmp_path / f"in.{label}").write_text(body)
        run_file(f"in.{label}", cwd=str(tmp_path), log_file=str(tmp_path / f"log.{label}"), screen=io.StringIO())

    deck("full", text)
    deck("first", (text[: last.start()] + f"run {half}\nwrite_restart r.npz\n").replace(name, name + ".first"))
    deck("second", "read_restart r.npz\n" + dump_lines.replace(name, name + ".second") + f"\nrun {n - half} pre no\n")
    full, cont = _frames(tmp_path / name), _frames(tmp_path / (name + ".second"))
    assert len(cont) >= 3 and min(cont) == half and max(cont) == max(full)
    for step in cont:
        assert cont[step] == full[step], f"{case}: frame {step} differs after the restart at {half}"


def test_periodic_restart_files_continue_exactly(tmp_path):
    """`restart 200 rs` writes rs.<step> during the run, `restart 200 a b` toggles: a restart
    written mid-run continues (`run N pre no`) as the uninterrupted run."""
    head = _head()
    _run(tmp_path, "full", head + "restart 200 rs\nrestart 200 ta tb\nrun 800\n")
    assert sorted(p.name for p in tmp_path.glob("rs.*")) == ["rs.200", "rs.400", "rs.600", "rs.800"]
    assert (tmp_path / "ta").exists() and (tmp_path / "tb").exists()
    second = _run(tmp_path, "second", "read_restart rs.400\n" + f"dump d all custom 100 dump.DECK {COLUMNS}\n"
                  + FORMAT + "run 401 pre no\n")
    assert second.system.step == 801
    full, cont = _frames(tmp_path / "dump.full"), _frames(tmp_path / "dump.second")
    assert sorted(cont) == [400, 500, 600, 700, 800]
    for step in cont:
        assert cont[step] == full[step], f"frame {step} differs after the restart"
    third = _run(tmp_path, "third", "read_restart tb\nrun 0\n")  # tb holds the 4th write, step 800
    assert third.system.step == 800


def test_restart_command_errors(tmp_path):
    with pytest.raises(DeckError) as info:
        _run(tmp_path, "bad", "restart 100\n")
    assert "Illegal restart command" in str(info.value) and "in.bad:1" in str(info.value)
