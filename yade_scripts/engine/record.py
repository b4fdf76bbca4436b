"""The record of a DEM case, and the one way to write it.

One NaN rule everywhere: a non-finite number is written as JSON ``null``
(:func:`clean`), so no ``NaN`` or ``Infinity`` ever reaches a result file. A
record is written atomically (:func:`write_record`: a temporary file in the
same folder, then a rename), so a reader sees the old file or the new one,
never half of one. :func:`failure_record` turns an exception into a record
that keeps the traceback. Pure Python: no yade.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import traceback

__all__ = ["clean", "RecordTypeError", "write_record", "write_jsonl", "read_jsonl", "failure_record", "dumps", "STATUSES"]

#: Every status a record can carry: ok (threshold found), none (no passage below the load cap),
#: failed (a setting refused or an error), unstable (NaN, thrown off, overlap past the bound),
#: cannot-rest (the grain finds no rest position), rotated (it rests, at another inclination), no-pocket (a
#: dropped grain found none), repocketed (a grain tested in place settled into another pocket than its own),
#: no-flow (a grain tested in place on which the flow exerts no force at any load: below the profile or sheltered).
STATUSES = ("ok", "none", "failed", "unstable", "cannot-rest", "rotated", "no-pocket", "repocketed", "no-flow")


class RecordTypeError(TypeError):
    """A value a record cannot hold (the message names the field and the type)."""


def clean(x, field="record"):
    """A copy with every non-finite float replaced by None, and tuples as lists.

    Known: mappings (keys as strings), lists and tuples, str, bool, int, float, None, and numbers that
    convert to float without loss of meaning (numpy and YADE scalars: anything with ``__float__`` that is
    not a container). Anything else is refused with :class:`RecordTypeError` naming the field, so a new
    field of an unexpected type is found where it is made, not written as its ``str()``.

    >>> clean({"a": float("nan"), "b": [1.0, float("inf")], "c": (2, 3)})
    {'a': None, 'b': [1.0, None], 'c': [2, 3]}
    >>> clean({"settled": {"pos": object()}})
    Traceback (most recent call last):
    ...
    yade_scripts.engine.record.RecordTypeError: record field settled.pos: a value of type object cannot be written (known: mapping, list, str, bool, int, float, None, a numeric scalar)
    """
    if isinstance(x, dict):
        return {str(k): clean(v, str(k) if field == "record" else f"{field}.{k}") for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v, f"{field}[{i}]") for i, v in enumerate(x)]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if type(x) in (str, int, bool, float) or x is None:
        return x
    for plain in (str, bool, int, float):  # subclasses (numpy's float64, an IntEnum): the plain value
        if isinstance(x, plain):
            return plain(x)
    if hasattr(x, "__float__") and not hasattr(x, "__len__"):  # numpy scalars, YADE's Real
        if type(x).__name__ in ("bool_", "bool"):
            return bool(x)
        v = float(x)
        if type(x).__name__.startswith(("int", "uint")) and v.is_integer():
            return int(v)
        return v if math.isfinite(v) else None
    raise RecordTypeError(f"record field {field}: a value of type {type(x).__name__} cannot be written (known: mapping, "
                          "list, str, bool, int, float, None, a numeric scalar)")


#: The statuses whose record carries a threshold: the grain passed, at the pose asked (ok) or at the one
#: it settled in (rotated; a grain tested in place: repocketed, in the pocket it settled in). Every other
#: status has none (none, failed, unstable, cannot-rest, no-pocket, no-flow).
WITH_THRESHOLD = ("ok", "rotated", "repocketed")


def threshold_of(record):
    """The threshold a record gives, or None: the one rule every table, study and command reads it by.

    >>> threshold_of({"status": "rotated", "tau_star_c": 0.04}), threshold_of({"status": "none", "tau_star_c": None})
    (0.04, None)
    """
    return record.get("tau_star_c") if record.get("status") in WITH_THRESHOLD else None


def check_output_file(path, option):
    """Refuse, before any run, a record path that cannot be written as a file: a folder, a missing or
    non-folder parent, or a place this user cannot write (ValueError naming ``option``)."""
    path = str(path)
    if os.path.isdir(path):
        raise ValueError(f"{option} {path} is a folder; give a file name")
    parent = os.path.dirname(path) or "."
    if not os.path.exists(parent):
        raise ValueError(f"{option} {path}: the folder {parent} does not exist")
    if not os.path.isdir(parent):
        raise ValueError(f"{option} {path}: {parent} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise ValueError(f"{option} {path}: this user cannot write there")


def dumps(record, indent=None) -> str:
    """JSON text of a record under the NaN rule (never ``NaN`` in the output)."""
    return json.dumps(clean(record), indent=indent, allow_nan=False)


def write_record(path, record, indent=1):
    """Write one record as JSON, atomically (temporary file in the same folder, then rename)."""
    _atomic_write(path, dumps(record, indent=indent) + "\n")


def write_jsonl(path, records):
    """Write records as JSON lines, atomically."""
    _atomic_write(path, "".join(dumps(r) + "\n" for r in records))


def read_jsonl(path):
    """Records of a JSON-lines file."""
    with open(path, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def _atomic_write(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".part", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as open() would make it (mkstemp makes 0600)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


#: The repository's root as tracebacks spell it: records name the project's files relative to it, so
#: a committed record does not carry the path of the machine that wrote it.
_ROOT_PREFIX = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))) + os.sep


def failure_record(exc, status="failed", **fields):
    """A record of a case that raised: status, reason (type and message) and the traceback (the
    project's files relative to the repository)."""
    text = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
    return {"status": status, "reason": f"{type(exc).__name__}: {exc}", "traceback": text.replace(_ROOT_PREFIX, ""),
            "tau_star_c": None, "mode": "none", **fields}
