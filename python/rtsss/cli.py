"""The ``rtsss`` command line (also ``python -m rtsss.cli``); ``rtsss COMMAND --help`` has every option.

    rtsss render [SCENE | MESH] [-o OUT.exr|png|jpg|hdr] [--spp N] [--integrator NAME] [--device cpu|cuda]
                 [--adaptive T] [--denoise] [--time-limit S] [--material PRESET|JSON] [--settings realtime]
                 [--opt KEY=VALUE ...] ...
    rtsss info [SCENE]
    rtsss presets [--json]
    rtsss options [--markdown]
    rtsss compare TEST REFERENCE [--side-by-side PNG] ...
    rtsss export --mitsuba [SCENE] -o OUT.xml [--force] [--interface NAME] [--spp N] [--length-scale K]
    rtsss selfcheck

Without SCENE, ``render`` and ``info`` use the bundled default scene
(``rtsss.default_scene``). ``render`` writes OUT (default
``out/<scene stem>.exr``, with every layer, and a tone-mapped PNG beside it).
Ctrl-C stops the render after the pass in progress and still writes the
image (exit status 130); a second Ctrl-C kills the process at once.

Errors print one line, ``rtsss: error: <message>``, on stderr and exit with
status 2; warnings print as ``rtsss: warning: <message>``.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import json
import math
import os
import sys
import warnings
from pathlib import Path

EXIT_ERROR = 2
EXIT_STOPPED = 130  # 128 + SIGINT, as a shell reports a process stopped by Ctrl-C


# CliError, the output paths and their checks: rtsss._outputs (re-exported: cli.CliError, cli.output_paths, ...)
from ._outputs import (DEFAULT_OUT_DIR, OUTPUT_FORMATS, CliError, check_outputs,  # noqa: E402,F401
                       output_paths)


# --------------------------------------------------------------------------------------------------------------------
# Arguments


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line ``rtsss: error: ...`` and status 2."""

    def error(self, message):
        hint = f" (see '{self.prog} --help')"
        self.exit(EXIT_ERROR, f"rtsss: error: {message}{hint}\n")


def _int_at_least(minimum):
    """An argparse type: an integer >= minimum."""
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"{value} is less than {minimum}")
        return value
    parse.__name__ = f"integer >= {minimum}"
    return parse


_positive_int, _non_negative_int = _int_at_least(1), _int_at_least(0)


def _finite_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text} is not finite")
    return value


def _positive_float(text):
    value = _finite_float(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"{text} is out of range: expected a number > 0")
    return value


def _non_negative_float(text):
    value = _finite_float(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text} is out of range: expected a number >= 0")
    return value


def _material_arg(text):
    """--material: a preset name (rtsss presets), or a material as a JSON object."""
    if not text.lstrip().startswith("{"):
        from .presets import lookup
        try:
            lookup(text, "--material")
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e).split(" = ", 1)[-1]) from None
        return {"type": "subsurface", "preset": text}
    return _json_object(text)


def _json_object(text):
    try:
        value = json.loads(text)
    except json.JSONDecodeError as e:
        raise argparse.ArgumentTypeError(f"not JSON ({e.msg} at column {e.colno})") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError("expected a JSON object, such as '{\"type\": \"diffuse\"}'")
    return value


def _exposure(text):
    """An exposure in stops, within the PNG writer's range (rtsss.imageio.MAX_EXPOSURE, 100), checked before
    rendering: an exposure of 1100 used to overflow after the EXR was written."""
    value = _finite_float(text)
    if abs(value) > 100:
        raise argparse.ArgumentTypeError(f"{text} is out of range: expected stops in [-100, 100]")
    return value


def _add_export_parser(sub):
    """The `export` subcommand (rtsss.export; docs/mitsuba.md)."""
    export = sub.add_parser("export", help="export a scene to another renderer (Mitsuba 3 XML)",
                            description="Write SCENE (default: the bundled scene) as a Mitsuba 3 XML scene OUT, its "
                                        "meshes as PLY (and environment images as PFM) in OUT's <stem>_meshes folder "
                                        "(docs/mitsuba.md). Existing files are kept unless --force.")
    export.add_argument("scene", nargs="?", metavar="SCENE", help="scene file (JSON); default: the bundled scene")
    export.add_argument("--mitsuba", action="store_true", required=True, help="export for Mitsuba 3 (the only target)")
    export.add_argument("-o", "--output", required=True, metavar="OUT", help="output .xml")
    export.add_argument("--force", action="store_true", help="overwrite existing output files")
    export.add_argument("--interface", metavar="NAME",
                        help="subsurface boundary: index_matched, diffuse, smooth_dielectric, rough_dielectric or "
                             "dielectric (default: the scene's integrator option)")
    export.add_argument("--integrator", default="volpathmis", metavar="NAME",
                        help="Mitsuba integrator: volpathmis (default), volpath or path")
    export.add_argument("--spp", type=_positive_int, metavar="N", help="samples per pixel (default: the scene's)")
    export.add_argument("--length-scale", type=_finite_float, default=1.0, metavar="K",
                        help="Mitsuba units per scene unit (default 1); media want a mean free path of ~1 unit")
    export.set_defaults(run=cmd_export)


def _add_render_parser(sub):
    from .imageio import TONEMAPS
    from .rendering import INTEGRATORS

    render = sub.add_parser("render", help="render a scene or a bare mesh to an image",
                            description="Render SCENE (default: the bundled default scene) to OUT: by its "
                                        "extension an OpenEXR file with every layer (and a tone-mapped PNG beside "
                                        "it), a PNG, a JPEG or a Radiance HDR.")
    render.add_argument("scene", nargs="?", metavar="SCENE",
                        help="scene file (JSON, glTF) or a bare mesh (.obj, .ply: framed and lit by a default rig); "
                             "default: the bundled scene")
    render.add_argument("--material", type=_material_arg, metavar="PRESET|JSON",
                        help="the material of a bare mesh (default: a skin-like subsurface material in metres), "
                             "or of every part of a glTF: a preset name (rtsss presets), or a material as in a "
                             "scene file")
    render.add_argument("-o", "--output", metavar="OUT",
                        help="output by extension: .exr (every layer, and a tone-mapped PNG beside it), .png, .jpg "
                             "(tone-mapped) or .hdr (linear colour); default out/<scene stem>.exr")
    render.add_argument("--spp", type=_positive_int, metavar="N", help="samples per pixel (default: the scene's)")
    render.add_argument("--integrator", choices=INTEGRATORS, help="integrator (default: the scene's)")
    render.add_argument("--threads", type=_non_negative_int, default=0, metavar="T", help="0: all cores (default)")
    render.add_argument("--seed", type=_non_negative_int, default=0, metavar="S", help="random seed (default 0)")
    render.add_argument("--device", choices=("cpu", "cuda"), default="cpu",
                        help="cpu (Embree, default) or cuda (the same integrators on the GPU)")
    render.add_argument("--width", type=_positive_int, metavar="W", help="override the film width")
    render.add_argument("--height", type=_positive_int, metavar="H", help="override the film height")
    render.add_argument("--time-limit", type=_positive_float, default=None, metavar="SECONDS",
                        help="render for this many seconds (at least one pass) and write what was rendered: "
                             "without --spp, passes until the limit (up to 10^6 spp), not the scene's spp; with "
                             "--spp, whichever comes first")
    render.add_argument("--adaptive", type=_positive_float, default=None, metavar="THRESHOLD",
                        help="adaptive sampling: a pixel stops once its relative noise is below THRESHOLD (e.g. "
                             "0.02), up to --spp samples (the option adaptive_threshold)")
    render.add_argument("--min-spp", type=_positive_int, default=None, metavar="N",
                        help="adaptive sampling: samples every pixel gets first (default spp/8, at least 16)")
    render.add_argument("--batch", metavar="K/N",
                        help="render batch K (0 to N-1) of N of the --spp render into an EXR batch file, for "
                             "rtsss merge (docs/farm.md)")
    render.add_argument("--checkpoint", metavar="DIR", help="write checkpoints of the render to DIR (see "
                        "--checkpoint-interval); a killed render resumes with --resume (docs/farm.md)")
    render.add_argument("--resume", action="store_true", help="continue the render checkpointed in --checkpoint DIR")
    render.add_argument("--checkpoint-every", type=_positive_int, default=1, metavar="N", help="passes per chunk "
                        "(a checkpoint is written at a chunk's end)")
    render.add_argument("--checkpoint-interval", type=_non_negative_float, default=None, metavar="SECONDS",
                        help="seconds between checkpoint writes (0: after every chunk; default: as often as keeps "
                        "writing under 5%% of the render time)")
    render.add_argument("--denoise", action="store_true",
                        help="denoise with Intel Open Image Denoise (pyoidn) into the layer 'denoised' (the raw "
                             "colour is kept); the PNG, JPEG and HDR show the denoised image")
    render.add_argument("--exposure", type=_exposure, default=0.0, metavar="E",
                        help="PNG exposure in stops (default 0)")
    render.add_argument("--tonemap", choices=TONEMAPS, default="aces", help="PNG tone mapping (default aces)")
    render.add_argument("--settings", choices=tuple(PRESETS),
                        help="integrator settings by name (--opt wins): realtime = the real-time configuration "
                             "of bench/RESULTS.md (4 probes, 1 transmission ray, 4 scattering samples, one bounce "
                             "with SSS at the first vertex only, the profile's samples answered by the screen "
                             "where it can: diffusion_lookup=screen)")
    render.add_argument("--preset", choices=tuple(PRESETS), dest="old_preset", help=argparse.SUPPRESS)
    render.add_argument("--opt", action="append", default=[], metavar="KEY=VALUE",
                        help="integrator option, VALUE a JSON literal (true, 4, 0.01, normal); repeatable; "
                             "see docs/renderer.md or rtsss options")
    render.set_defaults(run=cmd_render)


def build_parser() -> argparse.ArgumentParser:
    from . import __version__
    from .rendering import INTEGRATORS

    parser = _Parser(prog="rtsss", description="Ray-traced subsurface scattering.")
    parser.add_argument("--version", action="version", version=f"rtsss {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    _add_render_parser(sub)

    info = sub.add_parser("info", help="describe a scene", description="Print a summary of SCENE.")
    info.add_argument("scene", nargs="?", metavar="SCENE", help="scene file (JSON); default: the bundled scene")
    info.set_defaults(run=cmd_info)

    opts = sub.add_parser("options", help="list the render options (the core's option table)",
                          description="List every render option: name, type, default and meaning.")
    opts.add_argument("--markdown", action="store_true", help="print the table of docs/renderer.md")
    opts.add_argument("--update", metavar="FILE", help="regenerate the option table between the markers of FILE")
    opts.set_defaults(run=cmd_options)

    _add_export_parser(sub)

    merge = sub.add_parser("merge", help="merge the batch files of one render (render --batch K/N)",
                           description="Merge batch files (rtsss render --batch K/N) into one EXR: the "
                                       "pass-weighted mean of every layer, exact (docs/farm.md).")
    merge.add_argument("batches", nargs="+", metavar="BATCH", help="batch files (.exr)")
    merge.add_argument("-o", "--output", required=True, metavar="OUT", help="output .exr")
    merge.add_argument("--denoise", action="store_true", help="denoise the merged colour (layer 'denoised')")
    merge.add_argument("--force", action="store_true", help="overwrite OUT")
    merge.set_defaults(run=cmd_merge)

    farm = sub.add_parser("farm", help="render a scene's batches as Ray tasks and merge them (docs/farm.md)",
                          description="Render SCENE as B batches, Ray tasks on a cluster (or a local Ray "
                                      "instance), and merge them exactly into OUT (.exr, with a PNG beside it).")
    farm.add_argument("scene", metavar="SCENE", help="scene file (JSON, glTF) or a bare mesh")
    farm.add_argument("--spp", type=_positive_int, metavar="N", help="samples per pixel (default: the scene's)")
    farm.add_argument("--batches", type=_positive_int, required=True, metavar="B", help="number of batches (tasks)")
    farm.add_argument("--address", metavar="ADDR",
                      help="Ray cluster: auto, HOST:PORT, or ray://HOST:PORT (Ray Client: pip install 'ray[client]') "
                           "(default: a local instance of its own)")
    farm.add_argument("--workers", type=_positive_int, metavar="W", help="CPUs of the local Ray instance")
    farm.add_argument("--threads-per-task", type=_positive_int, default=1, metavar="T", help="CPU threads per task")
    farm.add_argument("--device", choices=("cpu", "cuda"), default="cpu", help="cuda: one GPU per task")
    farm.add_argument("--retries", type=_non_negative_int, default=3, metavar="R", help="re-runs of a lost batch")
    farm.add_argument("--integrator", choices=INTEGRATORS, help="default: the scene's")
    farm.add_argument("--seed", type=_non_negative_int, default=0, metavar="S")
    farm.add_argument("--cameras", metavar="FRAMES.json", help="an animated camera: a JSON list of cameras")
    farm.add_argument("--sweep", metavar="OPTIONS.json", help="a sweep: a JSON list of render-option objects")
    farm.add_argument("-o", "--output", metavar="OUT", help="output .exr (default out/<scene stem>.exr)")
    farm.add_argument("--force", action="store_true", help="overwrite OUT")
    farm.set_defaults(run=cmd_farm)

    presets = sub.add_parser("presets", help="list the named subsurface materials",
                             description="List the presets: measured media (Jensen et al. 2001) and artist "
                                         "materials, with their parameters (mean free path in mm) and sources.")
    presets.add_argument("--json", action="store_true", help="print them as JSON (scene-file materials, metres)")
    presets.set_defaults(run=cmd_presets)

    check = sub.add_parser("selfcheck", help="run a quick numerical self-check of the material library")
    check.set_defaults(run=cmd_selfcheck)

    cmp = sub.add_parser("compare", help="compare two images (test against reference)",
                         description="Compare TEST with REFERENCE (EXR, HDR, PNG or JPEG; of an EXR the colour layer unless --layer): "
                                     "relative RMSE, mean relative error and RMSE per channel, and HDR-FLIP if "
                                     "flip-evaluator is installed. Optionally writes an error heatmap and a "
                                     "side-by-side PNG (labelled panels, colour bar, metrics).")
    cmp.add_argument("test", metavar="TEST", help="image under test (.exr, .hdr, .png or .jpg)")
    cmp.add_argument("reference", metavar="REFERENCE", help="reference image (.exr, .hdr, .png or .jpg)")
    cmp.add_argument("--layer", default="color", help="EXR layer to compare (default color)")
    cmp.add_argument("--json", action="store_true", help="print the metrics as JSON")
    cmp.add_argument("--heatmap", metavar="PNG", help="write the per-pixel relative error as a PNG")
    cmp.add_argument("--side-by-side", metavar="PNG",
                     help="write labelled panels (reference | test | relative error, tone-mapped as render does, "
                          "with a colour bar and the metrics) as a PNG")
    cmp.add_argument("--vmax", type=_positive_float, default=0.5, help="relative error shown as white (default 0.5)")
    cmp.add_argument("--exposure", type=_exposure, default=0.0, help="exposure of the side-by-side, stops")
    cmp.add_argument("--no-flip", action="store_true", help="skip HDR-FLIP")
    cmp.set_defaults(run=cmd_compare)
    return parser


def parse_option(pair: str) -> tuple:
    """``"KEY=VALUE"`` -> (key, value): VALUE parsed as a JSON literal (true,
    false, numbers, "strings"); anything that isn't JSON is a bare string."""
    from .options import DEFAULT_OPTIONS, KNOWN_KEYS

    key, sep, text = pair.partition("=")
    key = key.strip()
    if not sep or not key:
        raise CliError(f"--opt {pair!r}: expected KEY=VALUE")
    if key not in KNOWN_KEYS:
        raise CliError(f"--opt {key}: unknown integrator option; known: {', '.join(DEFAULT_OPTIONS)}")
    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        value = text.strip()
    if isinstance(value, (list, dict)) or value is None:
        raise CliError(f"--opt {key}={text}: expected true, false, a number or a string")
    return key, value


def parse_options(pairs) -> dict:
    """Integrator options from repeated ``--opt KEY=VALUE`` (the last one wins)."""
    return dict(parse_option(p) for p in pairs)


# --------------------------------------------------------------------------------------------------------------------
# Progress: rtsss._progress (re-exported: cli.ProgressReporter, cli.format_progress, ...)
from ._progress import (ProgressReporter, format_duration, format_progress, format_rate,  # noqa: E402,F401
                        print_summary)
from ._signals import Interrupts, StopOnCtrlC  # noqa: E402,F401 (cli.StopOnCtrlC, cli.Interrupts)


# --------------------------------------------------------------------------------------------------------------------
# Scenes (rtsss._command_scene, re-exported: cli.open_scene, cli.MESH_MATERIAL, ...) and outputs
from ._command_scene import (DEFAULT_SCENE_STEM, MESH_MATERIAL, checked_material, open_scene,  # noqa: E402,F401
                             override_film, scene_stem)


def _renderer():
    """``rtsss.render``, once the native core has a renderer."""
    from . import _core, rendering

    if not hasattr(_core, "render"):
        raise CliError("this build of rtsss has no renderer (rtsss._core.render); rebuild the extension")
    return rendering.render


# --------------------------------------------------------------------------------------------------------------------
# Commands


# Named integrator settings for `render --settings`. realtime's lookup: `screen`, the faster screen-space
# variant, within 3 % of `trace` at these settings on every scene of docs/validation.md §5 since it lights a thin
# part's far side at one point (`hybrid`, which traces what the screen cannot see, costs about 4 ms more a
# 1080p frame on the GPU).
from ._settings import SETTINGS as PRESETS  # noqa: E402 - (the named option sets, rtsss.settings)


def _render_options(args) -> dict:
    """`render`'s integrator options: --settings, then every --opt, --adaptive and --min-spp."""
    if args.old_preset:   # renamed: `rtsss presets` lists materials, which --material takes
        warnings.warn("--preset is now --settings (named materials are --material NAME, listed by rtsss presets)",
                      FutureWarning, stacklevel=3)
    options = dict(PRESETS.get(args.settings or args.old_preset or "", {}), **parse_options(args.opt))
    if args.adaptive is not None:
        options["adaptive_threshold"] = args.adaptive
    if args.min_spp is not None:
        options["adaptive_min_spp"] = args.min_spp
    return options


def _render_outputs(args) -> tuple:
    """(batch (K, N) or None, EXR path or None, image path) of `render`, with its batch and checkpoint flags
    checked against each other and the outputs."""
    from .batches import parse_batch
    batch = parse_batch(args.batch) if args.batch else None
    if (args.resume or args.checkpoint_every != 1 or args.checkpoint_interval is not None) and not args.checkpoint:
        raise CliError("--resume, --checkpoint-every and --checkpoint-interval go with --checkpoint DIR")
    if args.checkpoint and batch:
        raise CliError("--checkpoint: a batch is checkpointed as a render of its own; give one of the two")
    exr_path, png_path = output_paths(args.output, scene_stem(args.scene) + (
        f"-batch{batch[0]}of{batch[1]}" if batch else ""))
    if args.checkpoint and Path(args.checkpoint).resolve() in {p.resolve() for p in (exr_path, png_path) if p}:
        raise CliError(f"--checkpoint {args.checkpoint}: is an output of the render; give the checkpoint a folder of "
                       f"its own")
    if batch and exr_path is None:
        raise CliError(f"--batch: a batch file is an EXR (every layer, for rtsss merge), not {png_path.suffix}")
    return batch, exr_path, png_path


def cmd_render(args) -> int:
    from . import imageio

    from .batches import batch_metadata, batch_range
    from .options import MAX_SPP

    options = _render_options(args)
    batch, exr_path, png_path = _render_outputs(args)
    render = _renderer()
    imageio.check_writers()
    scene = open_scene(args.scene, args.material)
    if args.min_spp is not None and options.get("adaptive_threshold",
                                                scene.integrator_options.get("adaptive_threshold", 0)) <= 0:
        raise CliError("--min-spp: applies to adaptive sampling only; give --adaptive THRESHOLD too (or an "
                       "adaptive_threshold in the scene's integrator)")
    Interrupts.check()
    override_film(scene, args.width, args.height)
    check_outputs([p for p in (exr_path, png_path) if p is not None], getattr(scene, "input_files", ()))
    until_limit = args.time_limit is not None and args.spp is None and not batch   # passes until the clock stops
    spp = MAX_SPP if until_limit else args.spp if args.spp is not None else int(scene.spp)
    width, height = int(scene.width), int(scene.height)
    spp_total = spp
    if batch:   # passes [first_pass, first_pass + spp) of the spp_total-pass render (rtsss.batches)
        options["first_pass"], spp = batch_range(*batch, spp_total)

    with StopOnCtrlC() as ctrl_c:
        progress = ProgressReporter(sys.stderr, width * height * spp, stop=lambda: ctrl_c.requested,
                                    time_limit=args.time_limit)
        try:
            if args.checkpoint:   # rtsss.checkpoint: chunks of passes, a checkpoint after each
                from .checkpoint import render_checkpointed as render
                render = functools.partial(render, folder=args.checkpoint, resume=args.resume,
                                           every=args.checkpoint_every, interval=args.checkpoint_interval)
            result = render(scene, spp=None if until_limit else spp, integrator=args.integrator, seed=args.seed,
                            threads=args.threads, progress=progress, **({"denoise": True} if args.denoise else {}),
                            **({"time_limit": args.time_limit} if args.time_limit else {}),
                            **(dict(options, device="cuda") if args.device == "cuda" else options))
        finally:
            progress.finish()

    if result.spp < 1:
        print("rtsss: stopped before the first sample per pixel finished; nothing written", file=sys.stderr)
        return EXIT_STOPPED
    with Interrupts.writing():
        hdr = png_path.suffix.lower() == ".hdr"
        png = None if hdr else imageio.to_srgb8(result.image, exposure=args.exposure, tonemap=args.tonemap)
        if exr_path is not None:   # (the tone mapping above comes before any write)
            imageio.write_exr(exr_path, result.aovs, metadata=batch_metadata(result, *batch, spp_total, scene.to_core())
                              if batch else result.metadata())
        if hdr:
            imageio.write_hdr(png_path, result.image)
        else:
            imageio.write_png_srgb8(png_path, png)
    print_summary(result, exr_path, png_path, result.spp if until_limit else spp)
    if args.checkpoint and not result.stopped:
        from .checkpoint import finish
        finish(args.checkpoint)
    of = "" if until_limit else f" of {spp}"
    if result.stopped and args.time_limit is not None and not ctrl_c.requested:
        print(f"rtsss: time limit of {args.time_limit:g} s reached after {result.spp}{of} samples per pixel",
              file=sys.stderr)
    elif result.stopped:
        print(f"rtsss: stopped after {result.spp}{of} samples per pixel", file=sys.stderr)
        return EXIT_STOPPED
    if Interrupts.requested:
        print("rtsss: interrupted after the outputs were written", file=sys.stderr)
        return EXIT_STOPPED
    return 0


def cmd_info(args) -> int:
    scene = open_scene(args.scene)
    print(scene.info())
    return 0


def cmd_export(args) -> int:
    from .export import write_mitsuba_xml

    scene = open_scene(args.scene)
    paths, _ = write_mitsuba_xml(scene, args.output, force=args.force, interface=args.interface,
                                 integrator=args.integrator, spp=args.spp, length_scale=args.length_scale)
    print(f"wrote {paths[0]}" + (f" and {len(paths) - 1} files in {paths[1].parent}" if len(paths) > 1 else ""))
    return 0


def cmd_compare(args) -> int:
    from .compare import run_command
    return run_command(args)


def cmd_options(args) -> int:
    from . import options

    if args.update:
        path = Path(args.update)
        path.write_text(options.update_doc(path.read_text(encoding="utf-8")), encoding="utf-8")
        print(f"{path}: option table updated")
    else:
        print(options.markdown_table() if args.markdown else options.describe())
    return 0


def cmd_farm(args) -> int:
    from .farm import run_command
    return run_command(args)


def cmd_merge(args) -> int:
    from .batches import run_merge
    return run_merge(args)


def cmd_presets(args) -> int:
    from . import presets

    print(json.dumps(presets.presets(), indent=2) if args.json else presets.table_text())
    return 0


def cmd_selfcheck(args) -> int:
    from . import __version__
    from .selfcheck import selfcheck

    print(f"rtsss {__version__}: material library self-check")
    return selfcheck()


# --------------------------------------------------------------------------------------------------------------------
# Entry point


# Reported as one ``rtsss: error`` line: ours, bad values (SceneError is a ValueError), files and
# missing optional packages (OpenEXR, Pillow, trimesh).
_ERRORS = (CliError, ValueError, OSError, ImportError, MemoryError)


def _error_message(e) -> str:
    """One line, at most 1000 characters (as rtsss.scene's messages)."""
    if isinstance(e, OSError) and e.filename is not None and e.strerror:
        text = f"{e.filename}: {e.strerror}"
    else:
        text = str(e) or type(e).__name__
    text = " ".join(text.split("\n"))
    return text if len(text) <= 1000 else f"{text[:1000]}... ({len(text)} characters)"


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"rtsss: warning: {message}", file=sys.stderr)


def _interrupted() -> int:
    print("\nrtsss: interrupted", file=sys.stderr)
    return EXIT_STOPPED


def main(argv=None) -> int:
    previous = Interrupts.install()
    try:
        return _main(argv)
    except KeyboardInterrupt:   # before the command's own handling (parsing, imports)
        return _interrupted()
    except Exception:
        if Interrupts.requested:   # a Ctrl-C inside an import can leave a module half-made (numpy: ImportError)
            return _interrupted()
        raise
    finally:
        Interrupts.restore(previous)


def _main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.error("choose a command: render, info, export, compare, merge, farm, presets, options or selfcheck")
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        warnings.showwarning = _show_warning
        try:
            Interrupts.check()   # a Ctrl-C noted during the imports
            return args.run(args)
        except BrokenPipeError:   # the reader went away (rtsss info | head): not an error of ours
            with contextlib.suppress(OSError, ValueError):
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 0
        except _ERRORS as e:
            if Interrupts.requested:   # a library turned the Ctrl-C into another error (OpenEXR: ImportError)
                return _interrupted()
            print(f"rtsss: error: {_error_message(e)}", file=sys.stderr)
            return EXIT_ERROR
        except KeyboardInterrupt:
            return _interrupted()


if __name__ == "__main__":
    sys.exit(main())
