"""The command line's progress line: counts, rates and durations as text, and the reporter that the
renderer's progress callback drives."""

from __future__ import annotations

import math
import time


def format_duration(seconds) -> str:
    """``m:ss`` or ``h:mm:ss``; ``--:--`` when unknown (None, inf, NaN)."""
    if seconds is None or not math.isfinite(seconds):
        return "--:--"
    s = int(round(max(seconds, 0.0)))
    h, s = divmod(s, 3600)
    m, s = divmod(s, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


def format_rate(per_second: float) -> str:
    """A rate to 3 significant digits with an SI prefix: ``950``, ``12.3 k``,
    ``4.56 M``, ``1.2 G`` (``3400 G`` beyond)."""
    for factor, prefix in ((1e9, " G"), (1e6, " M"), (1e3, " k")):
        if per_second >= 0.9995 * factor:  # what rounds to 1.00 or more
            v = per_second / factor
            return f"{v:.3g}{prefix}" if v < 999.5 else f"{v:.0f}{prefix}"
    return f"{per_second:.0f}"


def progress_fraction(done: int, total: int, elapsed: float, time_limit: float | None = None) -> float:
    """The share of the render done, in [0, 1]: of its samples, or with a time limit of its time where that is
    ahead (a render until the clock stops it counts towards a sample count it will not reach)."""
    fraction = min(max(done / total, 0.0), 1.0) if total > 0 else 1.0
    if time_limit:
        fraction = max(fraction, min(max(elapsed / time_limit, 0.0), 1.0))
    return fraction


def format_progress(done: int, total: int, elapsed: float, samples_per_unit: float = 1.0,
                    bar_width: int = 24, time_limit: float | None = None) -> str:
    """One progress line: bar (omitted when bar_width is 0), percent, pixel
    samples per second, elapsed and estimated time left.

    ``done`` and ``total`` are in the units of the render's progress callback;
    ``samples_per_unit`` converts them to pixel samples. With ``time_limit``
    (seconds), the percent and the time left are the clock's where the limit
    comes before the last sample.
    """
    fraction = progress_fraction(done, total, elapsed, time_limit)
    rate = done * samples_per_unit / elapsed if elapsed > 0 else 0.0
    left = elapsed * (total - done) / done if done > 0 else None
    if time_limit:
        clock = max(time_limit - elapsed, 0.0)
        left = clock if left is None else min(left, clock)
    text = (f"{100 * fraction:3.0f}%  {format_rate(rate)} samples/s  elapsed {format_duration(elapsed)}"
            f"  left {format_duration(left)}")
    if bar_width <= 0:
        return text
    filled = int(fraction * bar_width)
    return f"[{'#' * filled}{'-' * (bar_width - filled)}] {text}"


class ProgressReporter:
    """The render's ``progress(done, total)`` callback.

    On a terminal it redraws one line with ``\\r`` (at most 10 times a
    second); otherwise it prints a line at every 10 %. It returns False
    (stop) once ``stop()`` is true. ``pixel_samples`` is the whole render's
    number of pixel samples (width x height x spp): whatever unit ``done`` and
    ``total`` count in (pixel samples, passes), the rate is in pixel samples.
    ``time_limit`` (seconds): the render's, whose clock the percent follows
    where it comes first (format_progress).
    """

    def __init__(self, stream, pixel_samples: int, stop=lambda: False, clock=time.perf_counter,
                 time_limit: float | None = None):
        self.stream, self.pixel_samples, self.stop, self.clock = stream, pixel_samples, stop, clock
        self.time_limit = time_limit
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.start = clock()
        self.last_draw = -math.inf
        self.last_decile = 0
        self.width = 0

    def begin(self):
        """Restarts the clock: rtsss.render calls it when its passes start (and its time limit's clock), so the
        scene's loading and conversion before them count neither in the rate nor against the limit."""
        self.start = self.clock()

    def __call__(self, done, total) -> bool:
        now = self.clock()
        elapsed = now - self.start
        per_unit = self.pixel_samples / total if total > 0 else 0.0
        if self.tty:
            if now - self.last_draw >= 0.1 or done >= total:
                line = "rtsss: " + format_progress(done, total, elapsed, per_unit, time_limit=self.time_limit)
                self.stream.write("\r" + line.ljust(self.width))
                self.stream.flush()
                self.width, self.last_draw = len(line), now
        else:
            decile = int(10 * progress_fraction(done, total, elapsed, self.time_limit))
            if decile > self.last_decile:
                self.last_decile = decile
                line = format_progress(done, total, elapsed, per_unit, bar_width=0, time_limit=self.time_limit)
                self.stream.write(f"rtsss: {line}\n")
                self.stream.flush()
        return not self.stop()

    def finish(self):
        """Ends the redrawn line (terminals only)."""
        if self.tty and self.width:
            self.stream.write("\n")
            self.stream.flush()


def print_summary(result, exr_path, png_path, requested_spp):
    height, width = result.color.shape[:2]
    aovs = ", ".join(result.aovs)
    counts = result.aovs.get("sample_count")
    samples = float(counts.sum()) if counts is not None else float(width * height * result.spp)
    rate = samples / result.seconds if result.seconds > 0 else 0.0
    if exr_path is not None:
        print(f"wrote {exr_path} ({aovs})")
    print(f"wrote {png_path}")
    spp = f"{result.spp} spp" if result.spp == requested_spp else f"{result.spp} of {requested_spp} spp"
    if counts is not None:
        spp = (f"adaptive: {samples / (width * height):.1f} spp on average ({int(counts.min())} to "
               f"{int(counts.max())}, of {requested_spp})")
    # Flushed here, before main() returns: a Ctrl-C in the interpreter's shutdown (the process killed by SIGINT,
    # its outputs whole) would lose the report from a piped, block-buffered stdout. (The CI failure this was first
    # written for, exit -2 with nothing on stdout, was a SIGINT before Python's own handler existed: the test's
    # timing, mended in tests/test_hardening.py.)
    print(f"{width}x{height}, {spp}, integrator {result.integrator}, {result.seconds:.2f} s "
          f"({format_rate(rate)} samples/s)", flush=True)
    st = getattr(result, "stats", None) or {}
    if st.get("mean_frame_ms"):  # GPU: progressive frames of one sample per pixel
        print(f"{st['device']}: {st['mean_frame_ms']:.2f} ms per frame ({1000.0 / st['mean_frame_ms']:.1f} frames/s), "
              f"BVH build {st['build_ms']:.0f} ms, {st['device_bytes'] / 2**20:.0f} MiB on the device")
    if result.denoiser:
        d = result.denoiser
        print(f"denoised with Open Image Denoise {d['oidn']} on the {d['device'].upper()} ({d['inputs']}) in "
              f"{d['seconds']:.2f} s")
