"""Setup commands between runs (delete_atoms, displace_atoms, replicate, change_box, info,
write_dump) and the force/motion fix words: what they leave in the state and the errors they
give. Their trajectories are compared with LIGGGHTS 3.8 by the reference cases
(delete_atoms_*, displace_atoms, replicate, change_box, write_dump, fix_*)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from pyliggghts.checker import analyse
from pyliggghts.deck.errors import DeckError
from pyliggghts.geometry.atom_edits import overlap_deletions, removal_order
from pyliggghts.insert.marsaglia import Marsaglia, coordinate_seed
from pyliggghts.interp.interpreter import run_text

BOX = """units si
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 2 reg
"""


def atoms(*points) -> str:
    return "".join(f"create_atoms 1 single {x} {y} {z} units box\n" for x, y, z in points)


def test_removal_fills_each_slot_with_the_last_atom():
    # slot 0 takes atom 4, slot 2 takes atom 3 (3.8's avec->copy(nlocal-1, i))
    assert removal_order(np.array([True, False, True, False, False])).tolist() == [4, 1, 3]
    assert removal_order(np.array([False, False, True, True])).tolist() == [0, 1]


def test_overlap_keeps_the_partner_of_a_deleted_atom():
    x = np.array([[0.0, 0.0, 0.0], [0.005, 0.0, 0.0], [0.010, 0.0, 0.0]])
    every = np.ones(3, bool)
    dead = overlap_deletions(x, np.array([1, 2, 3]), every, every, 0.006, np.full(3, -0.1), np.full(3, 0.1),
                             np.zeros(3, bool))
    # atom 0 goes (atom 1 is near); atom 1's only live partner is atom 2 → it goes; atom 2 stays
    assert dead.tolist() == [True, True, False]


def test_delete_atoms_region_compresses_the_ids_in_the_new_order():
    deck = BOX + atoms((0, 0, 0), (0.02, 0, 0), (0.04, 0, 0), (0.06, 0, 0)) + \
        "region r block -0.01 0.01 -0.01 0.01 -0.01 0.01 units box\ndelete_atoms region r\n"
    sim = run_text(deck)
    st = sim.system.state
    assert st.tag.tolist() == [1, 2, 3]
    assert st.x[:, 0].tolist() == [0.06, 0.02, 0.04]  # the last atom moved into slot 0


def test_delete_atoms_compress_no_keeps_the_ids():
    deck = BOX + atoms((0, 0, 0), (0.02, 0, 0), (0.04, 0, 0)) + \
        "region r block 0.01 0.03 -0.01 0.01 -0.01 0.01 units box\ndelete_atoms region r compress no\n"
    assert run_text(deck).system.state.tag.tolist() == [1, 3]


def test_marsaglia_and_the_coordinate_hash_are_deterministic():
    a, b = Marsaglia(15485863), Marsaglia(15485863)
    draws = [a.uniform() for _ in range(5)]
    assert draws == [b.uniform() for _ in range(5)] and all(0.0 <= u < 1.0 for u in draws)
    assert coordinate_seed(12345, (0.0, 0.0, 0.0)) == coordinate_seed(12345, (0.0, 0.0, 0.0))
    assert coordinate_seed(12345, (0.0, 0.0, 0.0)) != coordinate_seed(12345, (0.0, 0.0, 1e-9))
    with pytest.raises(ValueError):
        Marsaglia(0)


def test_displace_and_replicate_move_and_copy_the_atoms():
    deck = BOX.replace("boundary f f f", "boundary p p f") + atoms((0.01, 0.02, 0.0)) + \
        "displace_atoms all move 0.001 0.0 0.0\nreplicate 2 1 1 offset 0.2 0.0 0.0\n"
    sim = run_text(deck)
    st = sim.system.state
    assert st.tag.tolist() == [1, 2]
    assert st.x[:, 0].tolist() == [0.01 + 0.001, (0.01 + 0.001) + 1 * 0.2]
    assert sim.system.domain.hi.tolist() == [-0.1 + 2 * 0.2, 0.1, 0.1]


def test_change_box_remap_scales_the_positions():
    deck = BOX + atoms((0.05, 0.0, 0.0)) + "change_box all x final -0.2 0.2 remap\n"
    sim = run_text(deck)
    lam = (1.0 / 0.2) * (0.05 - -0.1)
    assert sim.system.state.x[0, 0] == 0.4 * lam + -0.2


def test_info_prints_the_requested_sections():
    screen = io.StringIO()
    run_text(BOX + "group g region reg\ninfo groups regions\n", screen=screen)
    text = screen.getvalue()
    assert "Group[ 1]: g \n" in text and "Region[  0]: reg,  style = block,  side = in\n" in text
    assert "Fix information" not in text


def test_write_dump_in_a_dry_run_writes_nothing(tmp_path):
    deck = tmp_path / "in.wd"
    deck.write_text(BOX + atoms((0, 0, 0)) + "write_dump all custom snap.txt id x y z modify sort id\n")
    assert not analyse(deck.name, cwd=str(tmp_path)).errors
    assert not (tmp_path / "snap.txt").exists()


@pytest.mark.parametrize("line, message", [
    ("fix f all addforce 1.0 NULL 0.0", "a force component must be a number"),
    ("fix f all setforce 1.0 0.0 0.0 region nowhere", "Region ID for fix setforce does not exist"),
    ("fix f all spring tether 1.0 0 0 0 -1.0", "R0 < 0 for fix spring command"),
    ("fix f all nve/limit relative 0.1", "expecting keyword 'absolute' or 'radius_ratio'"),
    ("fix f all move rotate 0 0 0 0 0 0 1.0", "Zero length rotation vector with fix move"),
    ("fix f all viscous 0.1 scale 3 2.0", "type 3 is not in 1..2"),
    ("fix f all dt/reset 10 1e-5 1e-6 0.01", "needs 0 <= Tmin < Tmax and Xmax > 0"),
    ("delete_atoms porosity reg 0.5 12345", "random seed value is > 10000 and a prime number"),
    ("displace_atoms all rotate 0 0 0 0 0 0 30", "Zero length rotation vector with displace_atoms"),
])
def test_bad_words_stop_at_their_line(line, message):
    with pytest.raises(DeckError) as info:
        run_text(BOX + atoms((0, 0, 0)) + line + "\n")
    d = info.value.diagnostics[0]
    assert message in d.message and d.span.line == BOX.count("\n") + 2
