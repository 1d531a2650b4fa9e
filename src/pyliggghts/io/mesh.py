"""Mesh files (provisional ASCII STL reader)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class MeshFileError(Exception):
    def __init__(self, path, line, message):
        super().__init__(f"{path}:{line}: {message}" if line else f"{path}: {message}")
        self.path, self.line = path, line


@dataclass
class MeshFile:
    path: str
    format: str
    triangles: np.ndarray
    line: np.ndarray


def read_mesh_file(path) -> MeshFile:
    try:
        text = open(path).read().splitlines()
    except OSError as exc:
        raise MeshFileError(path, None, exc.strerror) from None
    tris, lines, cur, start = [], [], [], 0
    for no, raw in enumerate(text, 1):
        w = raw.split()
        if not w:
            continue
        if w[0] == "facet":
            cur, start = [], no
        elif w[0] == "vertex":
            cur.append([float(v) for v in w[1:4]])
        elif w[0] == "endfacet":
            tris.append(cur)
            lines.append(start)
    return MeshFile(str(path), "stl-ascii", np.array(tris, float).reshape(-1, 3, 3), np.array(lines, np.int64))
