"""`pyliggghts plot`: names that tell two inputs apart, `--columns`, `--overlay`, `--labels`."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from pyliggghts.viz.difference import distinct_names

REFS = Path(__file__).resolve().parents[2] / "reference_outputs"
LOG = REFS / "tutorial_cohesion" / "log.liggghts"  # the real program's: Step Atoms KinEng rke Volume


def two_logs(tmp_path: Path) -> tuple[str, str]:
    """The reference log and a copy whose kinetic energy is 10 % higher, both named log.liggghts."""
    (tmp_path / "ref").mkdir()
    (tmp_path / "ours").mkdir()
    a = tmp_path / "ref" / "log.liggghts"
    shutil.copy(LOG, a)
    lines = LOG.read_text().splitlines(keepends=True)
    out = []
    for line in lines:
        words = line.split()
        if len(words) == 5 and all(w.replace(".", "").replace("e", "").replace("-", "").replace("+", "").isdigit()
                                   for w in words):
            words[2] = repr(1.1 * float(words[2]))
            line = " ".join(words) + "\n"
        out.append(line)
    b = tmp_path / "ours" / "log.liggghts"
    b.write_text("".join(out))
    return str(a), str(b)


def test_distinct_names_keep_as_much_of_the_paths_as_tells_them_apart():
    assert distinct_names("/x/ref/log.liggghts", "/x/ours/log.liggghts") == ("ref/log.liggghts", "ours/log.liggghts")
    assert distinct_names("/a/b/c/log", "/a/d/c/log") == ("b/c/log", "d/c/log")
    assert distinct_names("run/dump.a", "run/dump.b") == ("run/dump.a", "run/dump.b")


@pytest.fixture
def captured(monkeypatch):
    pytest.importorskip("matplotlib")
    import pyliggghts.viz.difference as difference

    seen = {}
    real = difference.plot_series

    def spy(steps, series, out, **kw):
        seen.update(series=series, **kw)
        return real(steps, series, out, **kw)

    monkeypatch.setattr(difference, "plot_series", spy)
    return seen


def test_difference_plot_titles_name_both_inputs_and_columns_choose(tmp_path, captured):
    from pyliggghts.tools.plot_cli import plot_main

    a, b = two_logs(tmp_path)
    out = tmp_path / "diff.png"
    assert plot_main([a, b, "-o", str(out)]) == 0 and out.stat().st_size > 1000
    assert captured["title"] == "logs: A = ref/log.liggghts  vs  B = ours/log.liggghts"
    assert set(captured["series"]) == {"Atoms", "KinEng", "rke", "Volume"}
    assert captured["series"]["KinEng"].max() == pytest.approx(0.1 / 1.1, rel=1e-6)
    assert captured["series"]["rke"].max() == 0.0
    assert plot_main([a, b, "-o", str(out), "--columns", "KinEng", "--labels", "LIGGGHTS", "pyliggghts"]) == 0
    assert list(captured["series"]) == ["KinEng"]
    assert captured["title"] == "logs: A = LIGGGHTS  vs  B = pyliggghts"


def test_overlay_draws_both_logs_with_their_names_in_every_legend(tmp_path):
    pytest.importorskip("matplotlib")
    from pyliggghts.io.dump import read_log
    from pyliggghts.tools.plot_cli import plot_main
    from pyliggghts.viz.thermo import overlay_figure, thermo_series

    a, b = two_logs(tmp_path)
    out = tmp_path / "overlay.png"
    assert plot_main([a, b, "--overlay", "-o", str(out), "--columns", "Volume"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"
    fig = overlay_figure([("A = ref", *thermo_series(read_log(a), a)), ("B = ours", *thermo_series(read_log(b), b))],
                         columns=["Volume"], title="t")
    legends = [[t.get_text() for t in ax.get_legend().get_texts()] for ax in fig.axes]
    assert legends == [["kinetic: A = ref", "rke (rotational): A = ref", "kinetic: B = ours", "rke (rotational): B = ours"],
                       ["Atoms: A = ref", "Atoms: B = ours"], ["Volume: A = ref", "Volume: B = ours"]]
    energy = fig.axes[0].lines
    assert energy[0].get_color() == energy[1].get_color() != energy[2].get_color()
    assert plot_main([a, b, "--overlay", "-o", str(out), "--columns", "Nope"]) == 2
    assert plot_main([a, b, "--labels", "only-one"]) == 2
