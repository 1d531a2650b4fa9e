"""The README's "Python API" session runs as written (a doctest, from the repository root)."""

import doctest
import os
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_readme_python_api_example(monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python API"):]
    example = section[section.index("```python") + len("```python"): section.index("```\n", section.index("```python") + 9)]
    monkeypatch.chdir(ROOT)
    before = sorted(os.listdir(ROOT / "inputs" / "hertz_headon"))
    test = doctest.DocTestParser().get_doctest(example, {}, "README.md", str(ROOT / "README.md"), 0)
    assert len(test.examples) >= 10
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.failures == 0
    assert sorted(os.listdir(ROOT / "inputs" / "hertz_headon")) == before  # no output left in inputs/
