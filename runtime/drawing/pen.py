"""A pen lift on a spare output of the board: raised on travel, lowered on strokes.

The Quanser five-bar has no pen axis; a servo (PWM output) or a solenoid (digital output)
on a spare channel of the board lifts the pen. :class:`PenLift` names the channel, the
values written for "up" and "down" and the time the pen takes to move (``delay_s``): the
plan holds the tool still that long at every pen change (:func:`.trajectory.time_parametrise`),
and the client writes the output at the first sample of each change. Without a pen lift
the travel moves are drawn too; the ordering keeps them short and the summary says so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dxf import DrawingError

__all__ = ["PenLift", "parse_pen_lift"]


@dataclass(frozen=True)
class PenLift:
    """kind "digital" (up/down: 1/0, a solenoid) or "pwm" (up/down: duty cycles, a hobby
    servo); channel: the board's output channel; delay_s: time to raise or lower (s)."""

    kind: str = "digital"
    channel: int = 0
    up: float = 1.0
    down: float = 0.0
    delay_s: float = 0.15

    def __post_init__(self):
        if self.kind not in ("digital", "pwm"):
            raise DrawingError(f"pen lift kind must be 'digital' or 'pwm', got {self.kind!r}")
        if not (isinstance(self.channel, (int, np.integer)) and not isinstance(self.channel, bool)
                and 0 <= self.channel < 64):
            raise DrawingError(f"pen lift channel must be an integer 0-63, got {self.channel!r}")
        if not (np.isfinite(self.delay_s) and 0 <= self.delay_s <= 5):
            raise DrawingError(f"pen lift delay must be 0-5 s, got {self.delay_s!r}")
        for name in ("up", "down"):
            v = getattr(self, name)
            lo, hi = (0, 1)
            if not (np.isfinite(v) and lo <= v <= hi):
                raise DrawingError(f"pen lift {name} must be in [0, 1] ({'duty cycle' if self.kind == 'pwm' else '0 or 1'}), "
                                   f"got {v!r}")

    def setup(self, card, amplifier_enable=None):
        """Make the channel an output (digital) on an open card; refuse the amplifier's gate."""
        if self.kind == "digital" and amplifier_enable is not None and self.channel == amplifier_enable:
            raise DrawingError(f"pen lift channel {self.channel} is the amplifier enable line")
        if self.kind == "digital":
            card.set_digital_directions(None, 0, np.array([self.channel], np.uint32), 1)

    def write(self, card, pen_down: bool):
        """Write "down" (drawing) or "up" (travel)."""
        ch = np.array([self.channel], np.uint32)
        value = self.down if pen_down else self.up
        if self.kind == "digital":
            card.write_digital(ch, 1, np.array([int(round(value))], np.int8))
        else:
            card.write_pwm(ch, 1, np.array([float(value)], np.float64))

    def as_dict(self) -> dict:
        return {"kind": self.kind, "channel": int(self.channel), "up": float(self.up), "down": float(self.down),
                "delay_s": float(self.delay_s)}


def parse_pen_lift(text: str) -> PenLift:
    """'digital:CH[:DELAY_S]' or 'pwm:CH[:DELAY_S[:UP:DOWN]]' -> PenLift."""
    parts = text.split(":")
    try:
        kind, ch = parts[0], int(parts[1])
        delay = float(parts[2]) if len(parts) > 2 else 0.15
        up, down = (float(parts[3]), float(parts[4])) if len(parts) > 4 else ((0.10, 0.05) if kind == "pwm" else (1, 0))
    except (IndexError, ValueError):
        raise DrawingError(f"--pen-lift must be digital:CHANNEL[:DELAY_S] or pwm:CHANNEL[:DELAY_S[:UP:DOWN]], "
                           f"got {text!r}") from None
    return PenLift(kind, ch, up, down, delay)
