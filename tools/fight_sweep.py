"""Sweep `kinedyn scenario fight` over the distance between the figures (dissertation 3.6,
Figures 3.6-3.7: the same punch gives dynamic control only, a protective step or a fall
depending on where the figures stand) and print the outcome ranges as a Markdown table.

    .venv/bin/python tools/fight_sweep.py --from 0.60 --to 0.80 --step 0.005 [--punch jab] [--out DIR]
        [--strike-impedance S] [--struck-impedance S] [--no-reaction-forces]

The last three vary the collision stage's settings (core.World's keyword arguments; defaults:
the server's): the bracing of a striking limb's chain, of a figure struck on its trunk, and the
persisting contacts' reaction forces in the standing figures' loads (docs/reactions.md).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "clients" / "python"))

from kinedyn.scenario_fight import DEFAULT_PUNCH, fight_metrics, run_fight  # noqa: E402


def ranges(rows):
    """Consecutive distances with the same outcome: [(outcome, first, last, count)]."""
    out = []
    for d, o in rows:
        if out and out[-1][0] == o:
            out[-1][2] = d
            out[-1][3] += 1
        else:
            out.append([o, d, d, 1])
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--from", dest="lo", type=float, default=0.60)
    p.add_argument("--to", dest="hi", type=float, default=0.80)
    p.add_argument("--step", type=float, default=0.01)
    p.add_argument("--punch", default=DEFAULT_PUNCH)
    p.add_argument("--frames", type=int, default=90)
    p.add_argument("--out", help="also write DIR/sweep.json")
    p.add_argument("--strike-impedance", type=float, help="ImpactSupport::strike_impedance")
    p.add_argument("--struck-impedance", type=float, help="ImpactSupport::joint_impedance")
    p.add_argument("--no-reaction-forces", action="store_true", help="contacts act by impulses alone")
    a = p.parse_args()
    options = {}
    if a.strike_impedance is not None:
        options["strike_impedance"] = a.strike_impedance
    if a.struck_impedance is not None:
        options["struck_impedance"] = a.struck_impedance
    if a.no_reaction_forces:
        options["reaction_forces"] = False
    rows, table = [], []
    n = int(round((a.hi - a.lo) / a.step)) + 1
    for i in range(n):
        d = round(a.lo + i * a.step, 4)
        _, run = run_fight(d, a.punch, a.frames, world_options=options)
        m = fight_metrics(run, d, a.punch)
        rows.append((d, m["outcome"]))
        table.append(
            {
                k: m[k]
                for k in (
                    "distance_m",
                    "outcome",
                    "right_outcome",
                    "max_root_speed",
                    "max_root_accel",
                    "collision_impulse_ns",
                    "first_contact_impulse_ns",
                    "min_zmp_margin_m",
                    "first_hit_tick",
                )
            }
        )
        print(
            f"{d:.3f} m: {m['outcome']:<22} right {m['right_outcome']:<22} hit {m['collision_impulse_ns']:7.1f} N·s "
            f"(first ticks {m['first_contact_impulse_ns']:5.1f}) max |v| {m['max_root_speed']:.3f} m/s "
            f"max |a| {m['max_root_accel']:5.2f} m/s² min ZMP margin {m['min_zmp_margin_m'] or 0.0:+.3f} m",
            file=sys.stderr,
        )
    print(
        "| distance (m) | left (struck) | Σ impulse (N·s) | first ticks (N·s) | max \\|ṗ\\| (m/s) "
        "| max \\|p̈\\| (m/s²) | right (striker) |\n| --- | --- | --- | --- | --- | --- | --- |"
    )
    for r in table:
        print(
            f"| {r['distance_m']:.3f} | {r['outcome']} | {r['collision_impulse_ns']:.1f} "
            f"| {r['first_contact_impulse_ns']:.1f} | {r['max_root_speed']:.2f} | {r['max_root_accel']:.1f} "
            f"| {r['right_outcome']} |"
        )
    print()
    print("| distance (m) | outcome | runs |\n| --- | --- | --- |")
    for o, first, last, count in ranges(rows):
        print(f"| {first:.3f}–{last:.3f} | {o} | {count} |")
    if a.out:
        out = pathlib.Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "sweep.json").write_text(
            json.dumps({"punch": a.punch, "frames": a.frames, "runs": table}, indent=1)
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
