"""The demo's identification stage: identify an emulated rig, print identified against true values."""
from __future__ import annotations

from pathlib import Path

__all__ = ["identification_stage"]


def identification_stage(robot, out, progress, duration: float = 10.0) -> dict:
    """Excite an emulated 'real' robot (the demo robot 10-50 % off in masses, rotor inertia and
    friction; see targets.nominal_and_truth) for ``duration`` s through the emulated Q4 and
    identify it from the demo robot's description; writes ``out/identification/``."""
    from .. import quarc
    from ..robot import Robot
    from .api import excite, identify_log
    from .output import description_toml
    from .targets import nominal_and_truth, true_values

    folder = Path(out) / "identification"
    folder.mkdir(parents=True, exist_ok=True)
    nominal, truth = nominal_and_truth(robot.parameters)
    rn = Robot(nominal, backend=robot.backend, model=robot.model)
    rt = Robot(truth, backend=robot.backend, model=robot.model)
    (folder / "nominal.toml").write_text(description_toml(nominal, {}, nominal), encoding="utf-8")
    (folder / "truth.toml").write_text(description_toml(truth, {}, nominal), encoding="utf-8")
    progress(f"identification: exciting the emulated rig for {duration:g} s")
    ex, _ = excite(folder / "excitation.csv", rn, emulated=rt, duration=duration, iterations=100, progress=None)
    quarc.configure()
    data = identify_log(folder / "excitation.csv", folder, rn)
    truth_values = true_values(rt)
    print(f"\nIdentification of the emulated rig ({duration:g} s at {nominal.sample_rate:g} Hz, condition number "
          f"{data['condition_number']:.3g}): identified against true")
    rows = {}
    for name, q in data["quantities"].items():
        t = truth_values[name]
        rel = f"{100 * (q['value'] - t) / abs(t):+6.2f} %" if t else f"{q['value'] - t:+.2e} abs"
        print(f"  {name:12s} {q['value']: .5g} +- {q['std']:.2g}  true {t: .5g}  ({rel}) {q['unit']}")
        rows[name] = {"identified": q["value"], "std": q["std"], "true": t}
    progress("identification: done")
    return {"condition_number": data["condition_number"], "holdout_rms_nm": data["holdout_rms_nm"],
            "quantities": rows, "folder": str(folder)}
