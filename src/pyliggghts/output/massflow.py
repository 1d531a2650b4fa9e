"""The particle file of `fix massflow/mesh ... file F` (one line per counted particle), as
LIGGGHTS 3.8 writes it: `# ID [time] diameter x y z u v w  (ex ey ez, color)`, then
`tag [  time ] d x y z vx vy vz` with `%4.4g` numbers. The file is opened for each step's
lines and closed again (3.8 flushes each line), so a restart file can hold the writer."""

from __future__ import annotations

from dataclasses import dataclass

from pyliggghts.output.log import open_output, write_output


@dataclass
class MassflowFile:
    path: str
    write_time: bool

    def start(self, append: bool) -> None:
        """Create (or, for `append`, extend) the file with its header line."""
        header = "# ID" + (" time " if self.write_time else "") + " diameter x y z u v w  (ex ey ez, color)\n"
        self._write(header, "a" if append else "w", 0)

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
        self._write("".join(lines), "a", step)

    def _write(self, text: str, mode: str, step: int) -> None:
        stream = open_output(self.path, mode, "massflow file")
        try:
            write_output(stream, text, self.path, "massflow file", step)
        finally:
            stream.close()
