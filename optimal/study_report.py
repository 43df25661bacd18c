"""The table and figure of a study from its records (``python -m optimal.study NAME --report``).

The table (markdown) is printed and written to ``DIR/NAME/table.md``, the figure to
``DIR/NAME/NAME.png``.  Sensitivity: the height and its change at each factor, and the
elasticity d ln h / d ln p, central between the factors either side of 1 closest to it (0.9
and 1.1 by default).  Depth: the height, contact time and COM per start posture.  Posture:
``optimal.posture_report``.  Timing: the height change (% of the optimum) per muscle and shift.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from optimal.posture_report import posture_figure, posture_table
from optimal.study_points import Point


def report(name: str, points: list[Point], records: dict[str, dict], folder: Path) -> str:
    missing = [p.key for p in points if p.key not in records]
    lines = TABLES[name](points, records)
    if missing:
        lines.append(f"\n{len(missing)} point(s) without a record: {', '.join(missing)}")
    text = "\n".join(lines)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "table.md").write_text(text + "\n")
    if len(records) > 1:
        FIGURES[name](points, records, folder / f"{name}.png")
    return text


# Domire & Challis (2007): their model jumps 0.19 m from the standard posture (a typical
# participant's preferred one, knee flexion 74.7 deg in Table II) and 0.26 m from its optimal,
# deepest feasible one (105 deg knee flexion), pushing 44 % longer (L86-88).
DOMIRE_STANDARD = {"knee_flexion_deg": 74.7, "height_m": 0.19}
DOMIRE_DEEPEST = {"knee_flexion_deg": 105.0, "height_m": 0.26, "time_ratio": 1.44}


def _depth_rows(points: list[Point], records: dict[str, dict]) -> list[tuple[Point, dict]]:
    return [(p, records[p.key]) for p in points if p.key in records]


def _depth_table(points: list[Point], records: dict[str, dict]) -> list[str]:
    rows = _depth_rows(points, records)
    lines = [
        "| knee flexion (deg) | start (ankle, knee, hip deg) | start COM (m) | height (cm) | "
        "contact time (s) | lowest COM (m) | warm / cold start, polished (cm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for p, r in rows:
        angles = ", ".join(f"{a:.1f}" for a in p.params["posture_deg"])
        starts = " / ".join(
            "n/a" if v is None else f"{v * 100:.2f}"
            for v in (r.get("warm_polished_height"), r.get("cold_polished_height"))
        )
        lines.append(
            f"| {p.params['knee_flexion_deg']:.1f} | {angles} | {r['start_com_height']:.3f} | "
            f"{r['height'] * 100:.2f} | {r['lift_off_time']:.3f} | {r['lowest_com']:.3f} | "
            f"{starts} |"
        )
    if len(rows) >= 2 and points[-1].key in records:  # the ratio needs the deepest point
        (ps, rs) = min(
            rows, key=lambda pr: abs(pr[0].params["knee_flexion_deg"] - 74.7)
        )  # the family's nearest to Domire & Challis's standard posture
        (pd, rd) = rows[-1]
        lines += [
            "",
            f"Deepest ({pd.params['knee_flexion_deg']:.1f} deg) against standard "
            f"({ps.params['knee_flexion_deg']:.1f} deg, the nearest to Domire & Challis's "
            f"74.7): height {rd['height'] / rs['height']:.2f}x (their model "
            f"{DOMIRE_DEEPEST['height_m'] / DOMIRE_STANDARD['height_m']:.2f}x), contact time "
            f"{rd['lift_off_time'] / rs['lift_off_time']:.2f}x (theirs "
            f"{DOMIRE_DEEPEST['time_ratio']:.2f}x).",
        ]
    return lines


def _depth_figure(points: list[Point], records: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _depth_rows(points, records)
    k = [p.params["knee_flexion_deg"] for p, _ in rows]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    ax.plot(k, [r["height"] * 100 for _, r in rows], "o-", label="this model, optimum")
    for d, label in ((DOMIRE_STANDARD, "standard"), (DOMIRE_DEEPEST, "optimal, deepest")):
        ax.plot(d["knee_flexion_deg"], d["height_m"] * 100, "s", color="tab:red")
        ax.annotate(f"Domire & Challis {label}", (d["knee_flexion_deg"], d["height_m"] * 100),
                    textcoords="offset points", xytext=(-60, 8), fontsize=8)  # fmt: skip
    ax.set(xlabel="start knee flexion (deg)", ylabel="jump height (cm)")
    ax.legend(loc="lower left", fontsize=8)
    bx.plot(k, [r["lift_off_time"] for _, r in rows], "^-", label="ground-contact time (s)")
    bx.plot(k, [r["start_com_height"] for _, r in rows], "o--", label="start COM height (m)")
    bx.plot(k, [r["lowest_com"] for _, r in rows], "v--", label="lowest COM height (m)")
    bx.set(xlabel="start knee flexion (deg)")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def elasticities(points: list[Point], records: dict[str, dict]) -> dict[str, float]:
    """Per parameter, the central elasticity d ln h / d ln p between the two recorded factors
    either side of 1 closest to it."""
    out = {}
    params = [p.params.get("parameter") for p in points if p.params.get("parameter")]
    for param in dict.fromkeys(params):
        got = {
            p.params["factor"]: records[p.key]["height"]
            for p in points
            if p.params.get("parameter") == param and p.key in records
        }
        below = [f for f in got if f < 1.0]
        above = [f for f in got if f > 1.0]
        if below and above:
            lo, hi = max(below), min(above)
            out[param] = (math.log(got[hi]) - math.log(got[lo])) / (math.log(hi) - math.log(lo))
    return out


def _sensitivity_table(points: list[Point], records: dict[str, dict]) -> list[str]:
    nominal = records.get("nominal", {}).get("height")
    lines = [
        "| parameter | factor | height (cm) | change | lift-off (s) | warm / cold start, "
        "polished (cm) | evaluations |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in points:
        r = records.get(p.key)
        if r is None:
            continue
        change = f"{(r['height'] / nominal - 1) * 100:+.2f} %" if nominal else "n/a"
        warm, cold = r.get("warm_polished_height"), r.get("cold_polished_height")
        starts = " / ".join("n/a" if v is None else f"{v * 100:.2f}" for v in (warm, cold))
        lines.append(
            f"| {p.params['parameter'] or 'nominal'} | {p.params['factor']:g} | "
            f"{r['height'] * 100:.2f} | {change} | {r['lift_off_time']:.3f} | {starts} | "
            f"{r['evaluations']} |"
        )
    e = elasticities(points, records)
    if e:
        lines += ["", "| parameter | elasticity d ln h / d ln p |", "|---|---|"]
        lines += [f"| {k} | {v:+.3f} |" for k, v in sorted(e.items(), key=lambda kv: -abs(kv[1]))]
    return lines


def _timing_table(points: list[Point], records: dict[str, dict]) -> list[str]:
    base = records.get("optimum", {}).get("height")
    shifts = sorted({p.params["shift"] for p in points if p.params["muscle"]})
    muscles = list(dict.fromkeys(p.params["muscle"] for p in points if p.params["muscle"]))
    head = " | ".join(f"{s * 100:+g} %" for s in shifts)
    lines = [
        f"Height change (% of the optimum, {base * 100:.2f} cm) when one muscle's switch times "
        "all move by a fraction of the contact time:"
        if base
        else "No optimum record.",
        "",
        f"| muscle | {head} |",
        "|---|" + "---|" * len(shifts),
    ]
    for m in muscles:
        cells = []
        for s in shifts:
            r = records.get(_key(points, m, s))
            ok = r is not None and base
            cells.append(f"{(r['height'] / base - 1) * 100:+.2f}" if ok else "n/a")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return lines


def _key(points: list[Point], muscle: str, shift: float) -> str | None:
    for p in points:
        if p.params["muscle"] == muscle and p.params["shift"] == shift:
            return p.key
    return None


def _sensitivity_figure(points: list[Point], records: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nominal = records["nominal"]["height"] if "nominal" in records else None
    params = list(dict.fromkeys(p.params["parameter"] for p in points if p.params["parameter"]))
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for param in params:
        got = sorted(
            (p.params["factor"], records[p.key]["height"])
            for p in points
            if p.params["parameter"] == param and p.key in records
        )
        if nominal:
            got = sorted([*got, (1.0, nominal)])
        ax.plot([f for f, _ in got], [h * 100 for _, h in got], "o-", label=param)
    ax.set(xlabel="factor on the parameter", ylabel="optimal jump height (cm)", xscale="log")
    ax.legend()
    e = elasticities(points, records)
    bx.bar(list(e), list(e.values()), color="tab:blue")
    bx.axhline(0.0, color="k", lw=0.8)
    bx.set(ylabel="elasticity d ln h / d ln p", title="sensitivity of the optimum")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _timing_figure(points: list[Point], records: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    base = records.get("optimum", {}).get("height")
    if not base:
        return
    shifts = sorted({p.params["shift"] for p in points if p.params["muscle"]})
    muscles = list(dict.fromkeys(p.params["muscle"] for p in points if p.params["muscle"]))
    grid = np.full((len(muscles), len(shifts)), np.nan)
    for i, m in enumerate(muscles):
        for j, s in enumerate(shifts):
            r: dict[str, Any] | None = records.get(_key(points, m, s) or "")
            if r is not None:
                grid[i, j] = (r["height"] / base - 1) * 100
    fig, ax = plt.subplots(figsize=(6.5, 4))
    im = ax.imshow(grid, cmap="viridis", aspect="auto")
    ax.set_xticks(range(len(shifts)), [f"{s * 100:+g}" for s in shifts])
    ax.set_yticks(range(len(muscles)), muscles)
    for (i, j), v in np.ndenumerate(grid):
        if np.isfinite(v):
            dark = v < 0.5 * np.nanmin(grid)  # white on the dark end of the colour map
            ax.text(j, i, f"{v:.1f}", ha="center", va="center", fontsize=8,
                    color="w" if dark else "k")  # fmt: skip
    ax.set(xlabel="shift of the muscle's switch times (% of contact time)")
    fig.colorbar(im, label="height change (% of the optimum)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


TABLES = {
    "sensitivity": _sensitivity_table,
    "depth": _depth_table,
    "posture": posture_table,
    "timing": _timing_table,
}
FIGURES = {
    "sensitivity": _sensitivity_figure,
    "depth": _depth_figure,
    "posture": posture_figure,
    "timing": _timing_figure,
}
