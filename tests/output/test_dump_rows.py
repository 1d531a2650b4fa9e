"""The dump and legacy VTK writers print whole tables with one printf: the same text as
printing every value on its own (the writers' earlier, value-by-value form)."""

from __future__ import annotations

import numpy as np
import pytest

from pyliggghts.output import dump, vtk


def _one_by_one(formats, columns, n, integer):
    rows = []
    for i in range(n):
        cells = []
        for fmt, col, is_int in zip(formats, columns, integer):
            v = col[i].item() if hasattr(col[i], "item") else col[i]
            cells.append((fmt + " ") % (int(v) if is_int else float(v)))
        rows.append("".join(cells) + "\n")
    return "".join(rows)


@pytest.mark.parametrize("formats", [("%d", "%d", "%g", "%g", "%g"),
                                     ("%5d", "%x", "%.17g", "%.3e", "%14.8f"),
                                     ("%i", "%o", "%d", "%G", "%5.1f%%")])
@pytest.mark.parametrize("n", [0, 1, 13])
def test_rows_text_prints_as_value_by_value(formats, n):
    rng = np.random.default_rng(n)
    cols = [np.arange(1, n + 1), rng.integers(1, 4, n), rng.normal(size=n) * 1e3,
            rng.normal(size=n) * 1e-20, rng.random(n)]
    integer = [True, True, False, False, False]
    lists = [dump.printf_values(c, i) for c, i in zip(cols, integer)]
    assert dump.rows_text([f + " " for f in formats], lists, n) == _one_by_one(formats, cols, n, integer)


def test_integer_columns_truncate_floats_as_int_does():
    values = np.array([2.7, -2.7, 0.0, 3.0, 1e17])
    assert dump.printf_values(values, True) == [2, -2, 0, 3, 100000000000000000]
    with pytest.raises(ValueError):
        dump.printf_values(np.array([1.0, np.nan]), True)  # as int(nan): the format check's error


@pytest.mark.parametrize("n", [0, 1, 8, 9, 10, 18, 25])
def test_vtk_arrays_break_after_every_ninth_value(n):
    values = list(np.linspace(-1.0, 1.0, n))
    expected = "".join("%.11g " % v + ("\n" if (k + 1) % 9 == 0 else "") for k, v in enumerate(values)) + "\n"
    assert vtk._values_text(values, "%.11g") == expected
