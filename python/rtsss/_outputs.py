"""The command line's outputs: the one-line error it reports (CliError), where a render writes (by the
output's extension) and the checks made before rendering that each output can be written."""

from __future__ import annotations

import os
from pathlib import Path

DEFAULT_OUT_DIR = Path("out")


class CliError(Exception):
    """An error the command line reports as one line and exit status 2."""


OUTPUT_FORMATS = (".exr", ".png", ".jpg", ".jpeg", ".hdr")


def output_paths(output, scene_stem):
    """(EXR path or None, image path), by OUT's extension (default out/<stem>.exr): .exr (or none) writes
    the EXR with every layer and a tone-mapped PNG beside it; .png and .jpg the tone-mapped colour only;
    .hdr the linear colour as Radiance RGBE."""
    out = Path(output) if output else DEFAULT_OUT_DIR / f"{scene_stem}.exr"
    if out.is_dir():   # not silently beside it as <dir>.exr
        raise CliError(f"{out}: is a directory; name the output file, such as {out / (scene_stem + '.exr')}")
    if out.suffix == "":
        out = out.with_suffix(".exr")
    kind = out.suffix.lower()
    if kind not in OUTPUT_FORMATS:
        raise CliError(f"{out}: unknown output format {out.suffix!r}: expected .exr (every layer, and a PNG "
                       f"beside it), .png, .jpg or .hdr")
    return (out, out.with_suffix(".png")) if kind == ".exr" else (None, out)


def check_outputs(paths, inputs=()):
    """Before rendering: each output can be written, and is none of the scene's input files. Raises CliError
    naming the path: an existing directory, a folder that cannot be created or written (tested by creating
    and removing a file there, which also catches read-only file systems), an input of the scene."""
    inputs = {Path(p).resolve() for p in inputs}
    for path in paths:
        path = Path(path)
        if path.is_dir():
            raise CliError(f"{path}: is a directory; name the output file")
        if path.resolve() in inputs:
            raise CliError(f"{path}: the output would overwrite an input (of the scene, or an image compared); "
                           f"choose another name")
        folder = path.parent
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise CliError(f"{path}: cannot create the folder {str(folder)!r} ({e.strerror or e})") from None
        probe = folder / f".{path.name}.{os.getpid()}.writable.tmp"
        try:
            probe.open("xb").close()
            probe.unlink()
        except OSError as e:
            raise CliError(f"{path}: cannot write in {str(folder)!r} ({e.strerror or e})") from None
        if path.exists() and not os.access(path, os.W_OK):
            raise CliError(f"{path}: the file exists and is read-only")
