"""Packs Ray, stripped to what rtsss farm uses on one machine, with its dependencies, for a device machine's
carry (no network there, and only numpy, scipy, pytest and Pillow installed): bench/device_farm.sh unpacks it
into a site directory that goes on PYTHONPATH.

    python3 bench/strip_ray_wheel.py [--wheel ray-2.61.0-cp312-...whl] [-o .ray/ray.tar.xz] [--deps /tmp/ray-deps]

Needs: the Ray cp312 manylinux wheel (pip download --only-binary=:all: --python-version 3.12 --platform
manylinux2014_x86_64 --no-deps ray==2.61.0), pip (the dependency wheels in DEPS are downloaded once into
--deps, for cp312 whatever Python runs this) and binutils' strip.

What ray.init(num_cpus=N, num_gpus=G, include_dashboard=False) + remote tasks + ray.get + ray.shutdown
start stays: _raylet.so, the raylet and the GCS server (strip --strip-unneeded: their symbol tables and debug
sections; the dynamic symbols stay), the runtime-env agent with its vendored aiohttp, the dashboard's Python
modules (the raylet starts the dashboard agent even without the dashboard), psutil/colorama
(ray/thirdparty_files), pynvml (GPU detection), the generated protobuf modules. Dropped: DROP_DIRS (the Java
jars, the dashboard's web client, the libraries over Ray core: rllib, data, serve, tune, train, llm, air,
workflow, the integrations under ray/util that import frameworks), every tests/ folder, Cython/typing stubs
and the dist-info RECORDs. The tar holds a site-packages tree (ray/, click/, ... at its top); extract it
anywhere and put that folder on PYTHONPATH (Ray's worker processes inherit it).
"""

from __future__ import annotations

import argparse
import io
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WHEEL = Path("/tmp/raydl/ray-2.61.0-cp312-cp312-manylinux2014_x86_64.whl")
# Ray 2.61's Requires-Dist (and theirs), at the versions checked with it (the repository's .venv has the same).
DEPS = ("click==8.5.1", "filelock==4.6.1", "jsonschema==4.26.0", "attrs==26.1.0", "jsonschema-specifications==2025.9.1",
        "referencing==0.37.0", "rpds-py==2026.9.1", "msgpack==1.2.4", "packaging==26.4", "protobuf==7.37.0",
        "pyyaml==6.0.5", "requests==2.34.2", "charset-normalizer==3.5.3", "idna==3.22", "urllib3==2.8.1",
        "certifi==2026.10.19.post1", "typing-extensions==4.16.0")
DROP_DIRS = (
    "ray/jars/", "ray/dashboard/client/", "ray/rllib/", "ray/data/", "ray/serve/", "ray/tune/", "ray/train/",
    "ray/llm/", "ray/air/", "ray/workflow/", "ray/includes/", "ray/dashboard/modules/serve/",
    "ray/dashboard/modules/data/", "ray/dashboard/modules/train/", "ray/util/dask/", "ray/util/spark/",
    "ray/util/xgboost/", "ray/util/lightgbm/", "ray/util/horovod/", "ray/util/joblib/", "ray/util/sgd/",
    "ray/experimental/sandbox/", "ray/autoscaler/gcp/", "ray/autoscaler/aws/", "ray/autoscaler/azure/",
    "ray/autoscaler/kuberay/", "ray/autoscaler/_private/aws/",
    "ray/autoscaler/_private/gcp/", "ray/autoscaler/_private/_azure/", "ray/autoscaler/_private/kuberay/",
    "ray/autoscaler/_private/vsphere/", "ray/autoscaler/_private/fake_multi_node/",
    "ray/autoscaler/_private/spark/", "ray/autoscaler/aliyun/", "ray/autoscaler/_private/aliyun/",
    "ray/autoscaler/vsphere/", "ray/autoscaler/spark/",
)
DROP_SUFFIXES = (".pyi", ".pxd", ".pyx", ".pyc", ".map", ".dist-info/RECORD")
STRIP = ("ray/_raylet.so", "ray/core/src/ray/raylet/raylet", "ray/core/src/ray/gcs/gcs_server")


def keep(name: str) -> bool:
    if name.endswith("/") or name.endswith(DROP_SUFFIXES) or "/__pycache__/" in name:
        return False
    if "/tests/" in name or name.startswith("tests/") or "/_private/test_utils" in name:
        return False
    return not any(name.startswith(d) for d in DROP_DIRS)


def download(deps: Path) -> list[Path]:
    """The cp312 manylinux2014 wheels of DEPS in `deps`, downloaded once."""
    deps.mkdir(parents=True, exist_ok=True)
    missing = [d for d in DEPS if not _wheel_of(deps, d)]
    if missing:
        subprocess.run([sys.executable, "-m", "pip", "download", "-q", "--only-binary=:all:", "--python-version",
                        "3.12", "--platform", "manylinux2014_x86_64", "--implementation", "cp", "--no-deps",
                        "-d", str(deps), *missing], check=True)
    wheels = [_wheel_of(deps, d) for d in DEPS]
    if not all(wheels):
        raise SystemExit(f"not downloaded: {[d for d, w in zip(DEPS, wheels) if not w]}")
    return wheels


def _wheel_of(deps: Path, req: str) -> Path | None:
    name, version = req.split("==")
    stem = name.replace("-", "_").lower()
    hits = [p for p in deps.glob("*.whl") if p.name.lower().startswith(f"{stem}-{version}-")]
    return hits[0] if hits else None


def unpack_wheel(whl: Path, site: Path, filt=lambda name: True) -> tuple[int, int]:
    """Installs a wheel's purelib/platlib files into `site` with their modes (bytes kept, bytes dropped);
    a wheel's .data/scripts and headers are dropped."""
    kept = dropped = 0
    with zipfile.ZipFile(whl) as z:
        for info in z.infolist():
            name = info.filename
            parts = name.split("/")
            if parts[0].endswith(".data"):
                if len(parts) < 3 or parts[1] not in ("purelib", "platlib"):
                    dropped += info.file_size
                    continue
                name = "/".join(parts[2:])
            if not keep(name) or not filt(name):
                dropped += info.file_size
                continue
            dst = site / name
            dst.parent.mkdir(parents=True, exist_ok=True)
            dst.write_bytes(z.read(info))
            mode = (info.external_attr >> 16) & 0o777
            os.chmod(dst, mode | 0o644 if mode else 0o644)
            kept += info.file_size
    return kept, dropped


def strip_binaries(site: Path) -> None:
    """strip --strip-unneeded the big ELF files (symbol tables and debug sections; the dynamic symbols that
    loading and Python's import need stay)."""
    tool = shutil.which("strip")
    if tool is None:
        print("strip: not found, the binaries stay as they are", file=sys.stderr)
        return
    for rel in STRIP:
        p = site / rel
        before = p.stat().st_size
        subprocess.run([tool, "--strip-unneeded", str(p)], check=True)
        print(f"  strip {rel}: {before / 2**20:.1f} -> {p.stat().st_size / 2**20:.1f} MiB")


def pack(site: Path, out: Path) -> None:
    """site's tree as out (xz -9, sorted, owner root, a fixed mtime: the same input gives the same bytes)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".tmp")
    with tarfile.open(tmp, "w:xz", preset=9) as tar:
        for p in sorted(site.rglob("*")):
            if p.is_dir():
                continue
            info = tar.gettarinfo(str(p), arcname=str(p.relative_to(site)))
            info.uid = info.gid = 0
            info.uname = info.gname = "root"
            info.mtime = 1700000000
            with open(p, "rb") as f:
                tar.addfile(info, io.BufferedReader(f))
    tmp.replace(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--wheel", type=Path, default=WHEEL)
    ap.add_argument("-o", "--output", type=Path, default=ROOT / ".ray" / "ray.tar.xz")
    ap.add_argument("--deps", type=Path, default=Path("/tmp/ray-deps"), help="where the dependency wheels go")
    ap.add_argument("--site", type=Path, help="also leave the unpacked tree here (for a local check)")
    a = ap.parse_args(argv)
    if not a.wheel.exists():
        raise SystemExit(f"{a.wheel}: no such wheel (pip download --only-binary=:all: --python-version 3.12 "
                         "--platform manylinux2014_x86_64 --no-deps ray==2.61.0)")
    wheels = download(a.deps)
    with tempfile.TemporaryDirectory() as tmp:
        site = Path(tmp) / "site"
        kept, dropped = unpack_wheel(a.wheel, site)
        print(f"{a.wheel.name}: kept {kept / 2**20:.1f} MiB, dropped {dropped / 2**20:.1f} MiB")
        for w in wheels:
            unpack_wheel(w, site)
        strip_binaries(site)
        total = sum(p.stat().st_size for p in site.rglob("*") if p.is_file())
        print(f"site tree: {total / 2**20:.1f} MiB, {len(wheels)} dependency wheels")
        pack(site, a.output)
        if a.site:
            shutil.rmtree(a.site, ignore_errors=True)
            shutil.copytree(site, a.site, symlinks=True)
    size = a.output.stat().st_size
    print(f"wrote {a.output}: {size / 2**20:.2f} MiB")
    return 0 if size <= 40 * 2**20 else 1


if __name__ == "__main__":
    sys.exit(main())
