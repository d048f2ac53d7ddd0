"""docs/singularity.md, generated: the page's text filled with the numbers of its record.

Every measured number on the page comes from docs/singularity.json, which
``make singularity-doc`` writes (bench/crossing.py --record, with the figure), so none can
go stale:

    python -m fivebar.runtime.crossing.doc            # render docs/singularity.md from the record
    python -m fivebar.runtime.crossing.doc --check    # exit 1 when the page is not what the record gives
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..docblock import splice

__all__ = ["render", "render_readme", "main", "DOC", "RECORD", "README"]

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "singularity.md"
RECORD = ROOT / "docs" / "singularity.json"
README = ROOT / "README.md"
#: The README's numbers of this page sit between these markers (rendered here, checked by --check).
README_MARKERS = ("<!-- singularity-numbers: rendered from docs/singularity.json by `make singularity-doc` -->",
                  "<!-- end of the singularity numbers -->")


def render_readme(rec: dict) -> str:
    """The README's paragraph of measured numbers, markers included."""
    fine, pin, speed = rec["per_step"][-1], rec["pinocchio"], rec["speed"]
    rig = rec["planner"]["mountings"]["vertical"]["rig"]
    pin_text = "" if "skipped" in pin else f", Pinocchio's constrained dynamics within {_e(pin['max_difference_rad'])} rad"
    return f"""{README_MARKERS[0]}
In that case over 0.3 s at 10 µs steps: closure {_e(fine['closure_position_max_m'])} m,
energy balance {_e(fine['energy_drift_max_J'])} J{pin_text}; the generated loop runs 3 s at 0.1 ms at
{speed['real_time_per_run_1']:.0f}x real time for one run and {speed['real_time_per_run_64']:.0f}x per run in a batch of 64 across its lanes, by the
wall clock ({rec['machine']['cores']} cores, load {speed['load_average_before']:.1f}). On the emulated rig without its stops
(`fivebar.runtime.crossing.FullRig`: DAC, drive, gearbox and rotors, friction, encoders) the
planned vertical crossing changes mode at {rig['mode_changes_s'][0]:.4f} s (planned {rig['t_singular_s']:.4f} s) with at most
{rig['max_volts_V']:.1f} V of ±{rig['dac_range_V']:.0f} V (`track_crossing`).
{README_MARKERS[1]}"""


def _e(x):
    return f"{x:.1e}".replace("e-0", "e-").replace("e+0", "e")


def render(rec: dict) -> str:
    case, pin, speed, plan = rec["case"], rec["pinocchio"], rec["speed"], rec["planner"]
    machine = rec["machine"]
    steps = "\n".join(
        f"| {r['dt_s'] * 1e3:g} ms | {_e(r['closure_position_max_m'])} m | {_e(r['closure_velocity_max_m_s'])} m/s "
        f"| {_e(r['energy_drift_max_J'])} J | {r['mode_changes_s'][0]:.6f} s | {int(r['projection_calls_max'])} |"
        for r in rec["per_step"])
    fine = rec["per_step"][-1]
    if "skipped" in pin:
        pin_text = f"Pinocchio was not installed when the record was made ({pin['skipped']})."
    else:
        pin_text = (f"Pinocchio {pin['version']}'s `constraintDynamics` (a 3-D point constraint between the chain ends), "
                    f"integrated by {pin['integrator']} ({pin['evaluations']} evaluations), differs from the run at "
                    f"{fine['dt_s'] * 1e3:g} ms by at most **{_e(pin['max_difference_rad'])} rad** over the 0.3 s.")
    rows = []
    for name, m in plan["mountings"].items():
        ff, rig, qu = m["exact_feedforward"], m["rig_1kHz_dac"], m["quintic"]
        rows.append(
            f"| {name} | {m['duration_s']:.3g} s, crossing at {m['t_singular_s']:.3g} s | {_e(m['relative_residual'])} "
            f"| {m['peak_torque_N_m']:.3g} N m (drive: {m['drive_range_N_m']:.3g}) "
            f"| {_e(ff['max_deviation_rad'])} rad, {len(ff['mode_changes_s'])} change at {ff['mode_changes_s'][0]:.4g} s "
            f"| {_e(rig['max_deviation_rad'])} rad, {len(rig['mode_changes_s'])} change(s) "
            f"| refused: residual {qu['relative_residual']:.2g}; "
            + ", ".join(f"{g['max_torque_N_m']:.3g} N m at {_e(g['from_t_s_s'])} s" for g in qu["torque_growth"]) + " |")
    plan_rows = "\n".join(rows)
    exact_ok = all(len(m["exact_feedforward"]["mode_changes_s"]) == 1 for m in plan["mountings"].values())
    dac_text = ("With the exact torque the simulator follows every plan through the singularity and reports one "
                "mode change at the planned instant. " if exact_ok else "")
    clauses = []
    rc = plan["rig_constants"]
    for name, m in plan["mountings"].items():
        within = m["peak_torque_N_m"] <= m["drive_range_N_m"]
        below_step = m["peak_torque_N_m"] < rc["dac_step_joint_N_m"]
        dac = m["rig_1kHz_dac"]
        follows = len(dac["mode_changes_s"]) == 1 and dac["max_deviation_rad"] < 1e-2
        clauses.append(f"the {name} plan "
                       + ("needs less torque than one step of the DAC and " if below_step else
                          "needs no more torque than the drive has and " if within else
                          "needs more torque than the drive has, is clipped, and ")
                       + (f"crosses, {_e(dac['max_deviation_rad'])} rad off the plan" if follows else
                          f"does not follow it ({_e(dac['max_deviation_rad'])} rad off, "
                          f"{len(dac['mode_changes_s'])} mode change(s))"))
    dac_text += (f"Through a 1 kHz zero-order hold and the {rc['dac_bits']}-bit DAC (Table 9's torque-to-voltage relation and the "
                 f"1:{rc['gear_ratio']:.0f} gearbox, clipped to the drive's range) and nothing else -- no friction, no rotors, no "
                 "feedback -- " + "; ".join(clauses) + ".")
    dac_text = dac_text.strip()
    rig_rows = []
    for name, m in plan["mountings"].items():
        for key, label in (("rig", ""), ("rig_planner_choice", " (the planner's own choice)")):
            if key not in m:
                continue
            r = m[key]
            changes = ", ".join(f"{x:.4f} s" for x in r["mode_changes_s"]) or "none"
            rig_rows.append(
                f"| {name}{label} | {r['duration_s']:.3g} s, crossing at {m[key].get('t_singular_s', m['t_singular_s']):.3g} s "
                f"| {len(r['mode_changes_s'])}: {changes} | {_e(r['max_error_rad'])} rad ({_e(r['max_encoder_error_rad'])} by the encoders) "
                f"| {r['max_volts_V']:.2f} V of ±{r['dac_range_V']:.0f} V, {r['saturated_samples']} samples clipped "
                f"| {_e(r['certificates']['closure_position_max_m'])} m | {_e(r['certificates']['energy_drift_max_J'])} J |")
    rig_table = "\n".join(rig_rows)
    once = [f"{name} ({m[key]['duration_s']:.3g} s)"
            for name, m in plan["mountings"].items() for key in ("rig", "rig_planner_choice")
            if key in m and len(m[key]["mode_changes_s"]) == 1
            and abs(m[key]["mode_changes_s"][0] - m[key].get("t_singular_s", m["t_singular_s"])) < 1e-3
            and m[key]["saturated_samples"] == 0]
    once_text = ("With the " + " and the ".join(once) + " plans the mode changes once on the rig, within 1 ms of the planned "
                 "instant, with the volts inside the DAC's range and the closure certified." if once else
                 "No plan changed mode once on the rig at its planned instant.")
    hz = plan["mountings"]["horizontal"]
    slow = hz.get("rig_planner_choice")
    slow_text = ""
    if slow is not None:
        slow_text = (f" The planner's own horizontal choice ({slow['duration_s']:.3g} s, peak {hz['peak_torque_N_m'] * 1e3:.2g} mN m) "
                     f"needs less torque than one DAC step ({rc['dac_step_joint_N_m'] * 1e3:.2g} mN m at the joint) and moves so slowly that "
                     f"the joints' friction (Coulomb {max(rc['coulomb_N_m']):.2g} N m, compensated only by the feed-forward's model of it) "
                     f"decides what the passive joints do near the singularity: on the rig it changes mode "
                     f"{len(slow['mode_changes_s'])} times"
                     + (" and ends where it started." if len(slow["mode_changes_s"]) % 2 == 0 else ".")
                     + " A faster plan carries its momentum through.")
    vert = plan["mountings"]["vertical"]
    gravity_text = ("Under gravity, holding the mechanism at rest near the singularity takes a torque that grows like "
                    "1/det A_p (gravity has a component along k), hence the vertical plan's short duration and its peak of "
                    f"{vert['peak_torque_N_m']:.3g} N m ({vert['peak_torque_N_m'] / vert['drive_range_N_m'] * 100:.0f} % of the "
                    "drive's range).")
    return f"""# Through the parallel singularity

<!-- GENERATED by `make singularity-doc` from docs/singularity.json: do not edit (edit runtime/crossing/doc.py). -->

The reduced model (eq 5.72) lives in the active angles of one assembly mode and divides by
det(dλ/dq_p); at a Type-2 (parallel) singularity, where links 13 and 23 are aligned, that
determinant is zero. Every reduced simulation therefore stops there with `SingularityError`
(or the step guard), correctly -- but the mechanism does not stop: it passes through and
changes assembly mode. `fivebar.runtime.fullcoord.simulate_full` (also
`fivebar.runtime.simulate.simulate_full`) follows it.

![The free five-bar under gravity before, at and after the crossing; the assembly measure; a planned crossing's torques](singularity_crossing.png)

## Formulation (derive/fullcoord.py)

State: the full coordinates q̃ = [ψ11, ψ21, ψ12, ψ22] (eq 5.31) and their rates; the loop
closure Φ(q̃) = end of chain 1 − end of chain 2 = 0 (eq 5.49) is kept as a constraint with
its Jacobian A = ∂Φ/∂q̃ (2×4, eq 5.55) and multipliers λ (N, the closure force):

    M̃ q̃'' + Aᵀ λ = τ̃ − C̃ q̃' − G̃                      (eq 5.42 with gravity; τ̃ = [τ11, τ21, 0, 0])
    A q̃'' = −A' q̃' − 2α A q̃' − β² Φ                  (the closure differentiated twice; Baumgarte)

M̃, C̃q̃' and G̃ are the model's own (derive/dynamics.py, both variants). The chains meet only
through the constraint, so M̃ is block-diagonal per chain and its inverse is two 2×2
inverses; with W = M̃⁻¹Aᵀ, u = M̃⁻¹f and the Schur complement S = A W,
λ = S⁻¹(A u − c), q̃'' = u − W λ. S stays positive definite at the Type-2 singularity: only
the passive block of A is singular there, A keeps rank 2 (it loses it only with both chains
stretched or folded at once -- status 2 if a run ever gets there). The position projection
(Gauss–Newton steps q̃ ← q̃ − Aᵀ(AAᵀ)⁻¹Φ), the least-squares velocity projection
q̃' ← q̃' − Aᵀ(AAᵀ)⁻¹Aq̃', the energies, the tool point and the assembly measure
sin(ψ21 + ψ22 − ψ11 − ψ12) (its sign is `Robot`'s assembly mode) are generated with them.

All of it goes through the same path as the model (one CSE over the module, hoisted parameter
constants, the NumPy, C99 and MATLAB printers and templates): `generated/<variant>_fullcoord.py`
(NumPy, any batch shape), `.c`/`.h` (C99; a `*_cs` family takes the cosines and sines, which
the loop computes once per state), `matlab/<variant>_fullcoord_*.m`, and
`generated/<variant>_fullcoord_loop.c` (templates/fullcoord_loop.c.j2): RK4 on (q̃, q̃', w)
with w' = τ·[ψ11', ψ21'] the inputs' work; after every step the generated `settle` (a
Gauss–Newton step, the velocity projection, and the measures of its result) until
|Φ|∞ ≤ `ptol` (1e-13 m) and |Aq̃'|∞ ≤ `vtol` (1e-12 m/s) are *measured* at the accepted
state. The kernels are inlined there branch-free with the loop's own sine and cosine
(templates/lane_trig.c.j2), and the loop is written once and emitted twice: for one run, and
for a batch laid out across lanes (8 runs at a time, structure of arrays; a projection repeats
while any lane needs it) so that the compiler vectorises across runs -- a run in a lane is
bit-identical to the same run alone (tests/test_fullcoord_lanes.py; `simulate_full(...,
lanes=False)` runs a batch one run after the other). `dynamics_cs` also takes the rotor inertia
reflected onto the active joints, and the loop has a rig mode (below). The Baumgarte gains α, β
default to 0 (the projection does the work). Operation counts are in `generated/opcount.md`.

```python
import numpy as np
from fivebar.runtime import Robot
from fivebar.runtime.fullcoord import simulate_full, SampledTorque

robot = Robot.default(gravity=(0.0, -9.81))
run = simulate_full(robot, np.radians([120.0, 60.0]), [1.0, -0.5], dt=1e-5, steps=30000, log_every=10)
run.mode_changes[0]          # instants where the assembly mode changes (s)
run.assembly                 # +1 / -1 per sample;  run.qt, run.qtd, run.tool, run.lam, run.tau
run.certificates             # closure (position, velocity), energy balance, projection calls
```

Torques: `None`, a constant (…, 2), `SampledTorque(values, period)` (zero-order hold), or a
callable `(t, qt, qtd)` evaluated at the RK4 stages (the NumPy reference engine; the C loop
takes the other three). A start on the singularity itself is given as `qt0`, `qtd0`.

## Certificates

Every result carries, over every step (not only the logged ones): the largest closure
residual at position and velocity level of the accepted states, the largest energy
imbalance |T + V − W − (T0 + V0)| and the most projection calls in a step. The issue's case --
g = (0, −9.81) m/s², start at (120°, 60°) with q̇0 = (1, −0.5) rad/s, 0.3 s, no torque:

| step | max closure | max A q̃' | max energy imbalance | mode change | projection calls |
|---:|---:|---:|---:|---:|---:|
{steps}

The energy error is RK4's (it falls as dt⁴); the motion is violent after the crossing (kinetic
energy up to {case['kinetic_max_J']:.3g} J, rates up to {case['rate_max_rad_s']:.3g} rad/s, closure
force up to {case['closure_force_max_N']:.3g} N), and at 10 µs the goals of issue 18 hold: closure
≤ 1e-12 m, energy drift ≤ 1e-10 J, the mode change at {case['mode_change_s']:.4f} s
(tests/test_fullcoord.py asserts them). The model knows no link collisions; the rig's
stops are not part of it.

**Peers.** {pin_text} `tests/test_fullcoord_peers.py` also builds the five-bar from scratch
with `sympy.physics.mechanics.LagrangesMethod` (the closure as holonomic constraints) and
checks the generated accelerations and multipliers at states of the crossing (the singular
one included) and the whole crossing integrated by DOP853 (to 1e-8 rad); away from the
singularity `simulate_full` is the reduced model's `rk4` to 1e-10 rad (tests/test_fullcoord.py).

## Speed (bench/crossing.py, `make bench` entry `crossing`)

3 s of the free motion ({speed['mode_changes_in_run']} mode changes) at 0.1 ms steps in the generated loop
(target 100× real time): **{speed['real_time_per_run_1']:.0f}× real time** by the wall clock for one run
({speed['wall_s_1'] * 1e3:.1f} ms), **{speed['real_time_per_run_64']:.0f}× per run** in a batch of 64 across the lanes
({speed['lanes']} runs at a time), {speed['real_time_per_run_64_serial']:.0f}× per run for the same batch one run after the other,
against {speed['numpy_reference_real_time']:.2g}× for the NumPy reference. By the process's own CPU time: {speed['real_time_per_run_1_cpu']:.0f}×
(one run), {speed['real_time_per_run_64_cpu']:.0f}× and {speed['real_time_per_run_64_serial_cpu']:.0f}× per run (64, lanes and serial). The
machine was shared: {machine['cores']} cores, load average {speed['load_average_before']:.1f} before the benchmark and
{speed['load_average_after']:.1f} after; `.venv/bin/python bench/run.py --only crossing` remakes these numbers
(`make singularity-doc` the page).

## Crossing on purpose (runtime/crossing)

In full coordinates the inverse dynamics of a planned motion is E τ − Aᵀλ = w with
w = M̃q̃'' + C̃q̃' + G̃. Its passive rows −A_pᵀλ = w_p fix λ, the active rows give τ. At the
singularity A_p has a null vector k -- the passive motion the locked actuators cannot stop --
and no finite λ balances w_p unless

    k · w_p(t_s) = 0        (the degeneracy condition; Briot & Arakelian 2008, Briot et al. 2016)

-- the wrench the motion needs must do no work along the uncontrollable twist. Then
λ = −adj(A_pᵀ) w_p / det A_p is 0/0 with a finite limit; otherwise the torque grows like
1/|t − t_s|. `plan_crossing(robot, qt_singular)` moves the closure point along a line through
the singular configuration, across the singular curve, with the working modes fixed (the
closure point is a regular chart there, the active angles are not), on a degree-8
rest-to-rest time law whose acceleration at the crossing makes k · w_p vanish (the condition
is linear in it); duration, crossing instant and speed are searched for the smallest peak
torque among monotone time laws. `check_crossing(robot, path, time_law)` checks a given one
and raises `UnboundedTorqueError` (residual, and the torque needed as t → t_s) instead of
letting it be integrated. From the configuration the issue's motion crosses, 2 cm of path:

| mounting | plan | k·w_p over ‖k‖ ‖w_p‖ | peak torque | open loop, exact torque | open loop, 1 kHz 12-bit DAC | the quintic on the same path |
|---|---|---:|---:|---|---|---|
{plan_rows}

"Open loop" is the planned torque fed to `simulate_full` (0.1 ms steps) with nothing to
correct it. {dac_text}

**On the emulated rig without its stops.** `fivebar.runtime.rig.Rig` integrates the reduced
model, which cannot pass the singularity, behind a stop. `fivebar.runtime.crossing.FullRig` (runtime/crossing/rig.py) is the same chain around the
full-coordinate loop in its rig mode: the DAC (clamped to ±{rc['dac_range_V']:.0f} V, {rc['dac_bits']} bits), the drive law of derive/laws.py (Table 9's
relation or the VoltPAQ amplifier and motor) and viscous and Coulomb friction (the same law as
the reduced rig's) evaluated at every RK4 stage at the stage's joint rates, the 1:{rc['gear_ratio']:.0f} gearbox
with the rotor inertia reflected as N²J_m on M̃'s active diagonal (and its kinetic energy in T),
encoders with {rc['counts_per_rev']} counts per joint turn; the generated C and the NumPy reference agree to
1e-11 rad, and away from the singularity (without Coulomb friction, where the two rigs differ by
design: `FullRig` models no sticking) it is the reduced `Rig` to 1e-9 rad over 0.15 s
(tests/test_crossing_rig.py). Its only failures are the mechanism's own (A losing rank, a
projection that does not converge, a non-finite state: `SimulationError`), never a stop or a
silent clamp. `track_crossing(robot, plan)` runs a plan on it at 1 kHz through the DAC and the
encoders: the PID law of eq 6.7 (derive/laws.py `pid_step`, derivative unfiltered, no integral),
critically damped at {rc['bandwidth_hz']:g} Hz on the active inertia, plus a model feed-forward (the plan's torque,
the rotors' N²J_m q̈ and the friction of the plan's rates) -- given a path and a time law that
violate the degeneracy condition it raises `UnboundedTorqueError` before a rig is built.
Tracked, 0.1 ms steps:

| mounting | plan | mode changes on the rig | largest error, active angles | volts | max closure | energy balance |
|---|---|---|---:|---|---:|---:|
{rig_table}

{once_text} The energy balance counts the rotors, the drive's and the friction's work, and is
RK4's first-order error at the Coulomb torque's jumps (without Coulomb friction it is below
1e-9 J: tests/test_crossing_rig.py).{slow_text} {gravity_text}

Recorded on {machine['platform']} (Python {machine['python']}); `make singularity-doc` remakes the record,
the figure and this page, `make check-singularity-doc` checks that the page is what the record gives.
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.runtime.crossing.doc", description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when docs/singularity.md is stale")
    args = parser.parse_args(argv)
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    text = render(rec)
    readme_now = README.read_text(encoding="utf-8")
    readme = splice(readme_now, *README_MARKERS, render_readme(rec), "README.md")
    if args.check:
        if not DOC.exists() or DOC.read_text(encoding="utf-8") != text or readme != readme_now:
            print("stale: docs/singularity.md or README.md's singularity numbers differ from what docs/singularity.json "
                  "gives; run `make singularity-doc`", file=sys.stderr)
            return 1
        print("fresh: docs/singularity.md, README.md's singularity numbers", file=sys.stderr)
        return 0
    DOC.write_text(text, encoding="utf-8")
    if readme != readme_now:
        README.write_text(readme, encoding="utf-8")
    print(f"wrote {DOC} and README.md's singularity numbers", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
