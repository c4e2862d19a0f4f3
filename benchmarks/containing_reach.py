"""How low can the Euler drag of a shape containing NACA 0012 go on ``coarse``? (beyond the design spaces)

The flagship's trust-region loops stop near OpenFOAM Cd 0.0194 (-60 %), a local CFD optimum of their
design space (``cfd_descent.md``), while the ADODG case 1 target is -70 % (Cd <= 0.0146 here). This script
asks whether a containing shape below that exists at all on the flagship's template, without any
representation in the way: each design is a symmetric outline written as a .dat file, encoded on
``coarse`` with its mesh surface on the outline (``aero-opt encode FILE --points 200``, as the flagship
encodes its airfoil) and run in OpenFOAM (Euler, Mach 0.85, alpha 0).

A design is NACA 0012's half-thickness raised to an aft envelope: from ``x1`` a straight line runs to
``h`` at ``x2`` and closes to the trailing edge as ``h (1 - s^2)^q`` (``s = (x - x2) / (1 - x2)``),
the two joined by a smooth maximum (never below either, so every design contains NACA 0012). The
flagship's optimum is close to ``x2 = 0.85, h = 0.045``, ``q = 1`` (its two sides averaged).

    .venv/bin/python benchmarks/containing_reach.py [--only r0 r1 ...] [--report]

Each finished run is kept in benchmarks/results/containing_reach/NAME.json, so an interrupted run
resumes, two processes with disjoint ``--only`` lists run side by side, and ``--report`` tabulates
without OpenFOAM. Every design starts from uniform flow, with the flagship's stop rule (its study's
``verify.controls``; the first three envelope designs ran with the dataset's, which caps at 60,000).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from containing_bumps import containment_violation, run_one  # noqa: E402  (benchmarks/containing_bumps.py)
from md_table import table_lines  # noqa: E402  (benchmarks/md_table.py)

# name: (x1, x2, h, q)
DESIGNS = {
    "r0": (0.35, 0.85, 0.045, 1.0),
    "r1": (0.35, 0.90, 0.045, 1.0),
    "r2": (0.35, 0.85, 0.052, 1.0),
    "r3": (0.35, 0.90, 0.052, 1.0),
    "r4": (0.35, 0.93, 0.048, 1.0),
    "r5": (0.35, 0.80, 0.040, 1.0),
}
# name: how the flagship optimum's two sides become one symmetric half-thickness
FLAGSHIP_VARIANTS = {
    "f-mean": "mean",  # the two sides averaged
    "f-lower": "lower",  # the thicker (lower) side on both
    "f-upper": "upper",  # the thinner (upper) side on both
    "f-nole": "mean, NACA 0012 ahead of 0.15 c",  # the average without its leading-edge thickening
    "f-le15": "mean, leading-edge addition x1.5",  # the average with its leading-edge thickening 1.5 times
    "f-le20": "mean, leading-edge addition x2",  # ... twice
    "f-le125": "mean, leading-edge addition x1.25",
    "fu-le15": "upper, leading-edge addition x1.5",  # the thinner side with the leading edge of f-le15
    "f-le125-s05": "mean, leading-edge addition x1.25, aft smoothed 0.05 c",  # f-le125 without the aft wiggles
    "f-le125-s10": "mean, leading-edge addition x1.25, aft smoothed 0.1 c",
    "f-le125-s05-a09": "mean, leading-edge addition x1.25, aft smoothed 0.05 c, aft addition x0.9",
    "f-le125-s05-a11": "mean, leading-edge addition x1.25, aft smoothed 0.05 c, aft addition x1.1",
}
# The flagship optimum these designs are made from: the edge-bumps loop's incumbent, as the flagship study gave
# it when it went on from that loop (its optimized.dat and summary.json copied unchanged from
# benchmarks/results/studies/naca0012-bounding/ at commit 836fc08), so the kept runs stay what they were
# when the flagship moves on.
FLAGSHIP_DAT = ROOT / "benchmarks" / "results" / "containing_reach" / "edge-bumps-flagship-optimized.dat"
COMMAND = ".venv/bin/python benchmarks/containing_reach.py"
FLAGSHIP_SUMMARY = FLAGSHIP_DAT.with_name("edge-bumps-flagship-summary.json")  # its OpenFOAM runs of both outlines on coarse


def half_thickness(x: np.ndarray, x1: float, x2: float, h: float, q: float) -> np.ndarray:
    """The design's half-thickness at ``x`` ``(P,)``: NACA 0012's raised to the aft envelope."""
    from aero_opt.airfoils.naca import thickness

    t = thickness(x, 0.12)
    t1 = float(thickness(np.array([x1]), 0.12)[0])
    s = np.clip((x - x2) / (1.0 - x2), 0.0, 1.0)
    slope = (h - t1) / (x2 - x1)
    # The line from (x1, t1) to (x2, h), falling away steeply ahead of x1 (continuous, so the smooth maximum
    # below rounds the corner where it meets NACA 0012's outline instead of stepping), then the closure.
    env = np.where(x < x2, t1 + slope * (x - x1) - np.clip(x1 - x, 0.0, None), h * (1.0 - s**2) ** q)
    eps = 0.002
    out = 0.5 * (t + env + np.sqrt((t - env) ** 2 + eps**2))  # smooth maximum, >= max(t, env)
    out = out - 0.5 * eps * np.clip(1.0 - (1.0 - x) / 0.01, 0.0, 1.0) ** 2  # back to 0 at the trailing edge
    return np.maximum(out, t)


#: The x/c of every design's written points (121 cosine-spaced per side): the designs are defined there.
DESIGN_X = 0.5 * (1 - np.cos(np.linspace(0, math.pi, 121)))


def flagship_half_thickness(x: np.ndarray, variant: str, dat: Path = FLAGSHIP_DAT) -> np.ndarray:
    """A symmetric half-thickness at ``x`` ``(P,)`` made from the flagship optimum's sides (``FLAGSHIP_VARIANTS``).

    The design is made at ``DESIGN_X`` (its written points; the smoothing resamples them) and interpolated to
    ``x``, so it does not depend on where it is evaluated; never below NACA 0012 at ``x``."""
    from aero_opt.airfoils.naca import thickness

    t = _flagship_at_design_points(variant, dat)
    return np.maximum(np.interp(x, DESIGN_X, t), thickness(x, 0.12))


def _flagship_at_design_points(variant: str, dat: Path) -> np.ndarray:
    from aero_opt.airfoils.naca import thickness

    x = DESIGN_X
    c = np.loadtxt(dat, skiprows=1)
    le = int(np.argmin(c[:, 0]))
    sides = []
    for side in (c[: le + 1][::-1], c[le:]):  # each from the leading edge aft, x increasing
        sx = np.clip(side[:, 0] - side[0, 0], 0.0, 1.0)  # the leading edge at x = 0
        sides.append(np.interp(x, sx, np.abs(side[:, 1] - side[0, 1])))
    upper, lower = sides
    t = {"mean": 0.5 * (upper + lower), "lower": lower, "upper": upper}[variant.split(",")[0]]
    naca = thickness(x, 0.12)
    w = np.clip((x - 0.15) / 0.1, 0.0, 1.0)
    aft = w * w * (3 - 2 * w)  # smoothstep: 0 ahead of 0.15 c, 1 from 0.25 c
    if "ahead of" in variant:
        t = naca + aft * (t - naca)  # NACA 0012 ahead of 0.15 c, the optimum from 0.25 c
    elif "leading-edge addition x" in variant:
        k = float(variant.split("leading-edge addition x", 1)[1].split(",")[0])
        t = naca + (k + (1.0 - k) * aft) * (t - naca)  # the addition times k ahead of 0.15 c, unchanged from 0.25 c
    if "aft smoothed" in variant:
        width = float(variant.split("aft smoothed ", 1)[1].split(" ")[0])
        t = naca + _smoothed_aft(x, t - naca, width)
    if "aft addition x" in variant:
        k = float(variant.split("aft addition x", 1)[1].split(",")[0])
        t = naca + (1.0 + (k - 1.0) * aft) * (t - naca)  # the addition unchanged ahead of 0.15 c, times k from 0.25 c
    return np.maximum(t, naca)


def _smoothed_aft(x: np.ndarray, add: np.ndarray, width: float) -> np.ndarray:
    """The thickness addition ``add`` at ``x`` ``(P,)`` with its part aft of 0.4 c averaged over ``width`` chords
    (a moving average, so it stays >= 0), tapered to 0 over the last 0.01 c so that the trailing edge stays closed."""
    u = np.linspace(0.0, 1.0, 4001)
    a = np.interp(u, x, add)
    n = max(1, int(round(width / (u[1] - u[0]))) // 2)
    padded = np.concatenate([a[n:0:-1], a, np.zeros(n)])  # mirrored at the leading edge, 0 beyond the trailing edge
    smooth = np.convolve(padded, np.ones(2 * n + 1) / (2 * n + 1), mode="valid")
    w = np.clip((u - 0.4) / 0.1, 0.0, 1.0)
    out = (1.0 - w) * a + w * smooth * np.clip((1.0 - u) / 0.01, 0.0, 1.0)
    return np.interp(x, u, out)


def write_design(name: str, params: tuple[float, float, float, float] | str, path: Path) -> None:
    """The symmetric design, 241 cosine-spaced points, closed trailing edge (Selig order)."""
    x = DESIGN_X
    t = flagship_half_thickness(x, params) if isinstance(params, str) else half_thickness(x, *params)
    t[0] = t[-1] = 0.0
    pts = np.concatenate([np.stack([x[::-1], t[::-1]], 1), np.stack([x[1:], -t[1:]], 1)])
    path.write_text(f"reach0012 {name}\n" + "".join(f"{p[0]:.8f} {p[1]:.8f}\n" for p in pts))


def flagship_controls():
    """The flagship study's stop rule (``verify.controls`` of ``studies/naca0012-bounding.yaml``)."""
    from aero_opt.cfd.conditions import EulerConditions, SolverControls
    from aero_opt.study.schema import load_study

    own = load_study(ROOT / "studies" / "naca0012-bounding.yaml").verify.controls
    return SolverControls(**{**dataclasses.asdict(EulerConditions.default_controls()), **own})


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--cache", default="benchmarks/results/containing_reach")
    ap.add_argument("--report", action="store_true", help="only tabulate the designs already simulated")
    args = ap.parse_args()
    designs = {**DESIGNS, **FLAGSHIP_VARIANTS}
    unknown = sorted(set(args.only or []) - set(designs))
    if unknown:
        print(f"containing_reach: unknown design(s) {unknown}; expected some of {sorted(designs)}", file=sys.stderr)
        return 2
    cache = ROOT / args.cache
    cache.mkdir(parents=True, exist_ok=True)
    if not args.report:
        controls = flagship_controls()
        with tempfile.TemporaryDirectory(prefix="reach-dat-") as tmp:
            for name, params in designs.items():
                if args.only and name not in args.only:
                    continue
                dat = Path(tmp) / f"{name}.dat"
                write_design(name, params, dat)
                run_one(name, str(dat), cache, None, controls)
    return report(cache, ROOT / "benchmarks" / "results" / "containing_reach")


def _band(rec: dict) -> float | None:
    """The half-width of a run's Cd band, ``None`` for a settled (``converged``) run: half the ``cd_band`` that
    :func:`containing_bumps.run_one` stores (the range over the stop rule's last window), or for a record made
    before it stored one, read from its verdict (``... Cd 0.0174 +- 6.2e-04 ...``, a limit cycle, or ``...
    range over the last 9000 iterations 1.9e-04 ...``, a capped run)."""
    if rec.get("status") == "converged":
        return None
    if rec.get("cd_band") is not None:
        return rec["cd_band"] / 2
    reason = rec.get("reason", "")
    m = re.search(r"\+- ([0-9.e+-]+)", reason)
    if m:
        return float(m.group(1))
    m = re.search(r"range over the last \d+ iterations ([0-9.e+-]+)", reason)
    return float(m.group(1)) / 2 if m else None


def flagship_cds() -> tuple[float, float]:
    """OpenFOAM Cd of the true NACA 0012 and of the flagship optimum on ``coarse``, as the flagship study ran them."""
    summary = json.loads(FLAGSHIP_SUMMARY.read_text())
    return summary["cd_cfd_initial"], summary["cd_cfd_optimized"]


def report(cache: Path, out: Path) -> int:
    from aero_opt.io_utils import atomic_write_text

    cd0, cd_opt = flagship_cds()

    rows = []
    for name, params in {**DESIGNS, **FLAGSHIP_VARIANTS}.items():
        path = cache / f"{name}.json"
        if not path.is_file():
            continue
        rec = json.loads(path.read_text())
        s = np.asarray(rec["surface"])
        shape = {"from": params} if isinstance(params, str) else dict(zip(("x1", "x2", "h", "q"), params))
        rows.append({"design": name, **shape, "cfd_cd": rec["cd"], "cl": rec["cl"], "status": rec["status"],
                     "band": _band(rec),
                     "stop_rule": "flagship" if "controls" in rec else "dataset (60,000 cap)",
                     "iterations": rec["iterations"], "wall_time": rec["wall_time"], "change": (rec["cd"] - cd0) / cd0,
                     "containment_violation": containment_violation(s)})  # fmt: skip
    body = [{"design": r["design"], "shape": (f"flagship optimum: {r['from']}" if "from" in r else
                                              f"envelope x1 {r['x1']:.2f}, x2 {r['x2']:.2f}, h {r['h']:.3f} c, q {r['q']:.1f}"),
             "OpenFOAM Cd": f"{r['cfd_cd']:.5f}", "change": f"{100 * r['change']:+.1f} %",
             "status": r["status"], "Cd band": f"+-{r['band']:.1e}" if r["band"] is not None else "-",
             "stop rule": r["stop_rule"], "iterations": f"{r['iterations']:,}", "Cl": f"{r['cl']:+.1e}",
             "containment (c)": f"{r['containment_violation']:.1e}"} for r in rows]  # fmt: skip
    lines = ["# Containing NACA 0012 beyond the design spaces: Euler Cd (Mach 0.85, alpha 0, `coarse`)", "",
             f"Command: `{COMMAND}`", "",
             f"Change against the true NACA 0012 as the flagship study ran it on the same template (OpenFOAM Cd "
             f"{cd0:.5f}, `{FLAGSHIP_SUMMARY.relative_to(ROOT)}`); the ADODG case 1 target of -70 % is Cd <= "
             f"{0.3 * cd0:.5f}. Each design is symmetric: NACA 0012's half-thickness raised to a line from x1 to "
             "height h at x2, closing as h (1 - s^2)^q to the trailing edge (`envelope`); or made from the sides of "
             f"the flagship's optimum when it went on from the edge-bumps loop (`{FLAGSHIP_DAT.relative_to(ROOT)}`, asymmetric, OpenFOAM Cd {cd_opt:.5f} "
             f"({100 * (cd_opt / cd0 - 1):+.1f} %) in the same study). Status `oscillating` is a limit cycle counted at "
             "its mean (`Cd band`: half its range over the last 9,000 iterations); `max_iter` a run capped without a verdict (its Cd is not a settled value). Containment: the "
             "largest depth of a surface vertex inside the true NACA 0012 (at most 1e-4 c: contains it within ADODG's tolerance).", "",
             *(table_lines(body) if body else [])]  # fmt: skip
    settled = [r for r in rows if r["status"] in ("converged", "oscillating")]
    if settled:
        best = min(settled, key=lambda r: r["cfd_cd"])
        lines += ["", f"Lowest settled design: {best['design']}, Cd {best['cfd_cd']:.5f} ({100 * best['change']:+.1f} %; "
                  f"the flagship optimum {100 * (cd_opt / cd0 - 1):+.1f} %)."]
    if rows:
        plot(rows, out.with_suffix(".png"), cd0, cd_opt)
        lines += ["", f"![half-thickness of each design]({out.name}.png)"]
    atomic_write_text(out.with_suffix(".md"), "\n".join(lines) + "\n")
    atomic_write_text(out.with_suffix(".json"), json.dumps({"command": COMMAND, "baseline_cd": cd0, "flagship_cd": cd_opt,
                                                            "rows": rows}, indent=2) + "\n")  # fmt: skip
    print("\n".join(lines))
    return 0


def plot(rows: list[dict], path: Path, cd0: float, cd_opt: float) -> None:
    """Each design's half-thickness against NACA 0012's and the flagship optimum's sides, labelled with its Cd."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aero_opt.airfoils.naca import thickness

    x = 0.5 * (1 - np.cos(np.linspace(0, math.pi, 801)))
    sides = {side: flagship_half_thickness(x, side) for side in ("upper", "lower")}
    designs = [flagship_half_thickness(x, r["from"]) if "from" in r else half_thickness(x, r["x1"], r["x2"], r["h"], r["q"])
               for r in rows]  # each curve made once, drawn on both panels
    fig, (ax, az) = plt.subplots(1, 2, figsize=(13, 5), gridspec_kw={"width_ratios": [2.2, 1]})
    for a in (ax, az):
        a.plot(x, thickness(x, 0.12), "k-", lw=2, label=f"NACA 0012 (Cd {cd0:.4f})")
        for (side, t), style in zip(sides.items(), (":", "--")):
            a.plot(x, t, "k" + style, lw=1.2, label=f"flagship optimum, {side} side (Cd {cd_opt:.4f})")
        for i, (r, t) in enumerate(zip(rows, designs)):
            a.plot(x, t, lw=1, color=f"C{i % 10}", ls="-" if i < 10 else "-.",
                   label=f"{r['design']}: Cd {r['cfd_cd']:.4f} ({r['status']})")  # fmt: skip
        a.set_xlabel("x/c"), a.set_ylabel("half-thickness (c)"), a.grid(alpha=0.3)
    az.set_xlim(0, 0.12), az.set_ylim(0, 0.055), az.set_title("leading edge")
    ax.set_title("Containing NACA 0012: symmetric designs and their OpenFOAM Cd (Mach 0.85, alpha 0, coarse)",
                 fontsize=10)  # fmt: skip
    ax.legend(fontsize=7, ncol=2, loc="lower center")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
