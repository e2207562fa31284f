"""Image comparison: ``rtsss compare A B``.

Metrics between a test image and a reference (linear radiance):

* relative RMSE per channel: sqrt(mean((t - r)^2 / (r^2 + eps))), the usual
  renderer-comparison metric (eps = 1e-2 keeps near-black pixels from
  dominating);
* mean relative error per channel: mean(|t - r|) / mean(|r|) (robust, scale-free);
* RMSE per channel;
* HDR-FLIP (Andersson et al. 2020/2021) when the ``flip-evaluator`` package
  (NVIDIA's reference implementation, on PyPI) is installed.

Writes a heatmap PNG of the per-pixel relative error and a side-by-side PNG
when asked: labelled panels (test | reference | relative error), tone-mapped
as ``rtsss render`` writes its PNG, with the error's colour bar and the
metrics.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

EPS = 1e-2


@dataclass
class Comparison:
    relative_rmse: list            # per channel
    mean_relative_error: list      # per channel
    rmse: list                     # per channel
    relative_rmse_all: float       # over all channels
    mean_relative_error_all: float
    flip: float | None = None      # mean HDR-FLIP, if flip-evaluator is installed
    shape: list = field(default_factory=list)
    flip_note: str = ""            # why flip is None, or how it was computed

    def to_json(self) -> str:
        """The fields as JSON; a metric that is undefined or infinite (a mean relative error against a black
        reference channel) is null."""
        def finite(v):
            if isinstance(v, float) and not math.isfinite(v):
                return None
            return [finite(x) for x in v] if isinstance(v, list) else v
        return json.dumps({k: finite(v) for k, v in asdict(self).items()}, indent=2)

    def summary(self) -> str:
        ch = "RGB"
        lines = [f"images {self.shape[1]}x{self.shape[0]}",
                 "relative RMSE      " + "  ".join(f"{c} {v:.4g}" for c, v in zip(ch, self.relative_rmse))
                 + f"  all {self.relative_rmse_all:.4g}",
                 "mean relative err  " + "  ".join(f"{c} {v:.4g}" for c, v in zip(ch, self.mean_relative_error))
                 + f"  all {self.mean_relative_error_all:.4g}",
                 "RMSE               " + "  ".join(f"{c} {v:.4g}" for c, v in zip(ch, self.rmse))]
        lines.append(f"HDR-FLIP           {self.flip:.4g}" + (f"  ({self.flip_note})" if self.flip_note else "")
                     if self.flip is not None else f"HDR-FLIP           ({self.flip_note or 'not computed'})")
        return "\n".join(lines)


def _as_rgb(img: np.ndarray, name: str) -> np.ndarray:
    a = np.asarray(img, dtype=np.float64)
    if a.ndim == 2:
        a = a[..., None]
    if a.ndim == 3 and a.shape[2] == 4:   # RGBA (other renderers' EXRs): the colour, alpha dropped
        a = a[..., :3]
    if a.ndim != 3 or a.shape[2] not in (1, 3):
        raise ValueError(f"{name}: expected an image of shape (H, W, 3), (H, W, 4) or (H, W), got {a.shape}")
    if a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains NaN or infinite pixels")
    return a


def compare_images(test, reference, with_flip: bool = True) -> Comparison:
    t, r = _as_rgb(test, "test"), _as_rgb(reference, "reference")
    if t.shape != r.shape:
        raise ValueError(f"image sizes differ: test {t.shape[1]}x{t.shape[0]}, reference {r.shape[1]}x{r.shape[0]}")
    d = t - r
    rel2 = d ** 2 / (r ** 2 + EPS)
    rrmse = np.sqrt(rel2.mean(axis=(0, 1)))
    ad, ar = np.abs(d).mean(axis=(0, 1)), np.abs(r).mean(axis=(0, 1))
    with np.errstate(divide="ignore", invalid="ignore"):   # a black reference: inf (0 where t is black too)
        mre = np.where(ad == 0, 0.0, ad / ar)
        mre_all = 0.0 if ad.mean() == 0 else float(ad.mean() / ar.mean())
    rmse = np.sqrt((d ** 2).mean(axis=(0, 1)))
    flip, note = None, "not computed (--no-flip, or with_flip=False)"
    if with_flip:
        try:
            import flip_evaluator
        except ImportError:
            flip_evaluator, note = None, "install flip-evaluator to compute"
        if flip_evaluator is not None and not np.any(r > 0):
            # HDR-FLIP takes its exposure range from the reference's luminance: undefined for a black one,
            # and flip-evaluator then exits the whole process (status 255, issue 11).
            note = "undefined: the reference has no positive pixel"
        elif flip_evaluator is not None:
            ref32 = np.maximum(r, 0).astype(np.float32)
            params, note = _flip_exposures(flip_evaluator, ref32)
            _, flip, _ = flip_evaluator.evaluate(ref32, np.maximum(t, 0).astype(np.float32), "HDR",
                                                 parameters=params)
            flip = float(flip)
    return Comparison(rrmse.tolist(), mre.tolist(), rmse.tolist(), float(np.sqrt(rel2.mean())),
                      mre_all, flip, list(t.shape), note)


def _flip_exposures(flip_evaluator, ref32):
    """HDR-FLIP's exposure range: its own (from the reference's median and maximum luminance), except where
    half the reference or more is black. Its median is then 0 and the range reaches ~24 stops above the
    image, where differences of 1e-6 (a denoiser's residue on a black background) count as fully visible: a
    denoised 16-spp render scored 0.17 against 0.02 raw. There the range is the one of the lit pixels (FLIP
    run on those alone gives it), and the note says so."""
    lum = ref32.sum(axis=2)
    if np.median(lum) > 0 or not np.any(lum > 0):
        return {}, ""
    lit = ref32[lum > 0][None]
    _, _, used = flip_evaluator.evaluate(lit, lit, "HDR")
    params = {k: used[k] for k in ("startExposure", "stopExposure", "numExposures")}
    return params, (f"the reference is {np.mean(lum == 0):.0%} black: HDR-FLIP's exposures "
                    f"({params['startExposure']:.2f} to {params['stopExposure']:.2f} stops) from its lit pixels")


def _check_vmax(vmax):
    if isinstance(vmax, bool) or not isinstance(vmax, (int, float, np.integer, np.floating)) or \
            not (math.isfinite(vmax) and vmax > 0):
        raise ValueError(f"vmax = {vmax!r} is out of range: expected a finite number > 0")


def error_heatmap(test, reference, vmax: float = 0.5) -> np.ndarray:
    """Per-pixel relative error |t - r| / (|r| + eps), averaged over channels,
    mapped to an 8-bit colour ramp (black -> red -> yellow -> white) with vmax
    at white."""
    _check_vmax(vmax)
    t, r = _as_rgb(test, "test"), _as_rgb(reference, "reference")
    e = (np.abs(t - r) / (np.abs(r) + EPS)).mean(axis=2)
    return (_ramp(np.clip(e / vmax, 0, 1)) * 255 + 0.5).astype(np.uint8)


def tonemap_srgb8(img, exposure: float = 0.0, tonemap: str = "aces") -> np.ndarray:
    """The image as ``rtsss render`` writes its PNG (``imageio.to_srgb8``: exposure, ACES or clamp, sRGB)."""
    from .imageio import to_srgb8
    return to_srgb8(_as_rgb(img, "image"), exposure, tonemap)


def _ramp(x):
    """The heatmap's colour ramp, black -> red -> yellow -> white, of x in [0, 1]."""
    return np.stack([np.clip(3 * x, 0, 1), np.clip(3 * x - 1, 0, 1), np.clip(3 * x - 2, 0, 1)], axis=-1)


def side_by_side(test, reference, vmax: float = 0.5, exposure: float = 0.0, tonemap: str = "aces",
                 comparison: Comparison | None = None) -> np.ndarray:
    """Three labelled panels, reference | test | relative error (as Mitsuba's and Cycles' users read a
    comparison: the truth first), tone-mapped as ``rtsss render`` does, with the error's colour bar (0 to vmax)
    and, given a Comparison, its metrics in a caption, on as many lines as the width needs. Each label is the
    longest of its forms that fits its panel (the default font is 6 pixels a character)."""
    from PIL import Image, ImageDraw, ImageFont

    panels = [tonemap_srgb8(reference, exposure, tonemap), tonemap_srgb8(test, exposure, tonemap),
              error_heatmap(test, reference, vmax)]
    h, w = panels[0].shape[:2]
    captions = _caption_lines(comparison, 3 * w + 4) if comparison is not None else []
    head, bar, foot = 14, 22, 14 * len(captions)
    canvas = Image.new("RGB", (3 * w + 4, head + h + bar + foot), (32, 32, 32))
    draw = ImageDraw.Draw(canvas)
    font = ImageFont.load_default()
    labels = (("reference", "ref", "r"), ("test", "t"),
              ("relative error |t - r| / (|r| + 0.01)", "relative error", "rel. error", "err"))
    for k, (panel, forms) in enumerate(zip(panels, labels)):
        canvas.paste(Image.fromarray(panel), (k * (w + 2), head))
        label = next((f for f in forms if 6 * len(f) + 2 <= w), forms[-1])
        draw.text((k * (w + 2) + 2, 1), label, fill=(230, 230, 230), font=font)
    x0 = 2 * (w + 2)
    ramp = (_ramp(np.linspace(0, 1, max(w, 2)))[None] * 255 + 0.5).astype(np.uint8)
    canvas.paste(Image.fromarray(np.repeat(ramp, 8, axis=0)), (x0, head + h + 2))
    for frac in (0.0, 0.5, 1.0):
        x = x0 + int(frac * (w - 1))
        text = f"{frac * vmax:g}"
        draw.text((min(x, x0 + w - 6 * len(text)), head + h + 10), text, fill=(230, 230, 230), font=font)
    for i, line in enumerate(captions):
        draw.text((2, head + h + bar + 14 * i), line, fill=(230, 230, 230), font=font)
    return np.asarray(canvas)


def _caption_lines(comparison: Comparison, width: int) -> list[str]:
    """The metrics' caption: one line where it fits `width` pixels, else one metric a line."""
    flip = f"{comparison.flip:.4f}" if comparison.flip is not None else "n/a"
    parts = [f"relative RMSE {comparison.relative_rmse_all:.4f}",
             f"mean relative error {comparison.mean_relative_error_all:.4f}", f"HDR-FLIP {flip}"]
    one = "   ".join(parts)
    return [one] if 6 * len(one) + 4 <= width else parts


def run_command(args) -> int:
    """``rtsss compare`` (its arguments parsed by rtsss.cli): prints the metrics, writes the PNGs asked for."""
    from pathlib import Path

    from ._outputs import check_outputs
    from .imageio import read_exr, read_image, write_png_srgb8

    outputs = [p for p in (args.heatmap, args.side_by_side) if p]
    if len(outputs) == 2 and Path(outputs[0]).resolve() == Path(outputs[1]).resolve():
        raise ValueError(f"{outputs[0]}: --heatmap and --side-by-side name the same file")
    check_outputs(outputs, (args.test, args.reference))   # never over an input, before any work
    for flag, p in (("--heatmap", args.heatmap), ("--side-by-side", args.side_by_side)):
        if p and Path(p).suffix.lower() != ".png":   # (PNG bytes under another name misled every reader)
            raise ValueError(f"{flag} {p}: writes a PNG; name it .png")
    images = []
    for path in (args.test, args.reference):
        if not Path(path).exists():
            raise ValueError(f"{path}: no such file")
        if Path(path).suffix.lower() != ".exr":   # HDR, PNG, JPEG: their colour (sRGB decoded to linear)
            if args.layer != "color":
                raise ValueError(f"{path}: --layer {args.layer} needs an EXR; this image has only its colour")
            images.append(read_image(path))
            continue
        layers = read_exr(path)
        if args.layer not in layers:
            raise ValueError(f"{path}: no layer '{args.layer}' (has: {', '.join(sorted(layers))})")
        images.append(layers[args.layer])
    display = [Path(p).suffix.lower() in (".png", ".jpg", ".jpeg") for p in (args.test, args.reference)]
    if display[0] != display[1]:   # rtsss render's PNG is tone-mapped (ACES by default): not the EXR's values
        import warnings
        shown = args.test if display[0] else args.reference
        warnings.warn(f"{shown} is a display image (tone-mapped, sRGB) and the other a linear one: the metrics "
                      f"measure the tone mapping too (compare the EXR beside it, or two images of one kind)",
                      RuntimeWarning, stacklevel=2)
    c = compare_images(images[0], images[1], with_flip=not args.no_flip)
    print(c.to_json() if args.json else c.summary())
    if args.heatmap:
        write_png_srgb8(args.heatmap, error_heatmap(images[0], images[1], args.vmax))
    if args.side_by_side:
        write_png_srgb8(args.side_by_side, side_by_side(images[0], images[1], args.vmax, args.exposure,
                                                        comparison=c))
    return 0
