"""`thermo`, `thermo_style`, `thermo_modify`, `dump`, `dump_modify`, `undump`: the settings, and
the values of thermo keywords and dump columns at the current step.
"""

from __future__ import annotations

import time

import numpy as np

from pyliggghts.deck.commands import Word
from pyliggghts.deck.errors import DeckError, Diagnostic, did_you_mean
from pyliggghts.engine.multisphere import find_clumps
from pyliggghts.interp.state import ThermoKe
from pyliggghts.variables import UNKNOWN, VariableError
from pyliggghts.interp.vocabulary import LIGGGHTS_NAMES, style_problem, thermo_keyword_problem
from pyliggghts.output import dump as dumpmod
from pyliggghts.output import log as logout
from pyliggghts.output import thermo as thermomod
from pyliggghts.output.local import DumpLocal

from pyliggghts.interp.words import _choice, _group, _int, _need, _word, _yes_no, handler
from pyliggghts.interp.local import dump_local
from pyliggghts.interp.fixes import (PER_ATOM_COMPUTES, VECTOR_LENGTH, compute_scalar_or_vector, compute_vector,
                                     during_run, has_vector, reference_value)


# ---- thermo -------------------------------------------------------------------------------


# keywords 3.8 refuses in a formula outside a run: "This variable thermo keyword cannot be used
# between runs" [obs: each one tried after `run 0`]
RUN_ONLY = frozenset({"cpu", "tpcpu", "spcpu", "cpuremain", "cu", "elapsed", "elaplong"})


# thermo keywords a dry run knows after a run: the step, time and box do not need the atoms
KNOWN_WITHOUT_RUNNING = frozenset("step dt time vol lx ly lz xlo xhi ylo yhi zlo zhi".split())


def dry_reference_value(sim, ref: str, index: int | None, per_atom: bool):
    """c_ID, f_ID, v_name in a formula of a dry run: the reference must exist, as in a run; a
    compute or fix value is UNKNOWN (computing it needs the run)."""
    kind, name = ref[:2], ref[2:]
    if kind == "v_":
        return reference_value(sim, ref, index, per_atom)
    if kind == "f_":
        if any(f.id == name and (hasattr(f, "state_scalar") or hasattr(f, "per_atom")) for f in sim.system.fixes):
            return UNKNOWN
        fix = next((f for f in sim.system.fixes if f.id == name and hasattr(f, "global_array")), None)
        if isinstance(index, tuple) and fix is not None:  # its size is known before the run
            rows, cols = fix.global_array_size()
            if not 1 <= index[0] <= rows or not 1 <= index[1] <= cols:
                raise VariableError(f"Variable formula fix array is accessed out-of-range ('f_{name}[{index[0]}]"
                                    f"[{index[1]}]')")
            return UNKNOWN
        if not any(f.id == name and f.global_vector() is not None for f in sim.system.fixes):
            return reference_value(sim, ref, index, per_atom)  # its error
        return UNKNOWN
    if name not in sim.computes:
        raise VariableError(f"Could not find compute ID '{name}'")
    if index is not None and has_vector(sim.computes[name]) and \
            not 1 <= index <= VECTOR_LENGTH[sim.computes[name].style]:
        raise VariableError(f"Variable formula compute vector is accessed out-of-range ('c_{name}[{index}]')")
    return UNKNOWN


# names 3.8's formulas read as atom vectors; in an equal-style formula they are an error [obs]
# (`radius`, `diameter`, `xu`, `ix`, `angmomx`, ... are "Invalid thermo keyword" there instead)
ATOM_VECTORS = frozenset("id mass type x y z vx vy vz fx fy fz omegax omegay omegaz tqx tqy tqz density r".split())


def keyword_value(sim, name: str):
    """A thermo column's raw value now (ke undivided; None if `name` is not a column keyword)."""
    s = sim.system
    dom = s.domain
    state = s.state
    if name == "step":
        return float(s.step)
    if name == "atoms":
        return float(state.n)
    if name == "dt":
        return s.dt
    if name == "time":
        return sim.atime + (s.step - sim.atimestep) * s.dt
    if name in ("cpu", "elapsed", "elaplong"):
        if name == "cpu":
            return time.perf_counter() - sim.run_started if sim.in_run else 0.0
        return float(s.step - sim.run_bounds_steps[0]) if name == "elapsed" else float(s.step)
    if name in ("tpcpu", "spcpu"):
        return _per_cpu_second(sim, name)
    if name == "ke":
        clumps = find_clumps(s)
        if clumps is not None:  # free spheres, then each body's ½M|vcm|² (3.8's compute ke)
            return (thermomod.group_ke(state.v, state.rmass, clumps.free_mask(state), 1, s.units)
                    + clumps.kinetic_energy(thermomod.MVV2E.get(s.units, 1.0)))
        return thermomod.translational_ke(state.v, state.rmass, s.units)
    if dom is None:
        return None
    if name == "vol":
        L = dom.hi - dom.lo
        return float(L[0] * L[1] * L[2])
    if name in ("lx", "ly", "lz"):
        k = "xyz".index(name[1])
        return float(dom.hi[k] - dom.lo[k])
    if name in ("xlo", "xhi", "ylo", "yhi", "zlo", "zhi"):
        k = "xyz".index(name[0])
        return float(dom.lo[k] if name[1:] == "lo" else dom.hi[k])
    return None


def _per_cpu_second(sim, name: str) -> float:
    """tpcpu (simulated time) or spcpu (steps) per CPU second since the last evaluation; 0 on the
    setup row and when either difference is not positive (LAMMPS's thermo)."""
    if name == "tpcpu":
        now = sim.atime + (sim.system.step - sim.atimestep) * sim.system.dt
    else:
        now = float(sim.system.step)
    first = not sim.in_run
    cpu = 0.0 if first else time.perf_counter() - sim.run_started
    last = sim.thermo_per_cpu
    value = 0.0
    if not first and name in last:
        d_now, d_cpu = now - last[name][0], cpu - last[name][1]
        value = d_now / d_cpu if d_now > 0.0 and d_cpu > 0.0 else 0.0
    sim.thermo_per_cpu = {**last, name: (now, cpu)}
    return value


def thermo_value(sim, name: str):
    """A thermo keyword in a variable formula, as LIGGGHTS 3.8 evaluates it (None if `name` is
    not a thermo keyword of 3.8; VariableError where 3.8 stops with an error).

    `ke` is thermo's: divided by the atom count when the last thermo row was normalised, and
    between runs the value of that row (it needs a run of a thermo_style that has `ke`).
    """
    if sim.system.domain is None:
        raise VariableError("Variable evaluation before simulation box is defined")
    if name in ATOM_VECTORS:
        raise VariableError(f"Atom vector in equal-style variable formula ('{name}')")
    if name not in thermomod.LIGGGHTS_KEYWORDS:
        return None  # temp, pe, press, etotal, ...: "Invalid thermo keyword in variable formula"
    if name in RUN_ONLY and not during_run(sim):
        raise VariableError(f"This variable thermo keyword cannot be used between runs ('{name}')")
    if name == "ke":
        return _formula_ke(sim)
    if sim.dry is not None and sim.dry.atoms_unknown and name not in KNOWN_WITHOUT_RUNNING:
        return UNKNOWN
    value = keyword_value(sim, name) if name in thermomod.HEADERS else None
    if value is None:
        raise VariableError(f"Thermo keyword '{name}' in variable formula is valid in LIGGGHTS 3.8 but "
                            "pyliggghts does not compute it")
    return value


def _formula_ke(sim) -> float:
    style = sim.thermo_style
    cache = sim.thermo_ke
    if sim.dry is not None and "ke" in style.keywords and sim.dry.atoms_unknown:
        return UNKNOWN  # the value of the last run's thermo row
    if "ke" not in style.keywords or (not during_run(sim) and (cache is None or cache.owner is not style)):
        raise VariableError("Thermo keyword in variable requires thermo to use/init ke (a run whose "
                            "thermo_style has the ke keyword)")
    step = sim.system.step
    if not during_run(sim):
        if cache.step != step:
            raise VariableError("Compute used in variable thermo keyword between runs is not current "
                                f"(thermo ke is of step {cache.step}, this is step {step})")
        return cache.value
    raw = keyword_value(sim, "ke")
    if cache is not None and cache.owner is style:
        natoms = cache.natoms  # the normalisation of the last row
    else:
        natoms = sim.system.state.n if style.normalise(sim.system.units) else 0
    value = raw / natoms if natoms > 0 else raw
    sim.thermo_ke = ThermoKe(style, step, value, natoms)
    return value


def _row_text(sim) -> str:
    t = sim.thermo_style
    values = thermo_row(sim)
    # full-precision copy of the row for the Python API (`sim.thermo`)
    sim.thermo_rows.append((sim.run_count - 1, tuple(t.keywords), tuple(values)))
    return thermomod.row_line(t.keywords, values, t.float_format, t.int_format, t.column_formats)


def thermo_row(sim) -> tuple:
    sim.in_thermo_row = True
    try:
        return _thermo_row(sim)
    finally:
        sim.in_thermo_row = False


def _thermo_row(sim) -> tuple:
    style = sim.thermo_style
    natoms = sim.system.state.n
    norm = style.normalise(sim.system.units) and natoms > 0  # no atoms: LIGGGHTS turns norm off
    ke = None
    if "ke" in style.keywords:  # thermo invokes its ke compute before any column (v_ ones too)
        ke = keyword_value(sim, "ke")
        sim.thermo_ke = ThermoKe(style, sim.system.step, ke / natoms if norm else ke, natoms if norm else 0)
    values = []
    for key in style.keywords:
        extensive = key in thermomod.EXTENSIVE
        if key.startswith(("c_", "v_", "f_")):
            base, index = key, None
            if key.endswith("]"):
                base, idx = key[:-1].split("[", 1)
                index = tuple(int(k) for k in idx.split("][")) if "][" in idx else int(idx)
            if base.startswith("c_"):
                comp = sim.computes.get(base[2:])
                if comp is None:
                    raise DeckError.at(sim.current_span, f"Could not find thermo compute ID '{base[2:]}'")
                if index is not None and has_vector(comp):
                    vector, extensive = compute_vector(sim, comp)
                    values.append(vector[index - 1] / natoms if norm and extensive else vector[index - 1])
                    continue
                if comp.style in PER_ATOM_COMPUTES:
                    raise DeckError.at(sim.current_span, f"Thermo compute '{base[2:]}' is per-atom; thermo needs a "
                                                         "global value (reduce it with compute reduce)")
                value, extensive = compute_scalar_or_vector(sim, comp, False)
                value = value if index is None else value[index - 1]
            else:
                value = reference_value(sim, base, index, False)
                fix = next((f for f in sim.system.fixes if f.id == base[2:]), None) if base[0] == "f" else None
                extensive = bool(fix.is_extensive(index)) if hasattr(fix, "is_extensive") else False
        else:
            value = ke if key == "ke" else keyword_value(sim, key)
        if norm and extensive:
            value = value / natoms
        values.append(value)
    return tuple(values)


def _thermo_key_problem(sim, w: Word) -> Diagnostic | None:
    """What is wrong with one `thermo_style custom` word; 3.8 resolves c_ and f_ IDs here."""
    key = w.text
    if key.startswith("v_"):
        var = sim.variables.variables.get(key[2:].split("[")[0])
        if var is not None and var.style == "atom":
            return Diagnostic(w.span, f"Thermo custom variable is not equal-style variable ('{key[2:]}' is atom-style)")
        return None
    if key.startswith(("c_", "f_")):
        name = key[2:].split("[")[0]
        if "][" in key and not (key[0] == "f" and any(f.id == name and hasattr(f, "global_array")
                                                       for f in sim.system.fixes)):
            # 3.8 reads array elements; pyliggghts has the global arrays of fix ave/spatial and ave/histo
            return Diagnostic(w.span, f"not supported yet: array element '{key}' (two indices) in thermo")
        if key[0] == "c" and name not in sim.computes:
            return Diagnostic(w.span, f"Could not find thermo custom compute ID '{name}'"
                                      f"{did_you_mean(name, sim.computes)}",
                              hint="define the compute before thermo_style")
        index = key[2:].partition("[")[2].rstrip("]")
        if key[0] == "c" and index.isdigit() and has_vector(sim.computes[name]) and \
                not 1 <= int(index) <= VECTOR_LENGTH[sim.computes[name].style]:
            return Diagnostic(w.span, "Thermo compute vector is accessed out-of-range")
        fixes = [f.id for f in sim.system.fixes]
        if key[0] == "f" and "][" in key:
            fix = next(f for f in sim.system.fixes if f.id == name)
            rows, cols = fix.global_array_size()
            indices = key[:-1].split("[", 1)[1].split("][") if key.endswith("]") else []
            if len(indices) != 2 or not all(k.isdigit() for k in indices):
                return Diagnostic(w.span, f"Invalid thermo keyword '{key}': f_ID[i][j] needs two positive integers")
            i, j = int(indices[0]), int(indices[1])
            if i > rows or j > cols:
                return Diagnostic(w.span, "Thermo fix array is accessed out-of-range")
        if key[0] == "f" and name not in fixes:
            return Diagnostic(w.span, f"Could not find thermo custom fix ID '{name}'{did_you_mean(name, fixes)}",
                              hint="define the fix before thermo_style")
        return None
    problem = thermo_keyword_problem(key)
    return None if problem is None else Diagnostic(w.span, problem[0], hint=problem[1])


@handler("thermo")
def do_thermo(sim, cmd):
    n = _int(_word(cmd, 0, "thermo N"), "thermo interval")
    if n < 0:
        raise DeckError.at(cmd.args[0].span, "thermo interval must be >= 0")
    sim.thermo_style.every = n


@handler("thermo_style")
def do_thermo_style(sim, cmd):
    style = _choice(_word(cmd, 0, "thermo_style style"), ("one", "multi", "custom"), "thermo style")
    if style == "custom":
        _need(cmd, 2, "thermo_style custom keyword ...")
        problems = [p for p in (_thermo_key_problem(sim, w) for w in cmd.args[1:]) if p is not None]
        if problems:
            raise DeckError(problems)
        keys = tuple(w.text for w in cmd.args[1:])
    else:
        keys = thermomod.DEFAULT_KEYWORDS
    if sim.thermo_style.modified:
        sim.out.both(logout.warning_line("New thermo_style command, previous thermo_modify settings will be lost",
                                         "./src/output.cpp:725"))
    sim.thermo_style = thermomod.Thermo(keywords=keys, every=sim.thermo_style.every, lost=sim.thermo_style.lost)


@handler("thermo_modify")
def do_thermo_modify(sim, cmd):
    args = cmd.args
    k = 0
    while k < len(args):
        if args[k].text not in ("lost", "norm", "flush", "format", "line"):  # 3.8's five
            raise DeckError.at(args[k].span, f"Illegal thermo_modify command: unknown keyword '{args[k].text}' "
                                             f"(LIGGGHTS 3.8 has lost, norm, flush, line, format)")
        key = args[k].text
        value = _word(cmd, k + 1, f"{key} value")
        if key == "lost":
            sim.thermo_style.lost = _choice(value, ("ignore", "warn", "error"), "lost setting")
            sim.system.lost = sim.thermo_style.lost
        elif key == "norm":
            sim.thermo_style.norm = _yes_no(value, "norm")
        elif key == "format":
            fmt = _word(cmd, k + 2, "format int|float|N string")
            if value.text == "float":
                sim.thermo_style.float_format = fmt.text
            elif value.text == "int":
                sim.thermo_style.int_format = fmt.text
            else:
                sim.thermo_style.column_formats[_int(value, "thermo column")] = fmt.text
            k += 3
            continue
        k += 2
    sim.thermo_style.modified = True


# ---- dumps --------------------------------------------------------------------------------


def _columns(cmd) -> tuple[str, ...]:
    """The columns of a dump custom or custom/vtk command (3.8's names; c_/f_/v_ references)."""
    if len(cmd.args) < 6:
        raise DeckError.at(cmd.span, "dump custom needs at least one column")
    return _column_words(cmd.args[5:])


def _column_words(words) -> tuple[str, ...]:
    for w in words:
        if not dumpmod.is_valid_column(w.text) and w.text in LIGGGHTS_NAMES["dump column"]:
            raise DeckError.at(w.span, f"not supported yet: dump column '{w.text}'")
        if not dumpmod.is_valid_column(w.text):
            raise DeckError.at(w.span, f"Invalid attribute '{w.text}' in dump custom command"
                                       f"{did_you_mean(w.text, dumpmod.BUILTIN_COLUMNS)}")
    return tuple(w.text for w in words)


def _dump_custom(sim, cmd, did: str, group: str, every: int):
    return dumpmod.DumpCustom(did, group, every, sim._path(cmd.args[4].text), _columns(cmd),
                              n_types=sim.system.n_types)


def _dump_xyz(sim, cmd, did: str, group: str, every: int):
    """dump ID group xyz N file: nothing after the file name (3.8's dump_xyz.cpp)."""
    if len(cmd.args) != 5:
        raise DeckError.at(cmd.span, "Illegal dump xyz command: dump ID group xyz N file (no columns)")
    name = cmd.args[4]
    if name.text.endswith(".bin") or "%" in name.text:
        raise DeckError.at(name.span, "Invalid dump xyz filename (no binary '.bin' and no per-processor '%' files)")
    if name.text.endswith(".gz"):
        raise DeckError.at(name.span, "not supported yet: gzipped dump xyz files (.gz)")
    return dumpmod.DumpXYZ(did, group, every, sim._path(name.text), n_types=sim.system.n_types)


def _dump_custom_vtk(sim, cmd, did: str, group: str, every: int):
    from pyliggghts.output import vtk as vtkmod

    name = cmd.args[4]
    if "*" not in name.text:
        raise DeckError.at(name.span, "dump custom/vtk needs a '*' in the file name (one file per snapshot)")
    problem = vtkmod.suffix_problem(name.text)
    if problem is not None:
        raise DeckError.at(name.span, problem)
    return vtkmod.DumpCustomVTK(did, group, every, sim._path(name.text), _columns(cmd))


def _dump_custom_vtm(sim, cmd, did: str, group: str, every: int):
    """dump ID group custom/vtm N file.vtm particle_properties columns... [write_pv_config no]
    [write_pvd_file no]: the particles and the box as one multiblock file."""
    from pyliggghts.output import vtk as vtkmod

    name = cmd.args[4]
    if any(getattr(d, "suffix", "") == ".vtm" for d in sim.dumps.values()):
        raise DeckError.at(cmd.span, "Only one dump custom/vtm is allowed")
    if "*" not in name.text:
        raise DeckError.at(name.span, "dump custom/vtm needs a '*' in the file name (one file per snapshot)")
    if not name.text.endswith(".vtm"):
        raise DeckError.at(name.span, "dump custom/vtm writes .vtm files")
    words = cmd.args[5:]
    columns = []
    if not words or words[0].text != "particle_properties":
        where = words[0].span if words else cmd.span
        if words and words[0].text in ("meshes", "local_gran"):
            raise DeckError.at(where, f"not supported yet: dump custom/vtm {words[0].text} (particle_properties "
                                      "only)")
        raise DeckError.at(where, "Unknown keyword in dump custom/vtm")
    k = 1
    while k < len(words) and words[k].text not in ("meshes", "local_gran", "write_pv_config", "write_pvd_file"):
        columns.append(words[k])
        k += 1
    while k < len(words):
        w = words[k]
        if w.text in ("meshes", "local_gran"):
            raise DeckError.at(w.span, f"not supported yet: dump custom/vtm {w.text}")
        if k + 1 >= len(words):
            raise DeckError.at(w.span, f"{w.text} in dump custom/vtm requires one argument")
        value = words[k + 1].text
        if value not in ("yes", "no"):
            raise DeckError.at(words[k + 1].span, f'{w.text} in dump custom/vtm requires either "yes" or "no" '
                                                  "as argument")
        if value == "yes":
            why = " (LIGGGHTS 3.8 crashes writing it)" if w.text == "write_pvd_file" else ""
            raise DeckError.at(words[k + 1].span, f"not supported yet: dump custom/vtm {w.text} yes{why}")
        k += 2
    if not columns:
        raise DeckError.at(words[0].span, "dump custom/vtm particle_properties needs at least one column")
    return vtkmod.DumpCustomVTK(did, group, every, sim._path(name.text), _column_words(columns))


def _mesh_list(sim, ids: tuple[str, ...], did: str):
    """meshes() of a mesh dump: the mesh fixes it was given, in its order, as they are now."""
    def meshes():
        missing = [m for m in ids if m not in sim.system.meshes]
        if missing:
            raise ValueError(f"dump {did}: mesh fix '{missing[0]}' no longer exists")
        return [(m, sim.system.meshes[m]) for m in ids]
    return meshes


def _all_meshes(sim) -> tuple[str, ...]:
    """Every mesh fix now, in creation order (3.8 takes the mesh/surface* fixes in fix order)."""
    return tuple(sim.system.meshes)


def _mesh_loads(sim, mesh_id: str):
    """The measurements of a mesh/surface/stress fix (None for another mesh)."""
    return next((getattr(f, "loads", None) for f in sim.system.fixes if f.id == mesh_id), None)


def _is_fix(sim, name: str) -> bool:
    return any(f.id == name for f in sim.system.fixes)


def _dump_mesh_stl(sim, cmd, did: str, group: str, every: int):
    """dump ID group mesh/stl N file [binary] [region R] [local|ghost|all] [mesh fix IDs]."""
    from pyliggghts.output import mesh as meshmod

    binary, region, ids, part = False, None, [], "local"
    words = cmd.args[5:]
    k = 0
    while k < len(words):
        w = words[k]
        if w.text.startswith("binary"):  # 3.8 compares the first 6 letters only
            binary = True
        elif w.text == "region":
            if k + 1 >= len(words):
                raise DeckError.at(w.span, "Illegal dump mesh/stl command, not enough arguments")
            rid = words[k + 1]
            if rid.text not in sim.regions:
                raise DeckError.at(rid.span, "Illegal dump mesh/stl command, region ID does not exist"
                                             f"{did_you_mean(rid.text, sim.regions)}")
            region = sim.regions[rid.text]
            k += 1
        elif w.text in ("all", "ghost", "local"):
            dom = sim.system.domain
            if w.text != "local" and dom is not None and any(lo == "p" for lo, _ in dom.boundary):
                raise DeckError.at(w.span, f"not supported yet: dump mesh/stl '{w.text}' (the ghost triangles of "
                                           "a periodic box)")
            part = "ghost" if w.text == "ghost" else "local"
        elif w.text in sim.system.meshes:
            ids.append(w.text)
        elif _is_fix(sim, w.text):
            raise DeckError.at(w.span, f"Illegal dump mesh/stl command: fix '{w.text}' is not a mesh fix "
                                       "(LIGGGHTS 3.8 crashes on it)")
        elif w.text in sim.regions:
            raise DeckError.at(w.span, "Illegal dump mesh/stl command, region found, but not of style 'mesh/tet'")
        else:
            raise DeckError.at(w.span, "Illegal dump mesh/stl command, unknown keyword or mesh"
                                       f"{did_you_mean(w.text, list(sim.system.meshes))}")
        k += 1
    if not ids:
        ids = list(_all_meshes(sim))
        if not ids:
            sim.out.both(logout.warning_line("Dump mesh/stl cannot find any fix of type 'mesh/surface' to dump",
                                             "./src/dump_mesh_stl.cpp:157"))
    name = cmd.args[4]
    if "*" not in name.text:
        raise DeckError.at(name.span, "You should use a filename like 'dump*.stl' for the 'mesh/stl' command to "
                                      "produce one file per time-step")
    if name.text.endswith(".gz"):
        raise DeckError.at(name.span, "not supported yet: dump mesh/stl gzipped files (.gz)")
    path = sim._path(name.text.replace("%", "0"))  # one file per processor: there is one, proc 0
    return meshmod.DumpMeshSTL(did, group, every, path, _mesh_list(sim, tuple(ids), did),
                               mesh_ids=tuple(ids), binary=binary, region=region, part=part)


def _dump_mesh_vtk(sim, cmd, did: str, group: str, every: int):
    """dump ID group mesh/vtk N file [output face|interpolate|original] [mesh fix IDs] quantities..."""
    from pyliggghts.output import mesh as meshmod

    mode, ids, props = "face", [], []
    words = cmd.args[5:]
    k = 0
    while k < len(words):
        w = words[k]
        if w.text == "output":
            if k + 1 >= len(words):
                raise DeckError.at(w.span, "Dump mesh/vtk: not enough arguments for 'interpolate'")
            if words[k + 1].text not in meshmod.OUTPUT_MODES:
                raise DeckError.at(words[k + 1].span, "Dump mesh/vtk: wrong argument for 'output'")
            mode = words[k + 1].text
            k += 2
            continue
        if w.text in sim.system.meshes:
            ids.append(w.text)
        else:
            props.append(w)
        k += 1
    if not props:
        raise DeckError.at(cmd.span, "Dump mesh/vtk: No dump quantity selected")
    name = cmd.args[4]
    problem = meshmod.vtk_suffix_problem(name.text, "mesh/vtk")
    if problem is not None:
        raise DeckError.at(name.span, problem)
    if name.text.endswith(".pvtp") and mode != "original":
        raise DeckError.at(name.span, "Parallel writing does not allow interpolation on meshes. It is advised to "
                                      "do this in post-processing")
    if not ids:
        ids = list(_all_meshes(sim))
        if not ids:
            sim.out.both(logout.warning_line("Dump mesh cannot find any fix of type 'mesh/surface' to dump",
                                             "./src/dump_mesh.cpp:160"))
            raise DeckError.at(cmd.span, "No mesh was added to the dump, use either keyword 'all' or one or several "
                                         "mesh ids.")
    held = set()
    for mid in ids:
        scalars, vectors = meshmod.mesh_containers(sim.system.meshes[mid], _mesh_loads(sim, mid))
        held |= set(scalars) | set(vectors)
    known = set(meshmod.VTK_KEYWORDS) | held
    for w in props:  # 3.8 finds this at the run's setup
        if w.text not in known:
            raise DeckError.at(w.span, "Illegal dump mesh/vtk command, unknown keyword or mesh"
                                       f"{did_you_mean(w.text, sorted(known | set(sim.system.meshes)))}")
    keywords = frozenset(w.text for w in props if w.text in meshmod.VTK_KEYWORDS)
    containers = tuple(dict.fromkeys(w.text for w in props if w.text not in meshmod.VTK_KEYWORDS))
    return meshmod.DumpMeshVTK(did, group, every, sim._path(name.text), _mesh_list(sim, tuple(ids), did),
                               mesh_ids=tuple(ids), keywords=keywords, containers=containers, output=mode,
                               loads=lambda mid: _mesh_loads(sim, mid))


# The one dump-style table: style → builder(sim, cmd, id, group, every) -> a writer with due(step),
# write(step, state, domain, mask, extra) and close() (output/dump.py's DumpCustom); each builder
# reads the words after the file name itself.
DUMP_STYLES = {
    "custom": _dump_custom,
    "xyz": _dump_xyz,
    "custom/vtk": _dump_custom_vtk,
    "custom/vtm": _dump_custom_vtm,
    "mesh/stl": _dump_mesh_stl,
    "stl": _dump_mesh_stl,  # 3.8's alias
    "mesh/vtk": _dump_mesh_vtk,
    "mesh/gran/VTK": _dump_mesh_vtk,  # 3.8's alias (chute_wear writes it)
    "local": dump_local,
}


@handler("dump")
def do_dump(sim, cmd):
    _need(cmd, 5, "dump ID group custom N file columns ...")
    did = cmd.args[0].text
    group = _group(sim, cmd.args[1])
    style = cmd.args[2].text
    if style not in DUMP_STYLES:
        raise style_problem("dump", style, cmd.args[2].span, DUMP_STYLES)
    every = _int(cmd.args[3], "dump interval")
    if every <= 0:
        raise DeckError.at(cmd.args[3].span, "Illegal dump command: interval must be > 0")
    if did in sim.dumps:
        raise DeckError.at(cmd.args[0].span, f"Reuse of dump ID '{did}'")
    sim.dumps[did] = DUMP_STYLES[style](sim, cmd, did, group, every)


# dump_modify keywords of every dump (3.8's Dump::modify_params and its sort buffer), those of
# dump custom alone (DumpCustom::modify_param) and the vtk ones; anything else is 3.8's
# "Illegal dump_modify command" (LAMMPS's scale, image, unwrap, precision included)
DUMP_MODIFY_KEYS = ("append", "buffer", "every", "fileper", "first", "flush", "format", "nfile", "pad", "sort")
CUSTOM_MODIFY_KEYS = ("region", "label", "element", "thresh")
VTK_MODIFY_KEYS = ("vtk_legacy", "binary", "compressor")
IMAGE_MODIFY_KEYS = frozenset("acolor adiam amap bcolor bdiam backcolor boxcolor color bitrate framerate".split())
LAMMPS_ONLY_MODIFY = {"scale": "columns xs ys zs (scaled) or x y z", "image": "columns ix iy iz",
                      "unwrap": "columns xu yu zu", "precision": "a format with more digits"}


def _text_dump(dump) -> bool:
    """A dump custom or xyz text file (the dump_modify options that pick and order atoms)."""
    return type(dump) in (dumpmod.DumpCustom, dumpmod.DumpXYZ)


def _modify_key(dump, word) -> str:
    key = word.text
    xyz = isinstance(dump, dumpmod.DumpXYZ)
    if key in DUMP_MODIFY_KEYS or key in VTK_MODIFY_KEYS:
        return key
    if key == "label" and isinstance(dump, DumpLocal):  # the name of its rows' ITEM line
        return key
    if key in CUSTOM_MODIFY_KEYS:
        if _text_dump(dump) and (not xyz or key == "element"):
            return key
        if xyz:
            raise DeckError.at(word.span, f"Illegal dump_modify command: dump xyz has no '{key}' (dump custom "
                                          "has it)")
        raise DeckError.at(word.span, f"not supported yet: dump_modify {key} for this dump style (dump custom "
                                      "has it)")
    if key in LAMMPS_ONLY_MODIFY:
        raise DeckError.at(word.span, f"Illegal dump_modify command: LIGGGHTS 3.8 has no dump_modify '{key}' "
                                      f"(LAMMPS has it; use {LAMMPS_ONLY_MODIFY[key]})")
    if key in IMAGE_MODIFY_KEYS:
        raise DeckError.at(word.span, f"Illegal dump_modify command: '{key}' is a dump image/movie keyword "
                                      "(not supported yet: dump image and movie)")
    known = DUMP_MODIFY_KEYS + (("element",) if xyz else CUSTOM_MODIFY_KEYS) + VTK_MODIFY_KEYS
    raise DeckError.at(word.span, f"Illegal dump_modify command: unknown keyword '{key}'"
                                  f"{did_you_mean(key, known)}")


@handler("dump_modify")
def do_dump_modify(sim, cmd):
    did = _word(cmd, 0, "dump_modify ID keyword value").text
    dump = sim.dumps.get(did)
    if dump is None:
        raise DeckError.at(cmd.args[0].span, f"Could not find dump_modify ID '{did}'{did_you_mean(did, sim.dumps)}")
    args = cmd.args[1:]
    if not args:
        raise DeckError.at(cmd.span, "Illegal dump_modify command")
    k = 0
    while k < len(args):
        key = _modify_key(dump, args[k])
        if k + 1 >= len(args):
            raise DeckError.at(args[k].span, f"dump_modify {key} needs a value")
        value = args[k + 1]
        if key in ("element", "thresh"):
            k += _element_or_thresh(sim, dump, key, args[k:])
            continue
        if key == "sort":
            _sort(dump, value)
        elif key == "format":
            if value.text in ("float", "int", "line") and k + 2 < len(args):
                raise DeckError.at(value.span, "Illegal dump_modify command: LIGGGHTS 3.8 takes one format "
                                               "string for the whole line, e.g. format \"%d %.17g ...\"")
            dump.user_format = None if value.text == "none" else value.text
            try:
                dump.formats()
            except ValueError as exc:
                raise DeckError.at(value.span, str(exc)) from None
        elif key == "first":
            dump.first = _yes_no(value, "first")
        elif key == "every":
            if value.text.startswith("v_"):
                name = value.text[2:]
                if not sim.variables.is_equal_style(name):
                    raise DeckError.at(value.span, f"Variable name '{name}' for dump every does not exist "
                                                   "or is not equal-style")
                dump.every_var, dump.next_step = name, None
            else:
                dump.every = _int(value, "every")
                dump.every_var = None
                if dump.every <= 0:
                    raise DeckError.at(value.span, "Illegal dump_modify command: every must be > 0")
        elif key == "pad":
            dump.pad = _int(value, "pad")
            if dump.pad < 0:
                raise DeckError.at(value.span, "Illegal dump_modify command: pad must be >= 0")
        elif key == "append":
            dump.append = _yes_no(value, "append")
        elif key in ("buffer", "flush"):  # how 3.8 writes, not what: every frame is whole and flushed here
            _yes_no(value, key)
        elif key in ("fileper", "nfile"):  # one processor: one file, the '%' is 0
            if "%" not in getattr(dump, "path", "") and "%" not in cmd.args[0].text:
                raise DeckError.at(args[k].span, f"Cannot use dump_modify {key} without % in dump file name")
            if _int(value, key) <= 0:
                raise DeckError.at(value.span, "Illegal dump_modify command")
        elif key == "region":
            if value.text == "none":
                dump.region = None
            elif value.text not in sim.regions:
                raise DeckError.at(value.span, f"Dump_modify region ID does not exist"
                                               f"{did_you_mean(value.text, sim.regions)}")
            else:
                dump.region = sim.regions[value.text]
        elif key == "label":
            dump.label = value.text
        elif key == "vtk_legacy":  # pyliggghts: legacy .vtk version, 5.1 (VTK 9, as Debian's build) or 4.2
            if not hasattr(dump, "legacy_version"):
                raise DeckError.at(args[k].span, "dump_modify vtk_legacy applies to dump custom/vtk only")
            dump.legacy_version = _choice(value, ("5.1", "4.2"), "legacy VTK version")
            if getattr(dump, "binary", False) and dump.legacy_version != "5.1":
                raise DeckError.at(value.span, "not supported yet: binary legacy .vtk files of version 4.2")
        elif key in ("binary", "compressor"):
            _vtk_encoding(sim, dump, key, value)
        k += 2


def _sort(dump, value) -> None:
    """sort off | id | N | -N (the Nth column, descending when negative)."""
    if value.text == "off":
        dump.sort_id = False
    elif value.text == "id":
        dump.sort_id, dump.sort_column = True, 0
    else:
        column = _int(value, "sort column")
        if column == 0:
            raise DeckError.at(value.span, "Illegal dump_modify command: sort 0 (columns count from 1)")
        if not _text_dump(dump):
            raise DeckError.at(value.span, "not supported yet: dump_modify sort N for this dump style "
                                           "(dump custom and xyz have it; sort id works)")
        if abs(column) > len(dump.columns):
            raise DeckError.at(value.span, f"Illegal dump_modify command: sort column {abs(column)} of a dump "
                                           f"with {len(dump.columns)} columns")
        dump.sort_id, dump.sort_column, dump.sort_descending = True, abs(column), column < 0


def _element_or_thresh(sim, dump, key: str, words) -> int:
    """dump_modify element E1 .. En (one name per type) or thresh attribute op value | none;
    returns the words used."""
    if key == "element":
        n = sim.system.n_types
        if len(words) < n + 1:
            raise DeckError.at(words[0].span, f"Dump modify element names do not match atom types ({n} types)")
        dump.typenames = tuple(w.text for w in words[1: n + 1])
        return n + 1
    if words[1].text == "none":
        dump.thresholds = ()
        return 2
    if len(words) < 4:
        raise DeckError.at(words[0].span, "Illegal dump_modify command: thresh attribute operator value")
    attribute, op, value = words[1], words[2], words[3]
    name = attribute.text
    if name not in THRESH_ATTRIBUTES and not name.startswith(("c_", "f_", "v_")):
        raise DeckError.at(attribute.span, f"Invalid dump_modify threshhold operator: '{name}' is no attribute"
                                           f"{did_you_mean(name, THRESH_ATTRIBUTES)}")
    base = name[2:].split("[")[0]
    if name.startswith("c_") and base not in sim.computes:
        raise DeckError.at(attribute.span, f"Could not find dump modify compute ID{did_you_mean(base, sim.computes)}")
    if name.startswith("f_") and not _is_fix(sim, base):
        raise DeckError.at(attribute.span, "Could not find dump modify fix ID")
    if name.startswith("v_"):
        var = sim.variables.variables.get(name[2:])
        if var is None:
            raise DeckError.at(attribute.span, "Could not find dump modify variable name")
        if var.style != "atom":
            raise DeckError.at(attribute.span, "Dump modify variable is not atom-style variable")
    if op.text not in dumpmod.DROP_UNLESS:
        raise DeckError.at(op.span, "Invalid dump_modify threshhold operator (<, <=, >, >=, ==, !=)")
    dump.thresholds = (*dump.thresholds, (name, op.text, _number(sim, value)))
    return 4


# the dump custom columns 3.8's thresh takes (`element` is a column but no thresh attribute)
THRESH_ATTRIBUTES = tuple(c for c in dumpmod.BUILTIN_COLUMNS if c != "element")


def _number(sim, word) -> float:
    try:
        return float(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"Expected floating point parameter instead of '{word.text}' in input "
                                      "script or data file") from None


def _vtk_encoding(sim, dump, key: str, value) -> None:
    """dump_modify binary yes|no and compressor zlib|lz4|none of a VTK dump."""
    if not hasattr(dump, "binary"):
        raise DeckError.at(value.span, f"dump_modify {key} applies to dump custom/vtk and mesh/vtk only")
    if key == "binary":
        if value.text not in ("yes", "no"):
            raise DeckError.at(value.span, "Illegal dump_modify command [binary]")
        dump.binary = value.text == "yes"
    else:
        if value.text not in ("zlib", "lz4", "none"):
            raise DeckError.at(value.span, "Illegal dump_modify command [compressor]")
        if value.text == "lz4":
            raise DeckError.at(value.span, "not supported yet: dump_modify compressor lz4 (use zlib)")
        if value.text == "zlib" and dump.suffix == ".vtk":
            raise DeckError.at(value.span, "not supported yet: compressor with a legacy .vtk dump (3.8 writes it "
                                           "uncompressed, with a warning per file)")
        dump.compressor = None if value.text == "none" else value.text
        if dump.compressor is not None and not dump.binary:
            sim.out.both(logout.warning_line("Vtk dump will switch to binary writing as compressor is used",
                                             "./src/dump_vtk.cpp:117"))
            dump.binary = True
    if dump.binary and dump.suffix == ".vtk" and dump.legacy_version != "5.1":
        raise DeckError.at(value.span, "not supported yet: binary legacy .vtk files of version 4.2")


@handler("undump")
def do_undump(sim, cmd):
    did = _word(cmd, 0, "undump ID").text
    if did not in sim.dumps:
        raise DeckError.at(cmd.args[0].span, f"Could not find undump ID '{did}'")
    sim.dumps.pop(did).close()


def dump_extra(sim, name: str):
    base, index = name, None
    if name.endswith("]"):
        base, idx = name[:-1].split("[", 1)
        index = int(idx)
    try:
        value = reference_value(sim, base, index, True)
    except VariableError as exc:
        raise DeckError.at(sim.current_span, f"dump column '{name}': {exc}") from None
    value = np.asarray(value, dtype=np.float64)
    if value.ndim == 0:
        return np.full(sim.system.state.n, float(value))
    return value


def write_dumps(sim, setup: bool = False) -> float:
    """Write every dump due at the current step; returns the time spent.

    At a run's setup a dump is written if the step is a multiple of its interval (or it has
    `first yes` and was never written); a `dump_modify every v_name` dump then asks its
    variable for the next step, and again after every frame, as LAMMPS's Output does."""
    t0 = time.perf_counter()
    s = sim.system
    for dump in sim.dumps.values():
        due = dump.due(s.step) if (dump.every_var is None or not setup) else False
        if due or (setup and dump.first and dump.last_step is None):
            try:
                dump.write(s.step, s.state, s.domain, s.group_mask(dump.group), lambda c: dump_extra(sim, c))
            except ValueError as exc:
                raise DeckError.at(sim.current_span, f"dump {dump.id}: {exc}") from None
        if dump.every_var is not None and (setup or due):
            nxt = int(sim.variables.evaluate(dump.every_var, sim))
            if nxt <= s.step:
                raise DeckError.at(sim.current_span, f"Dump every variable returned a bad timestep ({nxt} at "
                                                     f"step {s.step}, dump {dump.id})")
            dump.next_step = nxt
    return time.perf_counter() - t0


@handler("write_dump")
def do_write_dump(sim, cmd):
    """`write_dump group style file args [modify dump_modify-args]`: one snapshot of the current
    step by a dump made for it (ID WRITE_DUMP), then closed."""
    from pyliggghts.deck.commands import Command

    _need(cmd, 3, "write_dump group style file [args] [modify ...]")
    words = list(cmd.args)
    cut = next((k for k, w in enumerate(words) if w.text == "modify"), len(words))
    one = Word("1", words[1].span)
    made = Command("dump", (Word("WRITE_DUMP", cmd.span), words[0], words[1], one, *words[2:cut]), cmd.span)
    group = _group(sim, words[0])
    style = words[1].text
    if style not in DUMP_STYLES:
        raise style_problem("dump", style, words[1].span, DUMP_STYLES)
    _need(made, 5, "write_dump group style file columns ...")
    dump = DUMP_STYLES[style](sim, made, "WRITE_DUMP", group, 1)
    saved = dict(sim.dumps)
    sim.dumps.clear()
    sim.dumps["WRITE_DUMP"] = dump
    try:
        if cut < len(words):
            do_dump_modify(sim, Command("dump_modify", (Word("WRITE_DUMP", cmd.span), *words[cut + 1:]), cmd.span))
        if sim.dry is None:
            s = sim.system
            try:
                dump.write(s.step, s.state, s.domain, s.group_mask(group), lambda c: dump_extra(sim, c))
            except ValueError as exc:
                raise DeckError.at(cmd.span, f"write_dump: {exc}") from None
    finally:
        dump.close()
        sim.dumps.clear()
        sim.dumps.update(saved)


@handler("info")
def do_info(sim, cmd):
    """`info [sections] [out screen|log|append F|overwrite F]`: a report of the deck's objects."""
    from pyliggghts.output import info

    wanted, target, words, k = set(), ("scr", None), cmd.args, 0
    while k < len(words):
        w = words[k].text
        if w[:3] == "out" and k + 1 < len(words) and words[k + 1].text[:3] in ("scr", "log"):
            target, k = (words[k + 1].text[:3], None), k + 2
        elif w[:3] == "out" and k + 2 < len(words) and words[k + 1].text[:3] in ("app", "ove"):
            target, k = (words[k + 1].text[:3], words[k + 2].text), k + 3
        else:
            name = info.section_of(w)
            if name is None:
                sim.out.both(logout.warning_line("Ignoring unknown or incorrect info command flag"))
            wanted |= set(info.SECTIONS) if name == "all" else {name}
            k += 1
    s = sim.system
    elapsed = time.strftime("%H:%M:%S", time.gmtime(time.process_time()))
    data = {"system": {"units": s.units, "atom_style": s.atom_style, "natoms": s.state.n, "ntypes": s.n_types,
                       "pair_style": "gran" if s.pair is not None else "none",
                       "dimension": s.dimension,
                       "box": None if s.domain is None else (s.domain.lo, s.domain.hi, s.domain.boundary)},
            "groups": sorted(s.groups.items(), key=lambda item: item[1]),
            "regions": [(r, type(reg.shape).__name__.lower(), "in" if reg.side_in else "out")
                        for r, reg in sim.regions.items()],
            "computes": [(c.id, c.style, c.group) for c in sim.computes.values()],
            "dumps": [(d.id, getattr(d, "path", ""),
                       {"DumpCustomVTK": "custom/vtk", "DumpXYZ": "xyz"}.get(type(d).__name__, "custom"),
                       d.group, d.every) for d in sim.dumps.values()],
            "fixes": [(f.id, getattr(f, "style", type(f).__name__), f.group) for f in s.fixes],
            "variables": [(v.name, v.style, " ".join(map(str, v.values))) for v in sim.variables.variables.values()],
            "time": (elapsed, elapsed)}
    text = info.info_text(wanted, data)
    if target[0] == "scr":
        sim.out.screen_only(text)
    elif target[0] == "log":
        sim.out.log_only(text)
    elif sim.dry is None:
        with open(sim._path(target[1]), "a" if target[0] == "app" else "w") as fh:
            fh.write(text)
