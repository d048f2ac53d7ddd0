"""The emulated cards and their channel sets.

Sources: Quanser's HIL SDK card pages (docs.quanser.com/hil_sdk/documentation/<card>.html)
for the Q8-USB's three hardware clocks (clock 0 up to 1 kHz, 8 kHz with the fast update
rate), its eight 16-bit analog inputs (+-10 V or +-5 V) and eight analog outputs with a
programmable range; shared/QUANSER-HIL.md for the Q4 (4 encoders, 24-bit counters; 4
analog outputs, +-10 V, 12-bit; 4 analog inputs, +-10 V, 14-bit; 2 hardware clocks).
Everything else here -- digital line counts, PWM and "other" channels, the Q2-USB's set,
which output ranges and quadrature modes each card takes -- is an assumption, listed as
such in docs/hil.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Board", "BOARDS", "board_names"]

_BIPOLAR10 = (-10.0, 10.0)
_BIPOLAR5 = (-5.0, 5.0)
_UNIPOLAR10 = (0.0, 10.0)
_UNIPOLAR5 = (0.0, 5.0)


@dataclass(frozen=True)
class Board:
    """One card type: channel counts, ranges, clocks and identification."""

    type: str
    product: str
    analog_inputs: int
    analog_outputs: int
    encoders: int
    digital: int                     # bidirectional lines, inputs after open
    pwm_outputs: int
    other_inputs: tuple = ()         # e.g. 14000.. encoder velocities (counts/s)
    other_outputs: tuple = ()
    hardware_clocks: int = 2
    clock_max_hz: tuple = ()         # per hardware clock; fast-rate limit as the second entry of a pair
    ai_ranges: tuple = (_BIPOLAR10,)
    ao_ranges: tuple = (_BIPOLAR10,)
    ai_bits: int = 16
    ao_bits: int = 16
    quadrature_modes: tuple = (0, 1, 2, 4)
    product_id: int = 0
    fast_rate_hz: float | None = None  # HARDWARE_CLOCK_0 limit with update_rate=fast
    options: tuple = field(default=())


#: The cards' USB vendor ID as the emulator reports it (IntegerProperty.VENDOR_ID). An assumption,
#: as are the product IDs below: no public source gives Quanser's real ones (docs/hil.md,
#: "The Q8-USB's vendor and product IDs", says where we looked); 0x5143 is "QC" in ASCII.
VENDOR_ID = 0x5143

BOARDS = {
    "q4": Board("q4", "Q4", analog_inputs=4, analog_outputs=4, encoders=4, digital=16, pwm_outputs=0,
                hardware_clocks=2, clock_max_hz=(100_000.0, 100_000.0),
                ai_ranges=(_BIPOLAR10,), ao_ranges=(_BIPOLAR10, _BIPOLAR5, _UNIPOLAR10, _UNIPOLAR5),
                ai_bits=14, ao_bits=12, quadrature_modes=(0, 1, 2, 4), product_id=0x0004),
    "q8_usb": Board("q8_usb", "Q8-USB", analog_inputs=8, analog_outputs=8, encoders=8, digital=8, pwm_outputs=8,
                    other_inputs=tuple(range(14000, 14008)), hardware_clocks=3,
                    clock_max_hz=(1000.0, 100_000.0, 100_000.0), fast_rate_hz=8000.0,
                    ai_ranges=(_BIPOLAR10, _BIPOLAR5), ao_ranges=(_BIPOLAR10, _BIPOLAR5, _UNIPOLAR10, _UNIPOLAR5),
                    ai_bits=16, ao_bits=16, quadrature_modes=(4,), product_id=0x0508,
                    options=("update_rate",)),
    "q2_usb": Board("q2_usb", "Q2-USB", analog_inputs=2, analog_outputs=2, encoders=2, digital=8, pwm_outputs=2,
                    other_inputs=(14000, 14001), hardware_clocks=2, clock_max_hz=(1000.0, 100_000.0),
                    fast_rate_hz=8000.0, ai_ranges=(_BIPOLAR10,), ao_ranges=(_BIPOLAR10,),
                    ai_bits=12, ao_bits=12, quadrature_modes=(4,), product_id=0x0502,
                    options=("update_rate",)),
}


def board_names() -> str:
    return ", ".join(f'"{k}" ({b.product})' for k, b in BOARDS.items())
