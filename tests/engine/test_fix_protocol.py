"""The fix protocol: hooks called in deck order at their points of the step, a new fix style
as one class plus one table line, and the run state's end of run shared with restart files."""

import io

import numpy as np

from engine_helpers import HERTZ_HISTORY, make_system, sphere_mass
from pyliggghts import run_file
from pyliggghts.engine import loop
from pyliggghts.engine.fix import HOOKS, Fix, FixHooks
from pyliggghts.engine.fixes import FreezeFix, GravityFix, NveSphereFix, WallGranFix
from pyliggghts.interp import fixes as interp_fixes


class _Recorder(Fix):
    """Writes (id, hook, step) into a shared list at every hook; asks for a rebuild at step 2."""

    def __init__(self, fid, calls):
        self.id, self.group, self.calls = fid, "all", calls

    def forces_reneighbor(self, step):
        return step == 2


for _name in HOOKS:
    def _hook(self, system, run, _name=_name):
        self.calls.append((self.id, _name, system.step))
    setattr(_Recorder, _name, _hook)


def test_hooks_run_in_deck_order_at_their_points_of_the_step():
    calls = []
    system = make_system([[0.0, 0.0, 0.0]], 0.004, skin=0.01, sort_every=0, integrate=False)
    system.fixes += [_Recorder("a", calls), _Recorder("b", calls)]
    loop.run(system, 2, on_step=lambda step: calls.append(("output", "on_step", step)))

    def both(hook, step):
        return [("a", hook, step), ("b", hook, step)]

    setup = both("setup", 0) + both("post_neighbor", 0) + both("pre_force", 0) + both("post_force", 0)
    plain = both("initial_integrate", 1) + both("post_integrate", 1) + both("pre_force", 1) + \
        both("post_force", 1) + both("final_integrate", 1) + both("end_of_step", 1)
    # step 2 rebuilds (forces_reneighbor): pre_exchange before the build, post_neighbor after it
    rebuild = both("initial_integrate", 2) + both("post_integrate", 2) + both("pre_exchange", 2) + \
        both("post_neighbor", 2) + both("pre_force", 2) + both("post_force", 2) + both("final_integrate", 2) + \
        both("end_of_step", 2)
    assert calls == (setup + [("output", "on_step", 0)] + plain + [("output", "on_step", 1)] + rebuild
                     + [("output", "on_step", 2)])


def test_only_overridden_hooks_are_called():
    hooks = FixHooks.for_fixes([NveSphereFix("i", "all"), GravityFix("g", "all", 9.81, (0.0, 0.0, -1.0)),
                                FreezeFix("f", "all")])
    assert [f.id for f in hooks.initial_integrate] == [f.id for f in hooks.final_integrate] == ["i"]
    assert [f.id for f in hooks.post_force] == ["g", "f"]
    assert hooks.frozen_groups == ["all"] and not hooks.setup and not hooks.reneighbor


def test_post_force_fixes_act_in_deck_order():
    # gravity then freeze leaves no force; freeze then gravity leaves m·g on the frozen atom
    forces = {}
    for order in (("gravity", "freeze"), ("freeze", "gravity")):
        system = make_system([[0.0, 0.0, 0.0]], 0.004, sort_every=0, integrate=False)
        made = {"gravity": GravityFix("g", "all", 9.81, (0.0, 0.0, -1.0)), "freeze": FreezeFix("f", "all")}
        system.fixes += [made[name] for name in order]
        loop.run(system, 1)
        forces[order] = system.state.f[0].tolist()
    m = sphere_mass(0.004, 2500.0)
    assert forces[("gravity", "freeze")] == [0.0, 0.0, 0.0]
    assert forces[("freeze", "gravity")] == [0.0, 0.0, m * (9.81 * (-1.0 / 1.0))]


class _ConstantForce(Fix):
    """A new fix needs only a class with its hook ..."""

    def __init__(self, fid, group, fx):
        self.id, self.group, self.fx = fid, group, fx

    def post_force(self, system, run):
        in_group = system.group_mask(self.group)
        system.state.f[in_group, 0] += self.fx


def _build_constant_force(sim, cmd, fid, group):
    return _ConstantForce(fid, group, float(cmd.args[3].text))


def test_a_new_fix_style_is_a_class_and_one_table_line(tmp_path, monkeypatch):
    # ... and one line in the table the `fix` command reads
    monkeypatch.setitem(interp_fixes.FIX_STYLES, "force/constant", _build_constant_force)
    deck = """atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region reg block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box
create_box 1 reg
create_atoms 1 single 0.0 0.0 0.0
set atom 1 diameter 0.01 density 2500
fix integr all nve/sphere
fix push all force/constant 0.25
timestep 1e-5
run 3
"""
    (tmp_path / "in.deck").write_text(deck)
    sim = run_file("in.deck", cwd=str(tmp_path), screen=io.StringIO())
    m = sim.system.state.rmass[0]
    # velocity Verlet with a constant force: six half kicks of (dt/2/m)·F
    v = 0.0
    for _ in range(6):
        v += (0.5 * 1e-5 / m) * 0.25
    assert sim.system.state.v[0].tolist() == [v, 0.0, 0.0]
    assert sim.system.state.f[0].tolist() == [0.25, 0.0, 0.0]


def test_restart_copy_mid_run_is_the_end_of_run_state_and_leaves_the_run_alone():
    x = [[0.0, 0.0, -0.0962], [0.0, 0.0, -0.087]]  # the lower sphere 0.2 mm into the floor, sliding
    system = make_system(x, 0.004, [[0.05, 0.0, -0.1], [0.0, 0.0, -0.3]], skin=0.002, sort_every=0)
    system.fixes.append(WallGranFix("floor", "all", HERTZ_HISTORY, ("zplane", -0.1), 0))
    copies = {}

    def on_step(step):
        if step == 20:
            copies["mid"] = system.run_state.for_restart(system.state, in_run=True)
            copies["live_valid"] = system.run_state.valid

    loop.run(system, 20, on_step=on_step)
    mid = copies["mid"]
    live = system.run_state
    assert mid is not live and copies["live_valid"] is False and live.valid
    assert mid.valid and mid.pair_kernel is None and mid.walls["floor"].kernel is None and mid.on_message is None
    # what the end of run kept equals what the mid-run copy kept at the same step
    assert live.list_tags.tolist() == mid.list_tags.tolist() == [1, 2]
    tags, rows = live.wall_store["floor"]
    mid_tags, mid_rows = mid.wall_store["floor"]
    assert tags.tolist() == mid_tags.tolist() and np.array_equal(rows, mid_rows) and np.abs(rows).max() > 0.0
    assert live.walls["floor"].kernel is not None and live.pair_kernel is not None


def test_the_one_fix_style_table_holds_insertion_and_legacy_wall_styles():
    styles = interp_fixes.FIX_STYLES
    for style in ("nve/sphere", "wall/gran", "wall/gran/hertz/history", "wall/gran/hooke", "insert/pack",
                  "insert/rate/region", "particletemplate/sphere", "particledistribution/discrete",
                  "check/timestep/gran", "adapt", "property/global"):
        assert callable(styles[style]), style
    assert "insert/stream" in styles and "insert/stream2" not in styles
