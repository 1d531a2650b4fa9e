"""docs/supported.md is generated from the interpreter's tables and must be current."""

from __future__ import annotations

from pathlib import Path

from pyliggghts.interp.fixes import FIX_STYLES
from pyliggghts.interp.handlers import HANDLERS
from pyliggghts.tools.supported import Entry, names_used, render, supported_page, verdicts

ROOT = Path(__file__).resolve().parents[2]


def test_docs_supported_md_is_current():
    assert (ROOT / "docs" / "supported.md").read_text() == supported_page(ROOT), (
        "docs/supported.md is stale: python -m pyliggghts.tools.supported > docs/supported.md")


def test_every_command_and_fix_style_the_interpreter_takes_is_on_the_page():
    page = supported_page(ROOT)
    for name in [*HANDLERS, *FIX_STYLES]:
        assert f"| `{name}` |" in page, name


def test_verdicts_follow_the_tables_and_the_reference_decks():
    accepted = {"fix": {"gravity", "wall/gran/hertz/history", "viscous"}}
    liggghts = {"fix": {"gravity", "viscous", "move/mesh"}}
    use = {("fix", "gravity"): ["b_case", "a_case"]}
    entries = verdicts(accepted, liggghts, {("fix", "move/mesh"): "not supported yet"}, use)
    assert entries == [Entry("fix", "gravity", "matches 3.8", "a_case, b_case"),
                       Entry("fix", "move/mesh", "refused", "not supported yet"),
                       Entry("fix", "viscous", "runs"),
                       Entry("fix", "wall/gran/hertz/history", "ours")]
    page = render(entries)
    assert "| Fix styles | 1 | 1 | 1 | 1 |" in page
    assert "| `move/mesh` | refused | not supported yet |" in page


def test_a_deck_is_read_for_commands_styles_and_contact_models(tmp_path):
    deck = tmp_path / "in.x"
    deck.write_text("units si\nregion reg block 0 1 0 1 0 1\nfix w all wall/gran model hertz tangential &\n"
                    "  history rolling_friction cdt primitive type 1 zplane 0\n"
                    "pair_style gran model hooke tangential no_history cohesion sjkr\ndump d all custom 1 d id\n")
    used = names_used(deck)
    assert used["command"] == {"units", "region", "fix", "pair_style", "dump"}
    assert used["region"] == {"block"} and used["fix"] == {"wall/gran"} and used["dump"] == {"custom"}
    assert used["normal"] == {"hertz", "hooke"} and used["tangential"] == {"history", "no_history"}
    assert used["rolling"] == {"cdt"} and used["cohesion"] == {"sjkr"} and used["pair_style"] == {"gran"}
