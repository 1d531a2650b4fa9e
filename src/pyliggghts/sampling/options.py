"""The option words of fix ave/spatial and ave/histo (keyword value ... after the values) and
the creation of a fix's output file with its header, as LIGGGHTS 3.8 reads and opens them."""

from __future__ import annotations

import os
import re

from pyliggghts.deck.errors import DeckError

SPATIAL_ILLEGAL = "Illegal fix ave/spatial command"
HISTO_ILLEGAL = "Illegal fix ave/histo command"


def create_fix_file(dry: bool, path: str, word, header: str, style: str, mode: str = "w") -> None:
    """Create (mode "a": extend) the output file of fix `style` with its header; a dry run
    (--check) creates nothing but sees a file it could not write."""
    problem = f"Cannot open fix {style} file {word.text}"
    if dry:
        folder = os.path.dirname(os.path.abspath(path))
        if not (os.path.isdir(folder) and os.access(folder, os.W_OK)) or os.path.isdir(path):
            raise DeckError.at(word.span, problem)
        return
    try:
        with open(path, mode) as fh:
            fh.write(header)
    except OSError:
        raise DeckError.at(word.span, problem) from None


def _atoi(text: str) -> int:
    """C's atoi: the leading integer of the text, 0 without one."""
    m = re.match(r"\s*[+-]?\d+", text)
    return int(m.group(0)) if m else 0


def _int_word(word, what: str) -> int:
    try:
        return int(word.text)
    except ValueError:
        raise DeckError.at(word.span, f"{what} must be an integer, not '{word.text}'") from None


SPATIAL_KEYWORDS = ("norm", "units", "region", "file", "write_ts", "ave", "overwrite", "title1", "title2", "title3",
                    "std")


def _value_reader(rest, k: int, illegal: str):
    """value(n): the n-th word after keyword rest[k], or 3.8's error that it needs one."""
    def value(n=1):
        if k + n >= len(rest):
            raise DeckError.at(rest[k].span, f"{illegal}: '{rest[k].text}' needs a value")
        return rest[k + n]
    return value


def _chooser(key: str, illegal: str):
    """choose(word, choices): the word if it is one of the choices, else 3.8's error."""
    def choose(word, choices):
        if word.text not in choices:
            raise DeckError.at(word.span, f"{illegal}: {key} must be {' or '.join(choices)}")
        return word.text
    return choose


def spatial_options(rest, regions) -> dict:
    """The keywords after the values of fix ave/spatial (`regions`: the region IDs there are)."""
    opts = {"norm": "all", "units": "box", "region": None, "file": None, "write_ts": True, "ave": "one",
            "nwindow": 0, "overwrite": False, "titles": {}, "std": None}
    k = 0
    while k < len(rest):
        key = rest[k].text

        value = _value_reader(rest, k, SPATIAL_ILLEGAL)
        choose = _chooser(key, SPATIAL_ILLEGAL)

        if key == "norm":
            opts["norm"] = choose(value(), ("all", "sample"))
        elif key == "units":
            opts["units"] = choose(value(), ("box", "lattice", "reduced"))
        elif key == "region":
            word = value()
            if word.text not in regions:
                raise DeckError.at(word.span, "Region ID for fix ave/spatial does not exist")
            opts["region"] = word.text
        elif key == "file":
            opts["file"] = value()
        elif key == "write_ts":
            opts["write_ts"] = choose(value(), ("yes", "no")) == "yes"
        elif key == "ave":
            opts["ave"] = choose(value(), ("one", "running", "window"))
            if opts["ave"] == "window":
                m_word = value(2)
                opts["nwindow"] = _int_word(m_word, "ave window M")
                if opts["nwindow"] <= 0:
                    raise DeckError.at(m_word.span, f"{SPATIAL_ILLEGAL}: window M must be > 0")
                k += 1
        elif key == "overwrite":
            opts["overwrite"] = True
            k += 1
            continue
        elif key in ("title1", "title2", "title3"):
            opts["titles"][key] = value().text
        elif key == "std":  # std N1 N2 file: 3.8 reads the limits with atoi
            if k + 3 >= len(rest):
                raise DeckError.at(rest[k].span, f"{SPATIAL_ILLEGAL}: std needs N1 N2 and a file")
            opts["std"] = (_atoi(rest[k + 1].text), _atoi(rest[k + 2].text), rest[k + 3])
            k += 4
            continue
        else:
            raise DeckError.at(rest[k].span, f"{SPATIAL_ILLEGAL}: unknown keyword or value '{key}' "
                                             f"(values: vx vy vz fx fy fz density/number density/mass c_ID f_ID "
                                             f"v_name; keywords: {', '.join(SPATIAL_KEYWORDS)})")
        k += 2
    return opts


HISTO_KEYWORDS = ("file", "ave", "start", "mode", "beyond", "overwrite", "title1", "title2", "title3")


def histo_options(rest) -> dict:
    """The keywords after the values of fix ave/histo."""
    opts = {"file": None, "ave": "one", "nwindow": 0, "start": 0, "mode": "scalar", "beyond": "ignore",
            "overwrite": False, "titles": {}}
    k = 0
    while k < len(rest):
        key = rest[k].text

        value = _value_reader(rest, k, HISTO_ILLEGAL)
        choose = _chooser(key, HISTO_ILLEGAL)

        if key == "file":
            opts["file"] = value()
        elif key == "ave":
            opts["ave"] = choose(value(), ("one", "running", "window"))
            if opts["ave"] == "window":
                m_word = value(2)
                opts["nwindow"] = _int_word(m_word, "ave window M")
                if opts["nwindow"] <= 0:
                    raise DeckError.at(m_word.span, f"{HISTO_ILLEGAL}: window M must be > 0")
                k += 1
        elif key == "start":
            opts["start"] = _int_word(value(), "ave/histo start")
        elif key == "mode":
            opts["mode"] = choose(value(), ("scalar", "vector"))
        elif key == "beyond":
            opts["beyond"] = choose(value(), ("ignore", "end", "extra"))
        elif key == "overwrite":
            opts["overwrite"] = True
            k += 1
            continue
        elif key in ("title1", "title2", "title3"):
            opts["titles"][key] = value().text
        else:
            raise DeckError.at(rest[k].span, f"{HISTO_ILLEGAL}: unknown keyword or value '{key}' (values: x y z vx vy "
                                             f"vz fx fy fz c_ID f_ID v_name; keywords: {', '.join(HISTO_KEYWORDS)})")
        k += 2
    return opts
