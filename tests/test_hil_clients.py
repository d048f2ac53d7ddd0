"""Clients shaped like Quanser's public python/hardware examples, run unchanged by `fivebar hil run`.

Quanser's scripts themselves cannot be fetched at test time; tests/hil_clients/ holds the
project's paraphrases (same calls, same order, same buffer types; docs/hil.md maps each to
its example). Bounded runs pass a sample or iteration count on the command line.
"""
import io
import re
import sys
import warnings
from pathlib import Path

import pytest

from fivebar.runtime import quarc
from test_hil_cli import _parser

CLIENTS = Path(__file__).resolve().parent / "hil_clients"


def run_client(name, *args, options=(), monkeypatch=None):
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n"))  # the examples end with input("Press Enter ...")
    argv = ["hil", "run", *options, str(CLIENTS / name), *map(str, args)]
    parsed = _parser().parse_args(argv)
    return parsed.func(parsed)


def test_position_control_runs_away_into_the_stops_and_finishes(monkeypatch, capsys):
    # Quanser's sign (for the SRV02) is positive feedback on joint 11: the robot ends at its stop.
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        assert run_client("position_control.py", "q2_usb", 800, options=("--timing", "lockstep"),
                          monkeypatch=monkeypatch) == 0
    out = capsys.readouterr().out
    assert "Unable" not in out and "samples 800" in out
    final = float(re.search(r"final position (-?[\d.]+) deg", out).group(1))
    # psi11 = 150 deg + final: at the 0 deg stop, or short of it where the mechanism met its
    # stop before the singularity first (held against it, sliding along it under the drive).
    assert -150.2 <= final <= -145.0
    assert any(issubclass(w.category, quarc.PlantStopWarning) for w in seen)


def test_position_control_with_the_five_bar_sign_stays_near_the_command(monkeypatch, capsys):
    assert run_client("position_control.py", "q4", 3000, 1, options=("--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    out = capsys.readouterr().out
    final = float(re.search(r"final position (-?[\d.]+) deg", out).group(1))
    command = 45 * __import__("math").sin(2 * __import__("math").pi * 0.5 * 3.0)  # the sine at t = 3 s
    assert abs(final - command) < 15.0  # P control with friction follows the +-45 deg sine roughly


def test_task_read_prints_every_sample(monkeypatch, capsys):
    assert run_client("task_read.py", "q4", 6, options=("--timing", "auto"), monkeypatch=monkeypatch) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("ADC")]
    assert len(lines) == 6 and all("ENC #1:" in ln for ln in lines)


def test_task_read_continuously_until_stopped(monkeypatch, capsys):
    assert run_client("task_read.py", "q2_usb", "infinite", 5, options=("--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    assert sum(ln.startswith("ADC") for ln in capsys.readouterr().out.splitlines()) == 5


def test_string_property_of_each_board_and_the_error_of_an_unknown_one(monkeypatch, capsys):
    for board in ("q4", "q8_usb", "q2_usb"):
        assert run_client("string_property.py", board, monkeypatch=monkeypatch) == 0
        assert f"Serial number for {board}: EMU-" in capsys.readouterr().out
    assert run_client("string_property.py", monkeypatch=monkeypatch) == 0  # its default qube_servo2_usb
    out = capsys.readouterr().out
    assert "Unable to open board." in out and "q2_usb" in out  # the message names the emulated boards
    assert run_client("string_property.py", options=("--board", "q4"), monkeypatch=monkeypatch) == 0
    assert "Serial number for qube_servo2_usb: EMU-Q4-0" in capsys.readouterr().out


@pytest.mark.parametrize("call", ["read_encoder", "read_analog", "write_analog"])
def test_performance_loops(call, monkeypatch, capsys):
    assert run_client("performance.py", "q2_usb", 2000, call, options=("--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    out = capsys.readouterr().out
    assert f"2000 iterations of HIL.{call}" in out
    per_call = float(re.search(r"\(([\d.]+) usecs per call\)", out).group(1))
    assert per_call > 0


def test_immediate_reads_and_writes(monkeypatch, capsys):
    assert run_client("immediate_io.py", "q2_usb", monkeypatch=monkeypatch) == 0
    out = capsys.readouterr().out
    assert "Unable" not in out and "digital back: [0, 1, 0, 1]" in out


def test_task_write_runs_its_samples_through_the_outputs(monkeypatch, capsys):
    assert run_client("task_write.py", "q8_usb", 1500, options=("--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    assert "samples written 1500" in capsys.readouterr().out


def test_task_write_continuously_until_stopped(monkeypatch, capsys):
    assert run_client("task_write.py", "q8_usb", "infinite", 1200, options=("--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    assert "samples written 1200" in capsys.readouterr().out


def test_amplifier_enable_client_on_another_board(monkeypatch, capsys):
    # A QUBE-shaped client: its digital output 0 enables the amplifier on the QUBE.
    assert run_client("enable_control.py", 1500, options=("--board", "q4", "--timing", "lockstep"),
                      monkeypatch=monkeypatch) == 0
    out = capsys.readouterr().out
    assert "Unable" not in out and "final" in out


def test_the_sleep_paced_example_runs_unchanged_and_approaches_its_target(monkeypatch, capsys):
    script = Path(__file__).resolve().parents[1] / "examples" / "hil_sleep_paced.py"
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    parsed = _parser().parse_args(["hil", "run", str(script), "140", "40", "1.5"])
    assert parsed.func(parsed) == 0
    out = capsys.readouterr().out
    got = [float(v) for v in re.findall(r"= (-?[\d.]+) deg", out)]
    # From (150, 30), 10 deg away on each joint. How much plant time 1.5 s of wall clock buys
    # depends on the machine (a plant slower than real time slows its clock), so: closer, not there.
    assert len(got) == 2 and abs(got[0] - 140.0) < 8.0 and abs(got[1] - 40.0) < 8.0
    assert got[0] < 150.0 - 2.0 and got[1] > 30.0 + 2.0
