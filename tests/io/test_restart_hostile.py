"""Restart files from disk are data: an empty, cut, foreign or edited file is refused with one
line at the read_restart line (no numpy text, no traceback), every array is checked before the
engine sees it (an edited neighbour index would crash the compiled kernels), and files are
written atomically (a failed write leaves no cut file for `read_restart r.*`). Ends with a
bounded hypothesis fuzz of edited restart files."""

from __future__ import annotations

import errno
import io
import json
import os

import numpy as np
import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_file

HEAD = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
neighbor 0.002 bin
neigh_modify delay 0
fix m1 all property/global youngsModulus peratomtype 5.e6 1.e7
fix m2 all property/global poissonsRatio peratomtype 0.45 0.3
fix m3 all property/global coefficientRestitution peratomtypepair 2 0.5 0.7 0.7 0.9
fix m4 all property/global coefficientFriction peratomtypepair 2 0.5 0.3 0.3 0.4
pair_style gran model hertz tangential history
pair_coeff * *
timestep 2e-06
create_atoms 1 single 0 0 0.00499 units box
create_atoms 2 single 0.002694 0.000898 0.01352 units box
create_atoms 1 single 0.0095 0.001 0.00449 units box
set atom 1 diameter 0.01 density 2500
set atom 2 diameter 0.008 density 2000 vx 0.05 vz -0.01
set atom 3 diameter 0.009 density 2500 vx -0.05
fix gravi all gravity 9.81 vector 0.0 0.0 -1.0
fix wall0 all wall/gran model hertz tangential history primitive type 2 zplane 0.0
fix integr all nve/sphere
thermo_modify lost ignore norm no
"""
CONTINUE = "read_restart {name}\nrun 20 pre no\n"


def _deck(tmp_path, text: str, name: str = "in.deck"):
    (tmp_path / name).write_text(text)
    return run_file(name, cwd=str(tmp_path), log_file="none", screen=io.StringIO())


@pytest.fixture(scope="module")
def good(tmp_path_factory) -> bytes:
    tmp = tmp_path_factory.mktemp("good")
    _deck(tmp, HEAD + "run 200\nwrite_restart r.npz\n")
    return (tmp / "r.npz").read_bytes()


def _refused(tmp_path, name: str) -> str:
    with pytest.raises(DeckError) as info:
        _deck(tmp_path, CONTINUE.format(name=name), "in.read")
    text = str(info.value)
    assert "in.read:1" in text and "allow_pickle" not in text and "Traceback" not in text
    return text


def _edited(good: bytes, tmp_path, edit_meta=None, edit_arrays=None, name="edited.npz") -> str:
    with np.load(io.BytesIO(good)) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(arrays.pop("__meta__").tobytes())
    if edit_meta:
        edit_meta(meta)
    if edit_arrays:
        edit_arrays(arrays, meta)
    np.savez(tmp_path / name, __meta__=np.frombuffer(json.dumps(meta).encode(), np.uint8), **arrays)
    return name


def _array_key(meta, *path) -> str:
    node = meta["root"]["system"]["state"]
    for step in path:
        node = node[step]["state"] if isinstance(node.get(step), dict) and "state" in node[step] else node[step]
    return node["__nd__"]


def test_a_good_file_continues(good, tmp_path):
    (tmp_path / "r.npz").write_bytes(good)
    sim = _deck(tmp_path, CONTINUE.format(name="r.npz"), "in.read")
    assert sim.system.step == 220 and sim.system.state.n == 3


def test_empty_cut_and_foreign_files_are_one_line(good, tmp_path):
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "cut.npz").write_bytes(good[: len(good) // 2])
    (tmp_path / "folder.npz").mkdir()
    assert "is empty" in _refused(tmp_path, "empty.npz")
    assert "is neither a pyliggghts restart file nor one of LIGGGHTS 3.8" in _refused(tmp_path, "cut.npz")
    assert "is a folder" in _refused(tmp_path, "folder.npz")


def test_an_edited_neighbour_index_is_refused_before_the_engine(good, tmp_path):
    def far_neighbour(arrays, meta):
        key = _array_key(meta, "run_state", "neighbors")
        arrays[key] = np.full_like(arrays[key], 10**6)
    name = _edited(good, tmp_path, edit_arrays=far_neighbour)
    assert "the neighbour list holds an index outside" in _refused(tmp_path, name)


@pytest.mark.parametrize("what, edit, message", [
    ("atom count", lambda m: m["root"]["system"]["state"]["state"]["state"].update(n=10**9), "rows for"),
    ("atom count type", lambda m: m["root"]["system"]["state"]["state"]["state"].update(n="3"), "not an integer"),
    ("step", lambda m: m["root"]["system"]["state"].update(step=-5), "step"),
    ("timestep", lambda m: m["root"]["system"]["state"].update(dt=float("nan")), "timestep"),
    ("root", lambda m: m["root"].pop("variables"), "contents"),
    ("class", lambda m: m["root"]["system"].update({"__obj__": "os:system"}), "outside pyliggghts"),
    ("reference", lambda m: m["root"]["system"]["state"].update(fixes={"__ref__": 99999}), "damaged"),
])
def test_an_edited_description_is_refused(good, tmp_path, what, edit, message):
    assert message in _refused(tmp_path, _edited(good, tmp_path, edit_meta=edit))


def test_edited_arrays_are_refused(good, tmp_path):
    def wrong_dtype(arrays, meta):
        key = _array_key(meta, "run_state", "first")
        arrays[key] = arrays[key].astype(np.float64)

    def nan_position(arrays, meta):
        x = next(k for k, a in arrays.items() if a.shape == (16, 3) and a.dtype == np.float64)
        arrays[x] = np.full_like(arrays[x], np.nan)
    assert "dtype" in _refused(tmp_path, _edited(good, tmp_path, edit_arrays=wrong_dtype, name="a.npz"))
    assert "inf or nan" in _refused(tmp_path, _edited(good, tmp_path, edit_arrays=nan_position, name="b.npz"))


def test_a_failed_write_leaves_no_file(tmp_path, monkeypatch):
    def full_disk(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(os, "replace", full_disk)
    with pytest.raises(DeckError) as info:
        _deck(tmp_path, HEAD + "run 10\nwrite_restart r.*\n")
    assert "No space left on device" in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.deck"]  # no r.10, no partial file


hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

VALUES = [0, -1, 1, 3, 10**9, 2**63, 0.5, float("nan"), float("inf"), "x", None, True, [], {}, [1, 2]]


def _paths(node, path=()):
    """Every (path, value) of the description's JSON tree."""
    yield path, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, path + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from _paths(v, path + (k,))


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.data())
def test_edited_restart_files_give_a_deck_error_or_run(good, tmp_path, data):
    with np.load(io.BytesIO(good)) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(arrays.pop("__meta__").tobytes())
    for _ in range(data.draw(st.integers(1, 3))):
        if data.draw(st.booleans()):
            leaves = [p for p, v in _paths(meta) if p and not isinstance(v, (dict, list))]
            path = data.draw(st.sampled_from(leaves))
            node = meta
            for step in path[:-1]:
                node = node[step]
            node[path[-1]] = data.draw(st.sampled_from(VALUES))
        else:
            key = data.draw(st.sampled_from(sorted(arrays)))
            a = arrays[key]
            kind = data.draw(st.sampled_from(["value", "shorter", "dtype", "empty"]))
            if kind == "value" and a.size:
                a = a.copy()
                big = np.iinfo(a.dtype).max if a.dtype.kind in "iu" else 1e300
                low = 0 if a.dtype.kind == "u" else -1
                a.flat[data.draw(st.integers(0, a.size - 1))] = data.draw(st.sampled_from([low, big, 0, 2]))
            elif kind == "shorter" and len(a):
                a = a[:-1]
            elif kind == "dtype":
                a = a.astype(data.draw(st.sampled_from([np.float64, np.int32, np.int64, np.uint8])))
            elif kind == "empty":
                a = a[:0]
            arrays[key] = a
    np.savez(tmp_path / "f.npz", __meta__=np.frombuffer(json.dumps(meta).encode(), np.uint8), **arrays)
    try:
        _deck(tmp_path, CONTINUE.format(name="f.npz"), "in.read")
    except DeckError as exc:
        assert "Traceback" not in str(exc)
