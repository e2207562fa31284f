"""Strips a Mitsuba 3 wheel down to what bench/speed_vs_mitsuba.py and
bench/judge.py use, so that it fits a device machine's carry (no network there).

    python3 bench/strip_mitsuba_wheel.py mitsuba-3.9.1-cp312-...whl -o .dev/mitsuba-wheels/

Keeps the variants in VARIANTS (cuda_ad_rgb; scalar_rgb too, 0.5 MB, so the
same stripped wheel can be checked on a machine without a GPU), the plugins
in PLUGINS (everything rtsss.export emits, and the defaults Mitsuba creates
itself), Mitsuba's own libembree3.so and the rest of the runtime; drops the
other variants, plugins, headers, CMake/pkg-config files, type stubs, the
``mitsuba`` executable, the docs and the spectral data (data/srgb.coeff and
data/sunsky: only spectral variants and the sunsky emitter read them). The
result is a valid wheel (same name and tags, RECORD rewritten with fresh
hashes); config.MI_VARIANTS lists the kept variants only.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import re
import zipfile
from pathlib import Path

VARIANTS = ("cuda_ad_rgb", "scalar_rgb")
PLUGINS = {
    # integrators, sensor, film, filters, sampler
    "volpathmis", "volpath", "path", "perspective", "hdrfilm", "box", "gaussian", "independent",
    # shapes
    "ply", "obj", "rectangle", "cube", "sphere", "merge",  # merge: the parser joins meshes with it
    # bsdfs (rtsss.export: diffuse, subsurface boundaries, conductor and plastic)
    "diffuse", "dielectric", "roughdielectric", "null", "conductor", "roughconductor", "plastic", "roughplastic",
    # media, phase functions, volumes (a homogeneous medium wraps its rgb values in constvolume)
    "homogeneous", "hg", "isotropic", "constvolume",
    # emitters
    "constant", "envmap", "directional", "point", "spot", "area",
    # textures and spectra
    "bitmap", "uniform", "srgb", "d65", "irregular", "regular", "volume",
}
DROP_DIRS = ("mitsuba/include/", "mitsuba/cmake/", "mitsuba/pkgconfig/", "mitsuba/mitsuba_stubs/",
             "mitsuba/python/test/", "mitsuba/data/sunsky/", "share/")
DROP_FILES = ("mitsuba/mitsuba", "mitsuba/data/srgb.coeff")


def keep(name: str) -> bool:
    if name.endswith("/") or name.endswith(".pyi") or name in DROP_FILES:
        return False
    if any(name.startswith(d) or f"/{d}" in name for d in DROP_DIRS):
        return False
    m = re.fullmatch(r"mitsuba/plugins/([^/]+)\.so", name)
    if m:
        return m.group(1) in PLUGINS
    m = re.fullmatch(r"mitsuba/((?:scalar|llvm|cuda)_[a-z_]+)\.cpython-[^/]+\.so", name)
    if m:
        return m.group(1) in VARIANTS
    return True


def record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def patch_config(data: bytes) -> bytes:
    text = data.decode()
    text = re.sub(r"^MI_VARIANTS = \[.*\]$", f"MI_VARIANTS = {list(VARIANTS)!r}", text, flags=re.M)
    return text.encode()


def strip(src: Path, out_dir: Path) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    dst = out_dir / src.name
    kept, dropped = 0, 0
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w", zipfile.ZIP_DEFLATED, compresslevel=9) as zout:
        record_name = next(n for n in zin.namelist() if n.endswith(".dist-info/RECORD"))
        lines = []
        for info in zin.infolist():
            name = info.filename
            if name == record_name:
                continue
            if not keep(name):
                dropped += 1
                continue
            data = zin.read(name)
            if name == "mitsuba/config.py":
                data = patch_config(data)
            zi = zipfile.ZipInfo(name, date_time=info.date_time)
            zi.external_attr = info.external_attr  # keeps the executable bits
            zi.compress_type = zipfile.ZIP_DEFLATED
            zout.writestr(zi, data, compresslevel=9)
            lines.append(record_line(name, data))
            kept += 1
        lines.append(f"{record_name},,")
        rec = zipfile.ZipInfo(record_name, date_time=zin.getinfo(record_name).date_time)
        rec.external_attr = zin.getinfo(record_name).external_attr
        zout.writestr(rec, "\n".join(lines) + "\n", compress_type=zipfile.ZIP_DEFLATED)
    print(f"{dst}: kept {kept} files, dropped {dropped}; {src.stat().st_size / 2**20:.1f} MiB -> "
          f"{dst.stat().st_size / 2**20:.1f} MiB")
    return dst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("wheels", nargs="+", type=Path)
    ap.add_argument("-o", "--out", type=Path, required=True, help="output folder")
    a = ap.parse_args()
    for w in a.wheels:
        strip(w, a.out)


if __name__ == "__main__":
    main()
