"""The command line's handling of Ctrl-C (SIGINT) and SIGTERM, phase by phase (docs/renderer.md, "The
command line and its files"): loading, rendering (StopOnCtrlC) and writing (Interrupts.writing)."""

from __future__ import annotations

import contextlib
import signal
import sys


class StopOnCtrlC:
    """While active, the first Ctrl-C (SIGINT) only sets ``requested``; the
    handler then reverts to the system default, so a second Ctrl-C kills the
    process at once. The previous handler is restored on exit. Outside the
    main thread (where signals can't be handled) it does nothing."""

    def __init__(self, stream=None, action: str = "stopping after the pass in progress"):
        self.stream, self.requested, self.previous, self.action = stream or sys.stderr, False, None, action

    def __enter__(self):
        with contextlib.suppress(ValueError):  # not the main thread
            self.previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def _handle(self, signum, frame):
        self.requested = True
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        newline = "\n" if getattr(self.stream, "isatty", lambda: False)() else ""  # end the progress bar's line
        self.stream.write(f"{newline}rtsss: {self.action} (Ctrl-C again to abort)\n")
        self.stream.flush()

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False


class Interrupts:
    """Ctrl-C (SIGINT) at every moment of a command (docs/renderer.md, "The command line and its files"):

    * while loading (imports, the scene, its files) it raises KeyboardInterrupt, which main() reports as
      "interrupted", exit status 130; a library that swallows it (trimesh wraps its optional imports in
      ``except BaseException``) cannot lose it, because ``requested`` stays set and is checked after loading;
    * while rendering, StopOnCtrlC takes over (stop after the pass in progress, write the image, 130);
    * while writing outputs (``writing()``) it is only noted: the write finishes, then the command exits 130.

    SIGTERM raises SystemExit(143), so a write in progress removes its temporary file."""

    requested = False

    @classmethod
    def install(cls):
        """Installs the handlers; returns the previous ones (for restore). None outside the main thread."""
        cls.requested = False
        try:
            return signal.signal(signal.SIGINT, cls._raise), signal.signal(signal.SIGTERM, cls._terminate)
        except ValueError:  # not the main thread (an embedding host): leave its handlers
            return None

    @staticmethod
    def restore(previous):
        if previous is not None:
            signal.signal(signal.SIGINT, previous[0])
            signal.signal(signal.SIGTERM, previous[1])

    @classmethod
    def _raise(cls, signum, frame):
        cls.requested = True
        # Not raised inside the import machinery or a finaliser: Python would report the exception as
        # "Exception ignored in ..." with a traceback (a weakref callback of importlib's module locks was
        # hit under ASan's slower start) and carry on; the request is honoured at the next check instead.
        code = getattr(frame, "f_code", None)
        if code is not None and (code.co_filename.startswith("<frozen importlib") or code.co_name == "__del__"):
            return
        raise KeyboardInterrupt

    @staticmethod
    def _terminate(signum, frame):
        raise SystemExit(128 + signal.SIGTERM)

    @classmethod
    def check(cls):
        """Raises KeyboardInterrupt if a Ctrl-C came and was swallowed."""
        if cls.requested:
            raise KeyboardInterrupt

    @classmethod
    @contextlib.contextmanager
    def writing(cls):
        def note(signum, frame):
            cls.requested = True
            print("\nrtsss: finishing the write, then stopping", file=sys.stderr, flush=True)

        previous = None
        with contextlib.suppress(ValueError):
            previous = signal.signal(signal.SIGINT, note)
        try:
            yield
        finally:
            if previous is not None:
                signal.signal(signal.SIGINT, previous)
