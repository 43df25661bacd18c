"""Zajac, Wicke & Levine's (1984) results table beside ours (``python -m optimal.ankle --table``).

Every row is ZWL's three-phase optimum P' (``optimal.ankle_phases.separatrix_optimum``) of a
model with one parameter changed.  Only A's and B's nominal heights were fitted (T0's two
constants, ``optimal.ankle --calibrate``); every other number is a prediction.  Where the
OCR of the paper lost the varied values, a row says how it was handled:

* ``given``: the value is in the text; ours is a prediction.
* ``inferred``: the value is inferred from the paper's P' of one model (the T0 curve's scale
  for Figs 5-6, tau for Figs 7-8), then the other model's P' with it is a prediction; the
  inferring row itself matches by construction and is marked so.
* ``assumed``: values lost, only the nominal known (l1 in Fig. 9, l3 in Fig. 10): steps of
  10 % around it, in the paper's order; only the trend's direction can be compared.
* ``not given``: the curves of Fig. 15 (other shapes than a scaled nominal) are not in the
  text at all; only the nominal curve c is computed.

Results are cached per row in ``runs/reports/ankle_table.json`` (a rerun resumes).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from envs.ankle.params import ZWL_ACTUATOR, ZWL_BODY
from optimal.ankle_dynamics import Plant
from optimal.ankle_phases import separatrix_optimum

CACHE = Path("runs/reports/ankle_table.json")
NO_JUMP = None  # the paper's "no jump is possible"

# (figure, line, model, varied, label, paper P' or NO_JUMP, how, changes)
# changes: {"actuator": {...}} or {"body": {...}}; for "inferred" rows the name of the
# parameter to infer and the bracket to search it in.
ROWS = [
    ("5", "L526", "A", "T0 curve", "a", NO_JUMP, "inferred", ("t0_scale", "B-a")),
    ("5", "L526", "A", "T0 curve", "b", 0.0723, "inferred", ("t0_scale", (0.6, 1.0))),
    ("5", "L526", "A", "T0 curve", "c (nominal)", 0.0762, "fitted", {}),
    ("5", "L526", "A", "T0 curve", "d", 0.0806, "inferred", ("t0_scale", (1.0, 1.6))),
    ("5", "L526", "A", "T0 curve", "e", 0.0850, "inferred", ("t0_scale", (1.0, 2.0))),
    ("6", "L582", "B", "T0 curve", "a", 0.121, "inferred", ("t0_scale", (0.5, 1.0))),
    ("6", "L582", "B", "T0 curve", "c (nominal)", 0.134, "fitted", {}),
    ("6", "L582", "B", "T0 curve", "e", 0.141, "inferred", ("t0_scale", "A-e")),
    ("7", "L546", "A", "tau", "high", 0.0741, "inferred", ("tau_s", (0.100, 0.400))),
    ("7", "L546", "A", "tau", "0.100 s (nominal)", 0.0762, "fitted", {}),
    ("7", "L546", "A", "tau", "low", 0.0855, "inferred", ("tau_s", (0.02, 0.100))),
    ("7", "L546", "A", "tau", "lower", 0.0939, "inferred", ("tau_s", (0.005, 0.100))),
    ("7", "L546", "A", "tau", "0.130 s", NO_JUMP, "given", {"actuator": {"tau_s": 0.130}}),
    ("8", "L564", "B", "tau", "high", 0.130, "inferred", ("tau_s", "A-high")),
    ("8", "L564", "B", "tau", "0.100 s (nominal)", 0.134, "fitted", {}),
    ("8", "L564", "B", "tau", "low", 0.142, "inferred", ("tau_s", "A-low")),
    ("8", "L564", "B", "tau", "lower", 0.139, "inferred", ("tau_s", "A-lower")),
    ("9", "L590", "B", "l1", "x1.2", 0.171, "assumed", {"body": {"l1_m": 0.114}}),
    ("9", "L590", "B", "l1", "x1.1", 0.154, "assumed", {"body": {"l1_m": 0.1045}}),
    ("9", "L590", "B", "l1", "0.095 m (nominal)", 0.134, "fitted", {}),
    ("9", "L590", "B", "l1", "x0.9", 0.110, "assumed", {"body": {"l1_m": 0.0855}}),
    ("10", "L654", "A", "l3", "x1.1", 0.0750, "assumed", {"body": {"l3_m": 1.221}}),
    ("10", "L654", "A", "l3", "1.11 m (nominal)", 0.076, "fitted", {}),
    ("10", "L654", "A", "l3", "x0.9", 0.0777, "assumed", {"body": {"l3_m": 0.999}}),
    ("10", "L654", "A", "l3", "x0.8", 0.0795, "assumed", {"body": {"l3_m": 0.888}}),
    ("11", "L872", "C", "b", "16000 N s/m (nominal)", 0.067, "given", {}),
    ("11", "L872", "C", "b", "8000 N s/m", 0.080, "given", {"actuator": {"damping_Nspm": 8000.0}}),
    ("11", "L872", "C", "b", "24000 N s/m", NO_JUMP, "given",
     {"actuator": {"damping_Nspm": 24000.0}}),
    ("12", "L880", "C", "k_s", "30 1/m", 0.080, "given", {"actuator": {"stiffness_per_m": 30.0}}),
    ("12", "L880", "C", "k_s", "60 1/m (nominal)", 0.067, "given", {}),
    ("12", "L880", "C", "k_s", "90 1/m", 0.058, "given", {"actuator": {"stiffness_per_m": 90.0}}),
    ("13", "L904", "C", "k_T0", "25 N m", 0.0715, "given",
     {"actuator": {"stiffness_offset_Nm": 25.0}}),
    ("13", "L904", "C", "k_T0", "50 N m (nominal)", 0.0672, "given", {}),
    ("13", "L904", "C", "k_T0", "75 N m", 0.0636, "given",
     {"actuator": {"stiffness_offset_Nm": 75.0}}),
    ("15", "L928", "C", "T0 curve", "c (nominal)", 0.0670, "given", {}),
    ("15", "L928", "C", "T0 curve", "h, g, f: 0.0835, 0.0882, 0.0883; i: no jump", None,
     "not given", None),
]  # fmt: skip


def _plant(model: str, changes: dict) -> Plant:
    body = dataclasses.replace(ZWL_BODY, **changes.get("body", {}))
    act = dataclasses.replace(ZWL_ACTUATOR, **changes.get("actuator", {}))
    return Plant(body, act, model)


def height(model: str, changes: dict) -> float:
    """ZWL's three-phase P' (m) of a variant; -inf: no jump."""
    h = separatrix_optimum(_plant(model, changes)).jump_height
    return h if math.isfinite(h) and h > 0 else -math.inf


def _key(row) -> str:
    return f"{row[0]}|{row[2]}|{row[4]}"


def _infer(model: str, name: str, target: float, bracket) -> float | None:
    """The value of actuator parameter ``name`` in ``bracket`` that gives P' = target
    (brentq), or None if no value there does."""
    from scipy.optimize import brentq

    def f(v):
        h = height(model, {"actuator": {name: v}})
        return (h if math.isfinite(h) else 0.0) - target

    lo, hi = f(bracket[0]), f(bracket[1])
    if lo * hi > 0:
        return None
    return brentq(f, *bracket, xtol=1e-5)


def compute(cache: Path = CACHE) -> dict:
    """Every row's value (cached; the inferred parameters first, then the rows using them)."""
    done = json.loads(cache.read_text()) if cache.exists() else {}

    def save():
        cache.parent.mkdir(parents=True, exist_ok=True)
        cache.write_text(json.dumps(done, indent=1) + "\n")

    by_ref = {f"{r[2]}-{r[4]}": r for r in ROWS}
    for row in sorted(ROWS, key=lambda r: isinstance(r[7], tuple) and isinstance(r[7][1], str)):
        key = _key(row)
        if key in done:
            continue
        model, paper, how, changes = row[2], row[5], row[6], row[7]
        rec = {"paper": paper, "how": how}
        if changes is None:
            rec["ours"] = None
        elif how == "inferred":
            name, source = changes
            if isinstance(source, str):  # the value inferred from another row
                value = done[_key(by_ref[source])]["inferred"]
            else:
                value = _infer(model, name, paper, source)
            rec["inferred"] = value
            rec["ours"] = None if value is None else height(model, {"actuator": {name: value}})
            if value is None:
                rec["note"] = f"no {name} in {source} gives the paper's P'"
        else:
            rec["ours"] = height(model, changes)
        done[key] = rec
        save()
        print(f"  {key}: {rec}", flush=True)
    return done


def _fmt(v) -> str:
    if v is None:
        return "-"
    return "no jump" if not math.isfinite(v) else f"{v:.4f}"


def print_table(cache: Path = CACHE) -> None:
    done = compute(cache)
    print("| Fig (line) | model | varied | value | paper P' (m) | ours (m) | diff | how |")
    print("|---|---|---|---|---|---|---|---|")
    for row in ROWS:
        fig, line, model, varied, label, paper, how, _ = row
        rec = done[_key(row)]
        ours = rec["ours"]
        if rec.get("inferred") is not None:
            label = f"{label} ({rec['inferred']:.4g})"
        if rec.get("note"):
            how = rec["note"]
        diff = "-"
        if paper is not None and ours is not None and math.isfinite(ours):
            diff = f"{ours / paper - 1:+.1%}"
        elif paper is None and ours is not None:
            diff = "agrees" if not math.isfinite(ours) else "jumps"
        own = how == "inferred" and not isinstance(row[7][1], str)  # the inferring row itself
        note = "by construction" if how == "fitted" or own else how
        print(f"| {fig} ({line}) | {model} | {varied} | {label} | {_fmt(paper)} | {_fmt(ours)} "
              f"| {diff} | {note} |")  # fmt: skip
    c = separatrix_optimum(_plant("C", {}))
    print(
        f"\nModel C, nominal: heel-off -> lift-off {c.propulsion_s * 1e3:.0f} ms (paper about "
        f"150-160 ms, L468-486); ankle {c.ankle_heel_off_deg:.1f} deg at heel-off -> "
        f"{c.ankle_lift_off_deg:.1f} deg at lift-off (paper about 115 -> 140 deg, L494)"
    )
