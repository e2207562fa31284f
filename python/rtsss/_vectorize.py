"""Turns the native kernel table into numpy functions with named, validated
arguments. Each kernel maps a fixed number of float inputs to a fixed number
of float outputs; this module broadcasts numpy arguments against each other,
packs them into the kernel's columns, and unpacks the result."""

from __future__ import annotations

import inspect
from collections import namedtuple
from typing import Callable, Sequence

import numpy as np

from . import _core

_SIGNATURES = _core.kernels()


class Arg:
    """One argument: its name, width (1 scalar, 3 vector/RGB), an optional
    check raising ValueError, an optional converter (e.g. enum names) and an
    optional default."""

    def __init__(self, name: str, width: int = 1, check: Callable | None = None,
                 convert: Callable | None = None, default=inspect.Parameter.empty):
        self.name, self.width, self.check, self.convert, self.default = name, width, check, convert, default


# ------------------------------------------------------------------ checks
def _fmt(v) -> str:
    """Shortest text that round-trips v in its own precision (float32 stays short)."""
    v = v if isinstance(v, np.floating) else float(v)
    return np.format_float_positional(v, trim="-") if np.isfinite(v) else str(float(v))


def _first_bad(name: str, a: np.ndarray, bad: np.ndarray, expected: str):
    if np.any(bad):
        idx = np.argwhere(bad)[0]
        where = f"[{', '.join(str(int(i)) for i in idx)}]" if a.ndim else ""
        raise ValueError(f"{name}{where} = {_fmt(a[tuple(idx)])} is out of range: expected {expected}")


def finite(name, a):
    _first_bad(name, a, ~np.isfinite(a), "a finite number")


def positive(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a > 0)), "finite, > 0")


def nonnegative(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a >= 0)), "finite, >= 0")


def positive_or_inf(name, a):
    _first_bad(name, a, ~(a > 0) | np.isnan(a), "> 0 (inf allowed)")


def nonnegative_or_inf(name, a):
    _first_bad(name, a, ~(a >= 0) | np.isnan(a), ">= 0 (inf allowed)")


def unit_interval(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a >= 0) & (a <= 1)), "finite, in [0, 1]")


def open_unit_interval(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a > 0) & (a < 1)), "finite, in (0, 1)")


def anisotropy(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a > -1) & (a < 1)), "finite, in (-1, 1)")


def ior_range(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a >= 1) & (a <= 3)), "finite, in [1, 3]")


def cosine(name, a):
    _first_bad(name, a, ~(np.isfinite(a) & (a >= -1) & (a <= 1)), "finite, in [-1, 1]")


def enum(name: str, values: dict) -> Callable:
    """Converter accepting the names in `values` (or their integer codes)."""

    def convert(v):
        if isinstance(v, str):
            if v not in values:
                raise ValueError(f"{name} = {v!r} is not one of {', '.join(map(repr, values))}")
            return values[v]
        a = np.asarray(v)
        if not np.all(np.isin(a, list(values.values()))):
            raise ValueError(f"{name} = {v!r} is not one of {', '.join(map(repr, values))}")
        return a

    return convert


def boolean(v):
    return np.asarray(v, dtype=bool).astype(np.float32)


# ------------------------------------------------------------------ packing
def pack(kernel: str, args: Sequence[Arg], values: Sequence) -> tuple[np.ndarray, tuple]:
    arrays = []
    for spec, v in zip(args, values):
        if spec.convert is not None:
            v = spec.convert(v)
        a = np.asarray(v, dtype=np.float64)
        if spec.width > 1:
            if a.ndim == 0 or a.shape[-1] != spec.width:
                raise ValueError(f"{spec.name}: expected a trailing dimension of {spec.width}, got shape {a.shape}")
        if spec.check is not None:
            spec.check(spec.name, a)
        arrays.append(a)
    shapes = [a.shape[:-1] if s.width > 1 else a.shape for s, a in zip(args, arrays)]
    try:
        batch = np.broadcast_shapes(*shapes)
    except ValueError:
        raise ValueError(f"{kernel}: argument shapes do not broadcast: "
                         + ", ".join(f"{s.name}{a.shape}" for s, a in zip(args, arrays))) from None
    n = int(np.prod(batch, dtype=np.int64))
    cols = [np.broadcast_to(a, batch + ((s.width,) if s.width > 1 else ())).reshape(n, s.width)
            for s, a in zip(args, arrays)]
    x = np.ascontiguousarray(np.concatenate(cols, axis=1) if cols else np.zeros((n, 0)), dtype=np.float32)
    return x, batch


def unpack(y: np.ndarray, batch: tuple, outputs: Sequence[tuple[str, int]], ints: Sequence[str] = ()):
    res, k = [], 0
    for name, w in outputs:
        part = y[:, k:k + w]
        k += w
        part = part.reshape(batch + ((w,) if w > 1 else ()))
        if name in ints:
            part = part.astype(np.int64)
        elif name in ("valid", "reflected"):
            part = part != 0
        res.append(part)
    return res


def make(kernel: str, args: Sequence[Arg], outputs: Sequence[tuple[str, int]], doc: str,
         ints: Sequence[str] = (), pre: Callable | None = None) -> Callable:
    """Builds the numpy function for `kernel`. `outputs` names the result
    columns; one output returns an array, several a named tuple. `pre`, if
    given, validates the bound argument values as a whole (e.g. a material)."""
    n_in, n_out = _SIGNATURES[kernel]
    width_in = sum(a.width for a in args)
    width_out = sum(w for _, w in outputs)
    if (width_in, width_out) != (n_in, n_out):
        raise RuntimeError(f"binding table mismatch for {kernel}: {width_in, width_out} != {n_in, n_out}")
    result_type = namedtuple(kernel + "_result", [o for o, _ in outputs]) if len(outputs) > 1 else None
    # Python parameter order: required arguments first (in column order), then
    # those with defaults, so that a kernel's columns can keep their layout.
    ordered = [a for a in args if a.default is inspect.Parameter.empty] + \
              [a for a in args if a.default is not inspect.Parameter.empty]
    params = [inspect.Parameter(a.name, inspect.Parameter.POSITIONAL_OR_KEYWORD, default=a.default) for a in ordered]
    signature = inspect.Signature(params)

    def fn(*a, **kw):
        bound = signature.bind(*a, **kw)
        bound.apply_defaults()
        if pre is not None:
            pre(bound.arguments)
        values = [bound.arguments[a.name] for a in args]
        x, batch = pack(kernel, args, values)
        y = _core.call(kernel, x)
        parts = unpack(y, batch, outputs, ints)
        return parts[0] if result_type is None else result_type(*parts)

    fn.__name__ = fn.__qualname__ = kernel
    fn.__signature__ = signature
    fn.__doc__ = doc
    return fn
