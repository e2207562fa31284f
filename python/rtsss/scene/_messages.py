"""Error messages of the scene reader: :class:`SceneError` and the helpers
that word every message (``<path> = <value> is out of range: expected ...``).

Rule: what a message says and how a value or JSON path is shown belongs
here; nothing that checks a value does.
"""

from __future__ import annotations

import difflib
import json
from typing import Mapping, Sequence

import numpy as np


class SceneError(ValueError):
    """An invalid scene. ``str(err)`` is one message naming the field's JSON
    path and the bad value; ``err.path`` holds the path alone."""

    def __init__(self, message: str, path: str = ""):
        super().__init__(_clip(message, MAX_MESSAGE))
        self.path = _clip(path, MAX_MESSAGE)


# A message is one line a person reads: values are shown to MAX_VALUE characters, whole messages to
# MAX_MESSAGE (a 50 MB string in a scene was once echoed in full).
MAX_VALUE, MAX_MESSAGE = 80, 1000


def _clip(text: str, limit: int = MAX_VALUE) -> str:
    """`text`, or its first `limit` characters and how long it was."""
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


# =================================================================== messages
def _show(v) -> str:
    """Short, JSON-flavoured text for a value in an error message."""
    if isinstance(v, np.ndarray):
        return _show(v.tolist()) if v.ndim <= 1 and v.size <= 4 else f"array of shape {v.shape}"
    if v is None:
        return "null"
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, np.float32):
        return np.format_float_positional(v, trim="-") if np.isfinite(v) else str(float(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))       # as written: 512.0 stays 512.0, so a type error is visible
    if isinstance(v, str):
        return repr(v) if len(v) <= MAX_VALUE else f"{v[:MAX_VALUE]!r}... ({len(v)} characters)"
    if isinstance(v, Mapping):
        return "{...}"
    if isinstance(v, (list, tuple)):
        items = [_show(x) for x in v[:4]] + (["..."] if len(v) > 4 else [])
        return "[" + ", ".join(items) + "]"
    return f"<{type(v).__name__}>"


def _join(path: str, key) -> str:
    """``path.key`` (or ``path["odd key"]`` for keys that are not identifiers)."""
    if isinstance(key, int):
        return f"{path}[{key}]"
    if not key.isidentifier():
        return f"{path}[{json.dumps(_clip(key))}]"
    return f"{path}.{key}" if path else key


def _error(path: str, message: str):
    """Raises SceneError ``'<path>: <message>'``."""
    raise SceneError(f"{path or 'scene'}: {message}", path)


def _invalid(path: str, value, expected: str, *, wrong_type: bool = False):
    """Raises the one value error of rtsss.scene:
    ``'<path> = <value> is out of range: expected <expected>'``, or for a value
    of the wrong kind ``'<path> = <value>: expected <expected>'``."""
    problem = "" if wrong_type else " is out of range"
    raise SceneError(f"{path or 'scene'} = {_show(value)}{problem}: expected {expected}", path)


def _did_you_mean(name, known: Sequence[str]) -> str:
    """``" (did you mean 'x'?)"`` for the closest of `known`, or ``""``."""
    if not isinstance(name, str) or len(name) > MAX_VALUE:   # difflib is quadratic: no hint for a huge name
        return ""
    close = difflib.get_close_matches(name, list(known), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _unknown_name(path: str, what: str, name, known: Sequence[str], *, suggest: bool = True):
    """Raises ``"<path>: unknown <what> 'x' (did you mean 'y'?)"``, or with
    the list of known names when nothing is close (or suggest is False)."""
    hint = _did_you_mean(name, known) if suggest else ""
    known_text = _clip(", ".join(map(str, known)) if known else "none", 4 * MAX_VALUE)
    _error(path, f"unknown {what} {_show(name)}" + (hint or f" (known: {known_text})"))
