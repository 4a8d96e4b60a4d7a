"""The output of one mlsph-run (docs/output.md): its HDF5 frames, CSV time series, summary and
case text, read on demand."""
import csv
import errno
import json
import os
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping

import h5py
import numpy as np

# NAME_NNNNNN.h5 (a frame); NAME.checkpoint.h5 and NAME.last_good.h5 do not match.
_FRAME = re.compile(r"^(?P<name>.+)_(?P<index>[0-9]+)\.h5$")
# The files that name a run: NAME + suffix.
_SUFFIXES = (".xdmf", ".pvd", "_globals.csv", "_summary.json")


def _not_found(path, what):
    return FileNotFoundError(errno.ENOENT, what, os.fspath(path))


def run_names(directory):
    """The base names (NAME) of the runs whose output is in `directory`, sorted."""
    directory = os.fspath(directory)
    if not os.path.isdir(directory):
        raise _not_found(directory, "no such mlsph output directory")
    names = set()
    for entry in os.listdir(directory):
        if entry.startswith("."):  # the writers' temporary files
            continue
        for suffix in _SUFFIXES:
            if entry.endswith(suffix) and len(entry) > len(suffix):
                names.add(entry[:-len(suffix)])
        m = _FRAME.match(entry)
        if m:
            names.add(m.group("name"))
    return sorted(names)


def load(directory, name=None):
    """The output of the run NAME in `directory`, as a Run. Without `name`, the directory must
    hold the output of exactly one run. FileNotFoundError (naming the path) if the directory does
    not exist or holds no mlsph output (of that name); ValueError if it holds several runs and no
    name is given."""
    directory = os.fspath(directory)
    names = run_names(directory)
    if name is None:
        if not names:
            raise _not_found(directory, "not an mlsph output directory (no NAME_summary.json, "
                                        "NAME_globals.csv, NAME.xdmf or NAME_NNNNNN.h5 in it)")
        if len(names) > 1:
            raise ValueError(f"{directory} holds the output of several runs "
                             f"({', '.join(names)}): pass name=")
        name = names[0]
    elif name not in names:
        found = f" (it holds {', '.join(names)})" if names else ""
        raise _not_found(os.path.join(directory, name + "_*"),
                         f"no output of the run '{name}'{found}")
    return Run(directory, name)


class Fields(Mapping):
    """The fields of a frame by name (/fields/<name>); each value is read from the file when it
    is asked for (a numpy array, n or n x 3), nothing is kept."""

    def __init__(self, frame):
        self._frame = frame
        self._names = None

    def _keys(self):
        if self._names is None:
            with self._frame._open() as f:
                self._names = tuple(f["fields"].keys()) if "fields" in f else ()
        return self._names

    def __getitem__(self, key):
        if key not in self._keys():
            raise KeyError(f"{key!r}: no such field in {self._frame.path} "
                           f"(it has {', '.join(self._keys())})")
        with self._frame._open() as f:
            return f["fields"][key][()]

    def __iter__(self):
        return iter(self._keys())

    def __len__(self):
        return len(self._keys())

    def __contains__(self, key):
        return key in self._keys()


class Frame:
    """One HDF5 frame NAME_NNNNNN.h5: `time` and `step` (its attributes, read once), `points`
    (n x 3, read on each access), `fields` (a Fields mapping), `index` (the frame number NNNNNN)
    and `path`."""

    def __init__(self, path, index):
        self.path = path
        self.index = index
        self._attrs = None
        self.fields = Fields(self)

    def _open(self):
        if not os.path.isfile(self.path):
            raise _not_found(self.path, "the frame file is missing")
        return h5py.File(self.path, "r")

    def _attributes(self):
        if self._attrs is None:
            with self._open() as f:
                self._attrs = (float(f.attrs["time"]), int(f.attrs["step"]))
        return self._attrs

    @property
    def time(self):
        return self._attributes()[0]

    @property
    def step(self):
        return self._attributes()[1]

    @property
    def points(self):
        with self._open() as f:
            return f["points"][()]

    def read(self, *names):
        """`points` and the named fields (all without names) as one dict, in one file opening."""
        with self._open() as f:
            g = f["fields"] if "fields" in f else {}
            d = {"points": f["points"][()]}
            for k in names or list(g):
                if k not in g:
                    raise KeyError(f"{k!r}: no such field in {self.path}")
                d[k] = g[k][()]
        return d

    def __repr__(self):
        return f"<mlsph.Frame {self.index} of {self.path}>"


class Run:
    """The output of the run NAME in `directory` (use load()): `frames`, `series`, `summary`,
    `case_text`. The series and summary are read once, on first use."""

    def __init__(self, directory, name):
        self.directory = directory
        self.name = name
        self._frames = None
        self._series = None
        self._summary = None

    def path(self, suffix):
        """DIR/NAME + suffix, e.g. path('_globals.csv')."""
        return os.path.join(self.directory, self.name + suffix)

    @property
    def frames(self):
        """The HDF5 frames in the order written (frame number, which is time order): those the
        XDMF collection NAME.xdmf lists, or without it every NAME_NNNNNN.h5 in the directory."""
        if self._frames is None:
            xdmf = self.path(".xdmf")
            found = []
            if os.path.isfile(xdmf):
                for grid in ET.parse(xdmf).getroot().iter("Grid"):
                    item = grid.find("Geometry/DataItem")
                    if grid.find("Time") is None or item is None:
                        continue  # the temporal collection itself
                    file = item.text.strip().split(":")[0]
                    m = _FRAME.match(os.path.basename(file))
                    index = int(m.group("index")) if m else len(found)
                    found.append(Frame(os.path.join(self.directory, file), index))
            else:
                for entry in os.listdir(self.directory):
                    m = _FRAME.match(entry)
                    if m and m.group("name") == self.name:
                        found.append(Frame(os.path.join(self.directory, entry),
                                           int(m.group("index"))))
                found.sort(key=lambda fr: fr.index)
            self._frames = tuple(found)
        return self._frames

    @property
    def times(self):
        """The frames' times, a numpy array."""
        return np.array([f.time for f in self.frames], dtype=float)

    def frame_at(self, t):
        """The frame nearest to time t (the first of equally near ones)."""
        if not self.frames:
            raise LookupError(f"{self.path('_*.h5')}: no HDF5 frames")
        return self.frames[int(np.argmin(np.abs(self.times - t)))]

    @property
    def series(self):
        """NAME_globals.csv as a dict of numpy arrays (float64) by column, in the file's order."""
        if self._series is None:
            path = self.path("_globals.csv")
            if not os.path.isfile(path):
                raise _not_found(path, "no time series")
            with open(path, newline="") as f:
                rows = [r for r in csv.reader(f) if r]
            if not rows:
                raise ValueError(f"{path}: empty (no header line)")
            head = rows[0]
            body = np.array(rows[1:], dtype=float).reshape(len(rows) - 1, len(head))
            self._series = {h: body[:, i] for i, h in enumerate(head)}
        return self._series

    @property
    def summary(self):
        """NAME_summary.json as a dict."""
        if self._summary is None:
            path = self.path("_summary.json")
            if not os.path.isfile(path):
                raise _not_found(path, "no summary")
            with open(path) as f:
                self._summary = json.load(f)
        return self._summary

    @property
    def case_text(self):
        """The text of the case file the run was started from, or None. mlsph-run does not copy
        the case file into the output directory; its text is stored in the checkpoint
        (/case/text of NAME.checkpoint.h5, else NAME.last_good.h5), so a run without a
        checkpoint has None."""
        for suffix in (".checkpoint.h5", ".last_good.h5"):
            path = self.path(suffix)
            if os.path.isfile(path):
                with h5py.File(path, "r") as f:
                    if "case/text" in f:
                        v = f["case/text"][()]
                        return v.decode("utf-8") if isinstance(v, bytes) else str(v)
        return None

    def __repr__(self):
        return f"<mlsph.Run {self.name} in {self.directory}>"
