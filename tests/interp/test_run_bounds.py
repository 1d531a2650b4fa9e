"""`run N`: LIGGGHTS 3.8 takes 0 <= N <= 2^31 - 1 and refuses anything larger
("Invalid run command N value"), so `run 2^64` cannot start an endless run."""

from __future__ import annotations

import io

import pytest

from pyliggghts.deck.errors import DeckError
from pyliggghts.interp.interpreter import run_text

HEAD = """units si
atom_style granular
region reg block 0 1 0 1 0 1 units box
create_box 1 reg
"""


@pytest.mark.parametrize("n", ["18446744073709551616", "3000000000", "2147483648", "-1"])
def test_run_beyond_a_32_bit_step_count_is_refused_at_its_word(n, tmp_path):
    with pytest.raises(DeckError) as err:
        run_text(HEAD + f"run {n}\n", cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    (d,) = err.value.diagnostics
    assert d.message.startswith("Invalid run command N value")
    assert (d.span.line, d.span.column) == (5, 5)


def test_run_zero_and_run_upto_still_work(tmp_path):
    sim = run_text(HEAD + "run 0\nrun 3 upto\n", cwd=str(tmp_path), log_file=None, screen=io.StringIO())
    assert sim.system.step == 3
