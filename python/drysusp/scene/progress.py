"""What a run shows and keeps while it goes: the progress bar and the checkpoint schedule."""

from __future__ import annotations

import sys
import time
from typing import Any

#: The scene's default options, defined once in the Rust core (``_core.scene_defaults``).


class _Checkpoints:
    """When restart files are due: every ``every_s`` wall seconds and/or ``every_steps`` steps."""

    def __init__(self, every_s: float | None, every_steps: int | None) -> None:
        self.every_s = every_s
        self.every_steps = every_steps
        self.last_time = time.perf_counter()
        self.last_steps: int | None = None
        self.written = 0
        self.seconds = 0.0
        self.size = 0

    def budget(self, chunk: int, steps: int) -> int:
        """Steps to the next chunk boundary, stopping at the next multiple of ``every_steps``."""
        if self.every_steps is None:
            return chunk
        return max(1, min(chunk, self.every_steps - steps % self.every_steps))

    def due(self, steps: int) -> bool:
        if (
            self.every_steps is not None
            and steps % self.every_steps == 0
            and steps != self.last_steps
        ):
            return True
        return self.every_s is not None and time.perf_counter() - self.last_time >= self.every_s

    def done(self, steps: int, seconds: float, size: int) -> None:
        self.last_time = time.perf_counter()
        self.last_steps = steps
        self.written += 1
        self.seconds += seconds
        self.size = max(self.size, size)

    def report(self) -> dict[str, Any]:
        """For the metadata: restart files written, wall seconds spent on them, largest bytes."""
        return {"written": self.written, "wall_time_s": self.seconds, "largest_bytes": self.size}


def _curve_columns() -> tuple[tuple[str, str], ...]:
    from ..io import CURVE_COLUMNS

    return CURVE_COLUMNS


class _Progress:
    """Progress on stderr, updated once per chunk of Rust work.

    On a terminal a bar per stage (relaxation steps out of the most allowed, then the pressure
    out of ``p_max``) when tqdm is installed, else a redrawn line; not on a terminal (a log file)
    a new line every few seconds. tqdm is optional: ``pip install tqdm`` turns the bars on.
    """

    def __init__(self, enabled: bool, p_max: float | None = None) -> None:
        self.enabled = enabled and sys.stderr is not None
        self._last = 0.0
        # On a terminal the line is redrawn; in a log file a new line every few seconds.
        self._tty = bool(self.enabled and sys.stderr.isatty())
        self._every = 0.2 if self._tty else 5.0
        self._tqdm = _tqdm() if self._tty else None
        self._p_max = p_max
        self._bar: Any = None
        self._stage = ""

    def _stage_bar(self, stage: str, value: float, **options: Any) -> Any:
        if self._stage != stage:
            self._close_bar()
            self._stage = stage
            self._bar = self._tqdm(
                initial=value, file=sys.stderr, dynamic_ncols=True, leave=True, **options
            )
        return self._bar

    def _close_bar(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self._stage = ""

    def note(self, text: str) -> None:
        if self.enabled:
            if self._bar is not None:
                self._close_bar()
                print(text, file=sys.stderr, flush=True)
            else:
                # After a redrawn line, on a line of its own; the next stage's timer starts afresh.
                print(
                    ("\n" if self._tty and self._last > 0 else "") + text,
                    file=sys.stderr,
                    flush=True,
                )
            self._last = 0.0

    def relaxing(
        self, steps: int, max_steps: int, elapsed: float, criteria: dict[str, Any] | None = None
    ) -> None:
        """``criteria``: the core's relaxation progress (displacement and force_ratio with their
        tolerances), shown after the steps."""
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        shown = (
            ""
            if criteria is None
            else f"   displacement {criteria['displacement']:.2e} m "
            f"(< {criteria['displacement_tolerance']:.0e})   force ratio "
            f"{criteria['force_ratio']:.2e} (< {criteria['force_tolerance']:.0e})"
        )
        if self._tqdm is not None:
            bar = self._stage_bar("relaxing", steps, total=max_steps, desc="relaxing", unit="step")
            if shown:
                bar.set_postfix_str(shown.strip(), refresh=False)
            bar.update(steps - bar.n)
            return
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}relaxing: {steps:9d} of at most {max_steps} steps{shown}   "
            f"{elapsed:6.1f} s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def update(self, pressure: float, water_loss: float, steps: int, elapsed: float) -> None:
        if not self.enabled or elapsed - self._last < self._every:
            return
        self._last = elapsed
        rate = steps / elapsed if elapsed > 0 else 0.0
        if self._tqdm is not None:
            kpa = pressure / 1e3
            shape: dict[str, Any] = (
                {"unit": "kPa"}
                if self._p_max is None
                else {
                    "total": self._p_max / 1e3,
                    "bar_format": "{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.0f} kPa "
                    "[{elapsed}<{remaining}{postfix}]",
                }
            )
            bar = self._stage_bar("drying", kpa, desc="drying", **shape)
            bar.set_postfix_str(
                f"water loss {water_loss:.4f} kg/m^2, {steps} steps, {rate:.0f} steps/s",
                refresh=False,
            )
            bar.update(kpa - bar.n)
            return
        sys.stderr.write(
            f"{chr(13) if self._tty else ''}p = {pressure / 1e3:7.2f} kPa   water loss = {water_loss:.4f} kg/m^2   "
            f"steps = {steps:9d}   {rate:9.0f} steps/s{'' if self._tty else chr(10)}"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self._bar is not None:
            self._close_bar()
        elif self._tty:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _tqdm() -> Any:
    """tqdm's bar class, or None where tqdm is not installed (the line display then)."""
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm
