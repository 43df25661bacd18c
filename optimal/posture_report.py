"""The posture study's table and figure (``python -m optimal.study posture --report``).

Per start: the optimal start posture found (joint angles and its coordinates), its height and
ground-contact time, the search's own height, and the posture check (the posture alone
re-optimised with the final switches).  Against Domire & Challis (2007): their model's optimal
start is its deepest feasible one (hip 90, knee 105 deg flexion, 40 deg dorsiflexion), 0.26 m
against 0.19 m from the standard one, with a 44 % longer push (L86-88, L114-118).  The figure
draws the start and optimal postures and, when the depth study has records beside this one,
the posture optima on its height-against-depth curve.
"""

from __future__ import annotations

import json
from pathlib import Path

from envs.jumper.posture import STANDING_DEG
from optimal.reference import load_reference
from optimal.study_points import Point

# hip 90, knee 105 deg flexion, 40 deg dorsiflexion (L86-88), in this model's joint angles
DOMIRE_OPTIMAL_DEG = (STANDING_DEG[0] - 40.0, STANDING_DEG[1] - 105.0, STANDING_DEG[2] - 90.0)
DOMIRE_RATIOS = {"height": 0.26 / 0.19, "time": 1.44}  # optimal / standard start (L86-88)


def _rows(points: list[Point], records: dict[str, dict]) -> list[tuple[Point, dict]]:
    return [(p, records[p.key]) for p in points if p.key in records]


def posture_table(points: list[Point], records: dict[str, dict]) -> list[str]:
    lines = [
        "| start | optimal start (ankle, knee, hip deg) | knee flexion, dorsiflexion (deg) | "
        "COM over the foot (toe 0, heel 1) | height (cm) | contact time (s) | "
        "search / posture check (cm) |",
        "|---|---|---|---|---|---|---|",
    ]
    for p, r in _rows(points, records):
        c = r["posture_coords"]
        angles = ", ".join(f"{a:.1f}" for a in r["posture_deg"])
        lines.append(
            f"| {p.params['start']} | {angles} | {c['knee_flexion_deg']:.1f}, "
            f"{c['ankle_dorsiflexion_deg']:.1f} | {c['com_fraction']:.2f} | "
            f"{r['height'] * 100:.2f} | {r['lift_off_time']:.3f} | "
            f"{r['search_height'] * 100:.2f} / {r['posture_check']['height'] * 100:.2f} |"
        )
    rows = _rows(points, records)
    if not rows:
        return lines
    best = max(rows, key=lambda pr: pr[1]["height"])[1]
    standard = load_reference("Jump-v0", "preferred")  # Domire & Challis's standard posture
    h0 = standard.jump_height
    angles = ", ".join(f"{a:.0f}" for a in DOMIRE_OPTIMAL_DEG)
    lines += [
        "",
        f"Best optimal start against the standard (preferred) start's shipped optimum "
        f"({h0 * 100:.2f} cm): height {best['height'] / h0:.2f}x"
        f" (Domire & Challis's model {DOMIRE_RATIOS['height']:.2f}x), contact time "
        f"{best['lift_off_time'] / standard.lift_off_time:.2f}x "
        f"(theirs {DOMIRE_RATIOS['time']:.2f}x). Their optimal start: {angles} deg.",
    ]
    return lines


def _depth_curve(folder: Path) -> list[tuple[float, float]]:
    """(knee flexion deg, height cm) of the depth study's records beside this study."""
    out = []
    for path in sorted((folder.parent / "depth" / "points").glob("*.json")):
        try:
            r = json.loads(path.read_text())
            out.append((float(r["params"]["knee_flexion_deg"]), float(r["height"]) * 100))
        except (ValueError, KeyError, TypeError):
            continue  # the depth study's own runner sets corrupt records aside
    return sorted(out)


def posture_figure(points: list[Point], records: dict[str, dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from envs.jumper.body import PANDY_BODY, segment_directions
    from envs.jumper.posture import chain_points

    def draw(ax, angles, style, label, color):
        q = np.radians(angles)
        phi = segment_directions(q[0], q[1], q[2], PANDY_BODY.foot_flat_phi0_rad)
        pts = chain_points(phi, PANDY_BODY)
        ax.plot(pts[:, 0], pts[:, 1], style, color=color, label=label, lw=1.5)

    rows = _rows(points, records)
    fig, axes = plt.subplots(1, len(rows) + 1, figsize=(3.2 * (len(rows) + 1), 4))
    for ax, (p, r) in zip(axes, rows, strict=False):
        draw(ax, r["start_posture_deg"], "--", f"start ({p.params['start']})", "tab:gray")
        draw(ax, r["posture_deg"], "-o", f"optimal, {r['height'] * 100:.1f} cm", "tab:blue")
        draw(ax, DOMIRE_OPTIMAL_DEG, ":", "Domire & Challis optimal", "tab:red")
        ax.set_aspect("equal")
        ax.set(title=f"from {p.params['start']}", xlabel="x (m)", ylabel="y (m)")
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    bx = axes[-1]
    curve = _depth_curve(path.parent)
    if curve:
        bx.plot(*zip(*curve, strict=True), "o-", color="tab:gray", label="depth study family")
    for p, r in rows:
        k = r["posture_coords"]["knee_flexion_deg"]
        bx.plot(k, r["height"] * 100, "*", ms=12, label=f"optimal start from {p.params['start']}")
    bx.set(xlabel="start knee flexion (deg)", ylabel="jump height (cm)")
    bx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
