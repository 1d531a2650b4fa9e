"""The particle file of `fix massflow/mesh ... file F` (one line per counted particle), as
LIGGGHTS 3.8 writes it: `# ID [time] diameter x y z u v w  (ex ey ez, color)`, then
`tag [  time ] d x y z vx vy vz` with `%4.4g` numbers, flushed per line."""

from __future__ import annotations

from pyliggghts.output.log import open_output, write_output


class MassflowFile:
    def __init__(self, path: str, append: bool, write_time: bool):
        self.path = path
        self.write_time = write_time
        self.stream = open_output(path, "a" if append else "w", "massflow file")
        header = "# ID" + (" time " if write_time else "") + " diameter x y z u v w  (ex ey ez, color)\n"
        write_output(self.stream, header, path, "massflow file", 0)

    def write_crossings(self, state, atoms, step: int, dt: float) -> None:
        lines = []
        for i in atoms.tolist():
            x, v = state.x[i], state.v[i]
            line = "%d" % state.tag[i]
            if self.write_time:
                line += "  %4.4g " % (dt * step)
            line += " %4.4g %4.4g %4.4g %4.4g %4.4g %4.4g %4.4g" % (2.0 * state.radius[i], x[0], x[1], x[2],
                                                                   v[0], v[1], v[2])
            lines.append(line + "\n")
        write_output(self.stream, "".join(lines), self.path, "massflow file", step)

    def close(self) -> None:
        self.stream.close()
