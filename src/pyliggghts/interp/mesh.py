"""`fix mesh/surface` (and `mesh/surface/planar`): a triangle mesh read from a file, placed by
its keywords in the order written, checked as LIGGGHTS 3.8 checks it; `system.meshes[ID]`.
"""

from __future__ import annotations

import math

import numpy as np

from pyliggghts.deck.errors import DeckError
from pyliggghts.walls.mesh_fixes import MeshLoads, MeshSurfaceFix
from pyliggghts.geometry.mesh import (DEFAULT_CURVATURE, DEFAULT_PRECISION, MAX_NEIGHBOURS, TriMesh,
                                      accepted_triangles, build_topology, conveyor_velocity, outside_fixed_box,
                                      refresh_geometry, rotating_surface_velocity)
from pyliggghts.interp.words import _float, _int
from pyliggghts.interp.liggghts_restart import claim_mesh

MESH_STYLES = ("mesh/surface", "mesh/surface/planar", "mesh/surface/stress", "mesh/surface/stress/servo")
SERVO = "mesh/surface/stress/servo"


def _error(cmd, fid: str, style: str, message: str, span=None):
    return DeckError.at(span or cmd.span, f"Fix {style} (id {fid}): {message}")


def _read(sim, cmd, fid, style, word):
    from pyliggghts.io.mesh import MeshFileError, read_mesh_file

    path = sim._path(word.text)
    try:
        return read_mesh_file(path)
    except MeshFileError as exc:
        raise _error(cmd, fid, style, f"cannot read mesh file: {exc}", word.span) from None


def fix_mesh_surface(sim, cmd, fid, group):
    style = cmd.args[2].text
    words = cmd.args[3:]
    if not words or words[0].text not in ("file", "fix"):
        raise _error(cmd, fid, style, "expecting keyword 'file' or 'fix'")
    if words[0].text == "fix":
        raise DeckError.at(words[0].span, f"not supported yet: fix {style} fix (a mesh from another fix)")
    if len(words) < 2:
        raise _error(cmd, fid, style, "expecting a file name after 'file'", words[0].span)
    file_word = words[1]
    k = 2
    wall_type = None
    precision = DEFAULT_PRECISION
    heal = False

    def need(count, what):
        if k + count >= len(words):
            raise _error(cmd, fid, style, f"not enough arguments for '{what}'", words[k].span)

    # keywords before the mesh is read
    while k < len(words):
        key = words[k].text
        if key == "type":
            need(1, key)
            wall_type = _int(words[k + 1], "mesh type")
            if wall_type < 1:
                raise _error(cmd, fid, style, "'type' > 0 required", words[k + 1].span)
            k += 2
        elif key == "verbose":
            need(1, key)
            if words[k + 1].text not in ("yes", "no"):
                raise _error(cmd, fid, style, "expecing 'yes' or 'no' for 'verbose'", words[k + 1].span)
            k += 2
        elif key == "heal":
            need(1, key)
            if words[k + 1].text not in ("auto_remove_duplicates", "no"):
                raise _error(cmd, fid, style, "expecing 'auto_remove_duplicates' or 'no' for 'heal'",
                             words[k + 1].span)
            heal = words[k + 1].text == "auto_remove_duplicates"
            k += 2
        elif key == "precision":
            need(1, key)
            precision = _float(sim, words[k + 1], "precision")
            if not 0.0 <= precision <= 0.001:
                raise _error(cmd, fid, style, "0 < precision < 0.001 required", words[k + 1].span)
            k += 2
        elif key in ("region", "min_feature_length", "element_exclusion_list"):
            raise DeckError.at(words[k].span, f"not supported yet: fix {style} {key}")
        else:
            break
    if wall_type is None:
        raise _error(cmd, fid, style, "expecting keyword 'type'")
    if wall_type > sim.system.n_types:
        raise DeckError.at(cmd.span, "Please increase the number of atom types in the 'create_box' command to "
                                     "match the number of atom types you use in the simulation",
                           f"fix {fid} uses type {wall_type}, the box has {sim.system.n_types}")
    source = _read(sim, cmd, fid, style, file_word)
    keep = accepted_triangles(source.triangles, precision, heal)
    mesh = TriMesh(source.triangles[keep], source.line[keep], precision=precision)
    # placement keywords, each applied when read
    while k < len(words):
        key = words[k].text
        if key == "move":
            need(3, key)
            d = tuple(_float(sim, w, "move") for w in words[k + 1:k + 4])
            _transform().move_mesh(mesh, d)
            k += 4
        elif key == "rotate":
            if k + 6 >= len(words):
                raise _error(cmd, fid, style, "not enough arguments", words[k].span)
            if words[k + 1].text != "axis":
                raise _error(cmd, fid, style, "expecting keyword 'axis' after keyword 'rotate'", words[k + 1].span)
            if words[k + 5].text != "angle":
                raise _error(cmd, fid, style, "expecting keyword 'angle' after axis definition", words[k + 5].span)
            axis = tuple(_float(sim, w, "rotation axis") for w in words[k + 2:k + 5])
            angle = _float(sim, words[k + 6], "rotation angle")
            try:
                _transform().rotate_mesh(mesh, axis, angle)
            except ValueError as exc:  # an axis shorter than 1e-5
                raise _error(cmd, fid, style, str(exc), words[k + 1].span) from None
            k += 7
        elif key == "scale":
            need(1, key)
            _transform().scale_mesh(mesh, _float(sim, words[k + 1], "scale"))
            k += 2
        elif key in ("temperature", "mass_temperature"):
            raise DeckError.at(words[k].span, f"not supported yet: fix {style} {key}")
        else:
            break
    curvature = DEFAULT_CURVATURE
    tolerant = False
    surface_velocity = surface_rotation = None
    while k < len(words):
        key = words[k].text
        if key == "surface_vel":
            if k + 3 >= len(words):
                raise _error(cmd, fid, style, "not enough arguments", words[k].span)
            if any(w.text.startswith("v_") for w in words[k + 1:k + 4]):
                raise DeckError.at(words[k].span, f"not supported yet: fix {style} surface_vel with variables")
            surface_velocity = tuple(_float(sim, w, "surface velocity") for w in words[k + 1:k + 4])
            k += 4
        elif key == "curvature":
            need(1, key)
            degrees = _float(sim, words[k + 1], "curvature")
            if degrees <= 0.0 or degrees > 60:
                raise _error(cmd, fid, style, "0° < curvature < 60° required", words[k + 1].span)
            curvature = math.cos(degrees * math.pi / 180.0)
            k += 2
        elif key == "curvature_tolerant":
            need(1, key)
            if words[k + 1].text not in ("yes", "no"):
                raise _error(cmd, fid, style, "expecting 'yes' or 'no' after 'curvature_tolerant'",
                             words[k + 1].span)
            tolerant = words[k + 1].text == "yes"
            k += 2
        elif key == "surface_ang_vel":
            if k + 10 >= len(words):
                raise _error(cmd, fid, style, "not enough arguments", words[k].span)
            w = words[k + 1:k + 11]
            if w[0].text != "origin":
                raise _error(cmd, fid, style, "expecting keyword 'origin' after 'rotation'", w[0].span)
            if w[4].text != "axis":
                raise _error(cmd, fid, style, "expecting keyword 'axis' after definition of 'origin'", w[4].span)
            if w[8].text != "omega":
                raise _error(cmd, fid, style, "expecting keyword 'omega' after definition of 'axis'", w[8].span)
            if w[9].text.startswith("v_"):
                raise DeckError.at(w[9].span, f"not supported yet: fix {style} surface_ang_vel with a variable")
            origin = tuple(_float(sim, x, "origin") for x in w[1:4])
            axis = tuple(_float(sim, x, "axis") for x in w[5:8])
            if math.sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]) < 1e-15:
                raise _error(cmd, fid, style, "'axis' vector must me non-zero", w[5].span)
            surface_rotation = (origin, axis, _float(sim, w[9], "omega"))
            k += 11
        elif key == "extrude_planar":
            raise DeckError.at(words[k].span, f"not supported yet: fix {style} {key}")
        elif style == "mesh/surface":
            raise _error(cmd, fid, style, f"unknown keyword or wrong keyword order: {key}", words[k].span)
        else:
            break
    loads = servo = None
    if style in ("mesh/surface/stress", SERVO):
        loads, k = _stress_keywords(sim, cmd, fid, style, words, k, mesh.n, style == SERVO)
    if style == SERVO:
        if not loads.stress:
            raise _error(cmd, fid, style, "stress = 'on' required")
        servo = _servo_keywords(sim, cmd, fid, style, words, k)
        loads.reference_point = tuple(servo.xcm.tolist()) if servo.xcm is not None else loads.reference_point
    if surface_velocity is not None and surface_rotation is not None:
        raise _error(cmd, fid, style, "cannot use 'surface_vel' and 'surface_ang_vel' together")
    # set when the fix is made, from the normals as placed (3.8 recomputes them only at a run)
    if surface_velocity is not None:
        mesh.node_velocity[:] = conveyor_velocity(mesh, surface_velocity)
        mesh.has_velocity = True
    elif surface_rotation is not None:
        mesh.node_velocity[:] = rotating_surface_velocity(mesh, *surface_rotation)
        mesh.has_velocity = True
    mesh.curvature = curvature
    _set_up(cmd, fid, style, mesh, sim.system.domain, tolerant, file_word.text)
    sim.system.meshes[fid] = mesh
    if sim.foreign_restart is not None:
        claim_mesh(sim, fid, style, file_word.text, mesh.nodes, cmd.span)
    if servo is not None:
        from pyliggghts.interp.move_mesh import DeckVariables
        from pyliggghts.walls.servo import MeshServoFix

        mesh.has_velocity = True  # the node velocities exist (zero) from the fix's creation on
        return MeshServoFix(fid, group, wall_type - 1, surface_velocity, loads, style, surface_rotation,
                            servo=servo, variables=DeckVariables(sim, fid))
    return MeshSurfaceFix(fid, group, wall_type - 1, surface_velocity, loads, style, surface_rotation)


def _stress_keywords(sim, cmd, fid, style, words, k, n, more=False) -> tuple[MeshLoads, int]:
    """`reference_point x y z`, `stress on|off`, `wear finnie|off` of mesh/surface/stress;
    `more`: other keywords (the servo's) may follow."""
    point, stress, wear = (0.0, 0.0, 0.0), True, False
    while k < len(words):
        key = words[k].text
        if key == "reference_point":
            if k + 3 >= len(words):
                raise _error(cmd, fid, style, "not enough arguments", words[k].span)
            point = tuple(_float(sim, w, "reference point") for w in words[k + 1:k + 4])
            k += 4
        elif key in ("stress", "wear"):
            if k + 1 >= len(words):
                raise _error(cmd, fid, style, "not enough arguments", words[k].span)
            value = words[k + 1].text
            choices = ("on", "off") if key == "stress" else ("finnie", "off")
            if value not in choices:
                raise _error(cmd, fid, style, f"expecting '{choices[0]}' or 'off' as {key} argument",
                             words[k + 1].span)
            if key == "stress":
                stress = value == "on"
            else:
                wear = value == "finnie"
            k += 2
        elif more:
            break
        else:
            raise _error(cmd, fid, style, f"unknown keyword or wrong keyword order: {key}", words[k].span)
    return MeshLoads(n, point, stress, wear), k


def _servo_keywords(sim, cmd, fid, style, words, k):
    """The servo's keywords, in any order, after the stress keywords; 3.8's checks of the
    settings (made when it starts a run) are made here, where the deck line is known."""
    from pyliggghts.interp.move_mesh import _numeric
    from pyliggghts.walls.servo import FORCE, TORQUE, ServoControl, unit3

    s = ServoControl()
    counts = {"com": 3, "ctrlPV": 1, "vel_max": 1, "target_val": 1, "axis": 3, "kp": 1, "ki": 1, "kd": 1,
              "mode": 1, "ratio": 1}
    while k < len(words):
        key = words[k].text
        if key not in counts:
            break
        if k + counts[key] >= len(words):
            what = f" for '{key}'" if key in ("com", "ctrlPV", "vel_max", "target_val", "axis") else ""
            raise _error(cmd, fid, style, f"not enough arguments{what}", words[k].span)
        args = words[k + 1:k + 1 + counts[key]]
        if key == "com":
            s.xcm = np.array([_numeric(w) for w in args])
        elif key == "ctrlPV":
            if args[0].text not in (FORCE, TORQUE):
                raise _error(cmd, fid, style, "only 'force', 'torque' are valid arguments for ctrlPV", args[0].span)
            s.ctrl = args[0].text
        elif key == "vel_max":
            s.vel_max = _numeric(args[0])
            if s.vel_max <= 0.0:
                raise _error(cmd, fid, style, "vel_max > 0 required", args[0].span)
        elif key == "target_val":
            if args[0].text.startswith("v_"):
                s.target_name = args[0].text[2:]
            else:
                s.set_point = -_numeric(args[0])  # the particles push against the wall
                s.target_name = None
                if s.set_point == 0.0:
                    raise _error(cmd, fid, style, "'target_val' (desired force/torque) has to be != 0.0",
                                 args[0].span)
        elif key == "axis":
            s.axis = unit3([_numeric(w) for w in args])
        elif key in ("kp", "ki", "kd"):
            setattr(s, key, _numeric(args[0]))
        elif key == "mode":
            if args[0].text != "auto":
                raise _error(cmd, fid, style, "mode supports only auto", args[0].span)
            s.auto = True
        elif key == "ratio":
            s.ratio = _numeric(args[0])
        k += 1 + counts[key]
    if k < len(words):
        raise _error(cmd, fid, style, f"unknown keyword or wrong keyword order: {words[k].text}", words[k].span)
    # 3.8: at the fix's creation (the move it registers), then at the run's init
    if s.ctrl is None:
        raise _error(cmd, fid, style, "Bad registration of upcoming move.")
    if s.xcm is None:
        raise _error(cmd, fid, style, "please define 'com' for the mesh")
    if s.target_name is None and s.set_point == 0.0:
        raise _error(cmd, fid, style, "please define 'set_point' for the mesh")
    if s.vel_max == 0.0:
        raise _error(cmd, fid, style, "please define 'vel_max' for the mesh")
    if s.auto:
        if s.ratio == 0.0:
            raise _error(cmd, fid, style, "please define 'ratio' for the mesh, since you use the auto mode")
    else:
        if s.kp < 0.0 or s.ki < 0.0 or s.kd < 0.0:
            raise _error(cmd, fid, style, "kp, ki, and kd >= 0 required.")
        if s.kp == 0.0 and s.ki == 0.0 and s.kd == 0.0:
            raise _error(cmd, fid, style, "kp, ki, and kd are zero. Please set a valid configuration")
    return s


def _transform():
    from pyliggghts.geometry import mesh_transform

    return mesh_transform


def _set_up(cmd, fid, style, mesh: TriMesh, domain, tolerant: bool, file_name: str) -> None:
    """3.8's first setup of a mesh: the triangles must lie in the box, the topology and the
    quality checks (duplicates, neighbours, slivers)."""
    if mesh.n == 0:
        raise _error(cmd, fid, style, f"the mesh file '{file_name}' has no triangles")
    if not np.isfinite(mesh.nodes).all():
        raise _error(cmd, fid, style, f"the mesh file '{file_name}' has non-finite coordinates")
    refresh_geometry(mesh)
    outside = outside_fixed_box(mesh, domain)
    if outside.any():
        raise _error(cmd, fid, style,
                     f"Mesh (id {fid}): {int(outside.sum())} mesh elements have been lost / left the domain. "
                     "Please use 'boundary m m m' or scale/translate/rotate the mesh or change its dynamics "
                     f"(first outside: line {int(mesh.line[np.argmax(outside)])} of {file_name})")
    duplicates, too_many = build_topology(mesh)
    if duplicates:
        j, i = mesh.duplicate_pairs[0]
        raise _error(cmd, fid, style, f"Mesh {fid}: elements {j} and {i} (lines {mesh.line[j]} and {mesh.line[i]}) "
                                      "are duplicate. Bad mesh, cannot continue. You can try re-running with "
                                      "'heal auto_remove_duplicates'")
    # −cos of the angle at each node: e_k · e_{k−1}
    angle_dots = np.stack([-(mesh.edge_vec[:, k] * mesh.edge_vec[:, (k + 2) % 3]).sum(axis=1) for k in range(3)],
                          axis=1)
    if not tolerant and (angle_dots > mesh.curvature).any():
        t = int(np.argmax((angle_dots > mesh.curvature).any(axis=1)))
        raise _error(cmd, fid, style, f"The minumum angle of mesh element {t} (line {mesh.line[t]}) is lower than "
                                      "the specified curvature. Bad mesh, cannot continue. You can try setting "
                                      "'curvature' to 1e-5 or lower or use 'curvature_tolerant yes'")
    if too_many:
        raise _error(cmd, fid, style, f"{too_many} mesh elements have more than {MAX_NEIGHBOURS} neighbors. "
                                      "Bad mesh, cannot continue")


def fix_massflow_mesh(sim, cmd, fid, group):
    from pyliggghts.output.log import OutputFileError
    from pyliggghts.output.massflow import MassflowFile
    from pyliggghts.walls.massflow import MassflowMeshFix

    style = "massflow/mesh"
    words = cmd.args[3:]
    side = (0.0, 0.0, 0.0)
    mesh_id = None
    once = write_time = inside_out = False
    outlet = None
    file_spec = None
    k = 0

    def need(count, message="Illegal keyword entry"):
        if k + count >= len(words):
            raise _error(cmd, fid, style, message, words[k].span)

    while k < len(words):
        key = words[k].text
        if key == "vec_side":
            need(3, "not enough arguments for 'vec_side'")
            side = tuple(_float(sim, w, "vec_side") for w in words[k + 1:k + 4])
            if math.sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]) == 0.0:
                raise _error(cmd, fid, style, "vec_side > 0 required", words[k].span)
            k += 4
        elif key == "mesh":
            need(1, "not enough arguments for 'insert_stream'")
            mesh_id = words[k + 1].text
            if mesh_id not in sim.system.meshes:
                raise _error(cmd, fid, style, "fix mesh ID does not exist", words[k + 1].span)
            k += 2
        elif key == "count":
            need(1, "not enough arguments for 'insert_stream'")
            if words[k + 1].text not in ("once", "multiple"):
                raise _error(cmd, fid, style, "expecting 'once' or 'multiple' after 'count'", words[k + 1].span)
            once = words[k + 1].text == "once"
            k += 2
        elif key == "writeTime":
            write_time = True
            k += 1
        elif key == "point_at_outlet":
            need(3, "not enough arguments for 'point_at_outlet'")
            outlet = tuple(_float(sim, w, "point_at_outlet") for w in words[k + 1:k + 4])
            k += 4
        elif key == "inside_out":
            if outlet is None:
                raise _error(cmd, fid, style, "the setting 'inside_out' has no meaning in case you do not use "
                                              "'point_at_outlet'", words[k].span)
            inside_out = True
            k += 1
        elif key in ("file", "append"):
            need(1)
            file_spec = (words[k + 1], key == "append")
            k += 2
        elif key == "screen":
            need(1)
            if words[k + 1].text not in ("yes", "no"):
                raise DeckError.at(words[k + 1].span, "Illegal fix print command")
            if words[k + 1].text == "yes":
                raise DeckError.at(words[k].span, "not supported yet: fix massflow/mesh screen yes")
            k += 2
        elif key == "delete_atoms":
            need(1)
            if words[k + 1].text not in ("yes", "no"):
                raise DeckError.at(words[k + 1].span, "Illegal delete command")
            if words[k + 1].text == "yes":
                raise DeckError.at(words[k].span, "not supported yet: fix massflow/mesh delete_atoms yes")
            k += 2
        elif key == "sum_property":
            raise DeckError.at(words[k].span, "not supported yet: fix massflow/mesh sum_property")
        else:
            raise _error(cmd, fid, style, "unknown keyword", words[k].span)
    if not once and outlet is not None:
        raise _error(cmd, fid, style, "setting 'point_at_outlet' requires 'count once'")
    if side == (0.0, 0.0, 0.0) and outlet is None:
        raise _error(cmd, fid, style, "expecting keyword 'vec_side'")
    if mesh_id is None:
        raise _error(cmd, fid, style, "expecting keyword 'mesh'")
    mesh = sim.system.meshes[mesh_id]
    n0 = mesh.surface_norm[0]
    if abs(n0[0] * side[0] + n0[1] * side[1] + n0[2] * side[2]) < 1e-6 and outlet is None:
        raise _error(cmd, fid, style, "need to change 'vec_side', it is currently in or to close to the mesh plane")
    if outlet is None and not _is_planar(mesh):
        raise _error(cmd, fid, style, "requires a planar face mass flow measurement or using 'point_at_outlet'")
    stream = None
    if file_spec is not None and sim.dry is None:
        word, append = file_spec
        try:
            stream = MassflowFile(sim._path(word.text), write_time)
            stream.start(append)
        except OutputFileError:
            raise _error(cmd, fid, style, f"Cannot open file {word.text}", word.span) from None
    return MassflowMeshFix(fid, group, mesh_id, side, once, outlet, inside_out, stream)


def _is_planar(mesh: TriMesh) -> bool:
    """All edge neighbours (nearly) parallel, as 3.8's isPlanar asks."""
    for t in range(mesh.n):
        for u in mesh.neigh_faces[t]:
            if u < 0:
                break
            if not abs(float(np.dot(mesh.surface_norm[t], mesh.surface_norm[u]))) > mesh.curvature:
                return False
    return True
