"""Steepest descent on OpenFOAM itself from an SBO incumbent: forward differences of the CFD Cd over the
symmetric surface modes (central where the containment leaves room to thin), then a line search along the
projected negative gradient, where the surrogate's error is larger than the gains left.

    .venv/bin/python benchmarks/cfd_descent.py [--config studies/sbo-tr-naca0012-bounding-edge-bumps.yaml]
        [--state benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/state] [--iterations 3]
        [--step 0.002] [--jobs 2]

The trust-region loops end where each step the GCNN promises is noise to CFD (its error near the
incumbent is 10-45 counts, the gains left a few). This takes the loop's incumbent and its design space
(the latent code plus the study's Hicks-Henne surface modes) and moves only the modes, in mirrored pairs
(an upper bump and the lower bump at the same x, both thickening: the flow is symmetric at alpha 0). Each
iteration: the incumbent's Cd under the same procedure as the differences (the first iteration runs the
loop's incumbent once more, a later one has the accepted line-search run); each pair is stepped so that
the surface moves ``--step`` chords outwards (thickening) and, where the repaired surface can move at least
half a step inwards (the pair is *slack*: the incumbent is thicker than the initial outline there), inwards
too; all from the same fields. A slack pair's derivative is the central difference over the two measured
moves, a blocked pair's the forward one. The line search then runs the steps of 1 and 3 ``--step`` along the
projected negative gradient (a blocked pair only thickens, where that lowers Cd), ``--jobs`` at a time, and
the best run below the incumbent becomes the next incumbent (its fields the next start); with none below,
the step halves. Every surface is the repaired one (the study's constraints' repair: bounding with
``contain`` keeps the whole initial outline inside), so every run is of a feasible design, and every run's
largest surface move from the incumbent is measured on that repaired surface. The study's stop rule (the
loop's controls) settles each run; a limit cycle's Cd is its mean over whole cycles.

Every finished run is cached under ``benchmarks/results/cfd_descent/`` (resumable; the cache, the
incumbent's design vector ``incumbent_z.npy`` and its surface are committed, the fields are not).
Writes benchmarks/results/cfd_descent.{md,json} and cfd_descent.png (Cd per iteration, the gradient).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import platform
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
OUT = ROOT / "benchmarks" / "results" / "cfd_descent"
FIELDS = ROOT / "runs" / "cfd_descent" / "fields"  # warm starts: large, rebuilt by the runs, not committed
LINE_STEPS = (1.0, 3.0)  # one round of two runs


def symmetric_directions(design, mode_sets) -> tuple[list[np.ndarray], list[str]]:
    """Unit design-vector directions ``(D,)``, one per mirrored bump pair of every set: the upper bump up and
    the lower bump at the same place down (both thicken), the latent code fixed; with their names."""
    dirs, names = [], []
    offset = design.latent_dim or 0
    for k, m in enumerate(mode_sets):
        centres = np.linspace(m.centres[0], m.centres[1], m.count)
        for j in range(m.count):
            d = np.zeros(design.latent_dim + design.n_modes)
            d[offset + j], d[offset + m.count + j] = 1.0, -1.0
            dirs.append(d / np.sqrt(2.0))
            names.append(f"set {k + 1} x={centres[j]:.3f}")
        offset += m.n_modes
    return dirs, names


def pair_gradient(cd0: float, plus: tuple[float, float], minus: tuple[float, float] | None) -> float:
    """dCd per chord of surface move of one pair: central over the measured outward and inward moves
    ``(cd, move)`` where the pair is slack (``minus``), else forward from the incumbent's ``cd0``."""
    (cd_p, m_p) = plus
    if minus is None:
        return (cd_p - cd0) / m_p
    cd_m, m_m = minus
    return (cd_p - cd_m) / (m_p + m_m)


def pair_verdict(cd0: float, half_band: float, probe: dict) -> str:
    """What one pair's runs say about the incumbent's Cd ``cd0``: ``minimum`` (every move of the pair raises Cd
    by more than ``half_band``), ``descent`` (a move lowers it by more), else ``within band``."""
    cds = [v for v in (probe["cd"], probe.get("cd_inwards")) if v is not None and np.isfinite(v)]
    if cds and min(cds) < cd0 - half_band:
        return "descent"
    if cds and min(cds) > cd0 + half_band:
        return "minimum"
    return "within band"


def projected_components(g: np.ndarray, slack: np.ndarray) -> np.ndarray:
    """The descent step's component along each pair ``(P,)`` (positive thickens): ``-g`` where the pair is
    slack, where it is blocked (the surface sits on the initial outline) only a thickening that lowers Cd;
    a pair without a gradient (a failed run) does not move."""
    g = np.asarray(g, dtype=float)
    c = np.where(slack, -g, np.maximum(-g, 0.0))
    return np.where(np.isfinite(c), c, 0.0)


def nearest_fields(state_dir: Path, surface: np.ndarray, cond: dict) -> Path:
    """The converged fields of the stored sample of ``state_dir/dataset.sqlite`` whose surface is nearest to
    ``surface`` ``(S, 2)`` (largest vertex distance), among those whose fields are kept."""
    import sqlite3

    from aero_opt.samples.build import _field_file

    con = sqlite3.connect(f"file:{state_dir / 'dataset.sqlite'}?mode=ro", uri=True)
    rows = con.execute("SELECT key, surface FROM samples WHERE surface IS NOT NULL").fetchall()
    con.close()
    best, dist = None, np.inf
    for key, blob in rows:
        path = _field_file(state_dir / "dataset.fields", key)
        s = np.frombuffer(blob, dtype=np.float64).reshape(-1, 2)
        if path.is_file() and s.shape == surface.shape:
            d = float(np.abs(s - surface).max())
            if d < dist:
                best, dist = path, d
    if best is None:
        sys.exit(f"{state_dir}: no stored sample with kept fields to start from")
    return best


def surface_key(surface: np.ndarray) -> str:
    return hashlib.sha1(np.round(np.asarray(surface, dtype=float), 9).tobytes()).hexdigest()[:16]


def main() -> int:
    import torch

    from aero_opt.cfd.conditions import SolverControls, make_conditions
    from aero_opt.samples.build import _field_file, sample_key
    from aero_opt.sbo.loop import load_sbo
    from aero_opt.study.context import encode_initial, initial_design, prepare
    from aero_opt.study.optimise import dense_outline, repaired_surface
    from aero_opt.study.schema import VerifySpec, load_study
    from gradient_check import run_cached

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="studies/sbo-tr-naca0012-bounding-edge-bumps.yaml", help="the SBO YAML")
    ap.add_argument("--state", default="benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/state",
                    help="its state folder (state.json, dataset.sqlite and its fields)")  # fmt: skip
    ap.add_argument("--surrogate", default="benchmarks/results/sbo/sbo-tr-naca0012-bounding-edge-bumps/surrogate.pt",
                    help="the loop's last GCNN (its predictions are listed beside the CFD's)")  # fmt: skip
    ap.add_argument("--iterations", type=int, default=3)
    ap.add_argument("--step", type=float, default=0.002, help="surface displacement of each difference (chords)")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    torch.set_num_threads(1)
    cfg = load_sbo(args.config)
    study = load_study(cfg.study)
    if study.bumps is None:
        sys.exit(f"{cfg.study}: the descent moves the surface modes; the study has no representation.bumps")
    state_dir = Path(args.state)
    state = json.loads((state_dir / "state.json").read_text())
    inc = state["trust_region"]["incumbent"]
    spec = cfg.initial[0]
    ctx = prepare(dataclasses.replace(study, surrogate="gcnn", device="cpu", verify=VerifySpec(),
                                      surrogate_options={"checkpoint": args.surrogate}))  # fmt: skip
    OUT.mkdir(parents=True, exist_ok=True)
    z0 = encode_initial(ctx, spec, FIELDS.parent / "initial")
    design = initial_design(ctx, spec, z0, FIELDS.parent / "initial")
    outline = dense_outline(spec)
    dirs, names = symmetric_directions(design, study.bumps.sets)
    cond = {"mach": study.conditions.mach, "alpha": study.conditions.alpha}
    controls = {**dataclasses.asdict(make_conditions("euler").default_controls()), **cfg.controls}
    SolverControls(**controls)  # validated before any run
    cache_file = OUT / "runs.json"
    cache = json.loads(cache_file.read_text()) if cache_file.is_file() else {}
    log_file = OUT / "descent.json"
    log = json.loads(log_file.read_text()) if log_file.is_file() else {"start": inc["name"], "iterations": []}

    def surface_of(z: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            s = design(torch.as_tensor(z, dtype=torch.float32)).reshape(-1, 2).double().numpy()
        return repaired_surface(ctx, s, outline)

    def predicted(surface: np.ndarray) -> float:
        with torch.no_grad():
            return float(ctx.surrogate.predict(torch.as_tensor(surface), ctx.conditions).cd[0])

    def run_all(surfaces: dict[str, np.ndarray], fields: Path, keep_fields: bool) -> dict[str, dict]:
        """CFD of each surface (cached by its key), all from ``fields``; ``keep_fields``: their final fields."""
        tasks = {}
        for label, s in surfaces.items():
            key = surface_key(s)
            if key not in cache:
                tasks[key] = {"template": study.template, "surface": s.tolist(), "conditions": cond, "controls": controls,
                              "fields": str(fields), **({"save_fields": str(FIELDS / f"{key}.npz")} if keep_fields else {})}  # fmt: skip
        run_cached(tasks, cache, cache_file, args.jobs, indent=1)
        return {label: cache[surface_key(s)] for label, s in surfaces.items()}

    z = np.asarray(design.start(torch.tensor(inc["z"], dtype=torch.float32)).numpy(), dtype=np.float64)
    fields = _field_file(state_dir / "dataset.fields", sample_key(inc["name"], cond))
    if not fields.is_file():  # a kept state may hold the base dataset's fields only: the nearest surface's
        fields = nearest_fields(state_dir, surface_of(z), cond)
        print(f"the incumbent's fields are not in {state_dir}: its first run starts from {fields.name}", flush=True)
    step = args.step
    for it in log["iterations"]:  # resume: replay the accepted moves
        z, step = np.asarray(it["z_next"]), it["step_next"]
        if it.get("fields_next"):
            fields = Path(it["fields_next"])
    for _ in range(len(log["iterations"]), args.iterations):
        s_inc = surface_of(z)
        base = run_all({"incumbent": s_inc}, fields, keep_fields=True)["incumbent"]
        cd0 = base["cd"]
        if not np.isfinite(cd0):
            sys.exit(f"the incumbent's run failed ({base['status']}: {base['reason']})")
        if (FIELDS / f"{surface_key(s_inc)}.npz").is_file():
            fields = FIELDS / f"{surface_key(s_inc)}.npz"  # the differences start from the incumbent's own run
        h, plus, minus = [], {}, {}
        for n, d in zip(names, dirs):
            per_unit = np.abs(surface_of(z + 1e-2 * d) - s_inc).max() / 1e-2
            h.append(step / max(per_unit, 1e-12))
            plus[n] = surface_of(z + h[-1] * d)
            inward = surface_of(z - h[-1] * d)
            if np.abs(inward - s_inc).max() >= 0.5 * step:  # the containment leaves room to thin here
                minus[n] = inward
        moved = {n: float(np.abs(s - s_inc).max()) for n, s in plus.items()}
        moved_in = {n: float(np.abs(s - s_inc).max()) for n, s in minus.items()}
        res = run_all(plus, fields, keep_fields=False)
        res_in = run_all({f"{n} inwards": s for n, s in minus.items()}, fields, keep_fields=False)
        g = np.array([pair_gradient(cd0, (res[n]["cd"], moved[n]),
                                    (res_in[f"{n} inwards"]["cd"], moved_in[n]) if n in minus else None)
                      for n in names])  # fmt: skip
        slack = np.array([n in minus for n in names])
        comp = projected_components(g, slack)
        move = sum(ck * hk * d for ck, hk, d in zip(comp, h, dirs))
        if not np.any(comp):
            sys.exit("no pair has a descent direction: every blocked pair's thickening raises Cd and no pair is slack")
        unit = np.abs(surface_of(z + 1e-3 * move / np.linalg.norm(move)) - s_inc).max() / 1e-3
        move = move / np.linalg.norm(move) / max(unit, 1e-12)  # one unit of it moves the surface one chord
        trials = {f"{a:g} steps": surface_of(z + a * step * move) for a in LINE_STEPS}
        tres = run_all(trials, fields, keep_fields=True)
        best = min(trials, key=lambda n: tres[n]["cd"] if np.isfinite(tres[n]["cd"]) else np.inf)
        a_best = float(best.split()[0])
        accept = np.isfinite(tres[best]["cd"]) and tres[best]["cd"] < cd0
        z_next = z + a_best * step * move if accept else z
        row = {"cd": cd0, "cd_band": base["cd_band"], "status": base["status"], "step": step,
               "predicted": predicted(s_inc),
               "gradient": {n: (float(gk) if np.isfinite(gk) else None) for n, gk in zip(names, g)},
               "slack": {n: bool(sk) for n, sk in zip(names, slack)},
               "probes": {n: {"cd": res[n]["cd"], "status": res[n]["status"], "moved": moved[n],
                              **({"cd_inwards": res_in[f"{n} inwards"]["cd"], "status_inwards": res_in[f"{n} inwards"]["status"],
                                  "moved_inwards": moved_in[n]} if n in minus else {})} for n in names},
               "line": {n: {"cd": tres[n]["cd"], "status": tres[n]["status"], "cd_band": tres[n]["cd_band"],
                            "moved": float(np.abs(trials[n] - s_inc).max()), "predicted": predicted(trials[n])}
                        for n in trials},
               "accepted": best if accept else None, "z_next": z_next.tolist(),
               "step_next": step if accept else step / 2,
               "fields_next": str(FIELDS / f"{surface_key(trials[best])}.npz") if accept else str(fields)}  # fmt: skip
        log["iterations"].append(row)
        log_file.write_text(json.dumps(log, indent=1) + "\n")
        print(f"iteration {len(log['iterations'])}: Cd {cd0:.5f} -> " + ", ".join(
            f"{n} {tres[n]['cd']:.5f}" for n in trials) + f"; {'accepted ' + best if accept else 'none lower: step halves'}", flush=True)
        z, step = z_next, row["step_next"]
        fields = Path(row["fields_next"]) if Path(row["fields_next"]).is_file() else fields
    np.save(OUT / "incumbent_z.npy", z.astype(np.float32))
    np.save(OUT / "incumbent_surface.npy", surface_of(z))
    report(log, args, names)
    return 0


def report(log: dict, args, names: list[str]) -> None:
    """cfd_descent.md / .json / .png from the descent's log."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = log["iterations"]
    res = ROOT / "benchmarks" / "results"
    (res / "cfd_descent.json").write_text(json.dumps({"start": log["start"], "step": args.step, "iterations": [
        {k: v for k, v in r.items() if k != "z_next"} for r in rows]}, indent=1) + "\n")  # fmt: skip
    first = rows[0]["cd"] if rows else float("nan")
    lines = ["# Steepest descent on OpenFOAM over the symmetric surface modes", "",
             f"Command: `.venv/bin/python benchmarks/cfd_descent.py --config {args.config} --iterations {args.iterations} "
             f"--step {args.step}`; machine: {platform.machine()}, Python {platform.python_version()}.", "",
             f"From the loop's incumbent `{log['start']}`: each iteration takes the incumbent's CFD Cd (the first run again from the loop's fields, later the accepted line-search run), "
             f"{len(names)} mirrored bump pairs moved `step` chords outwards and, where the containment leaves room (slack), "
             "inwards (central differences; forward ones where the pair is blocked), and a "
             f"line search of {', '.join(f'{a:g}' for a in LINE_STEPS)} steps along the projected negative gradient; every surface "
             "is repaired to contain the initial outline, and every move is measured on the repaired surface. "
             "`GCNN`: the loop's last surrogate on the same surface.", "",
             "| iteration | incumbent Cd (CFD) | status | band | GCNN | step (c) | line search: Cd (CFD) / GCNN | accepted |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for i, r in enumerate(rows, 1):
        ls = "; ".join(f"{n}: {v['cd']:.5f} / {v['predicted']:.5f}" for n, v in r["line"].items())
        lines.append(f"| {i} | {r['cd']:.5f} | {r['status']} | {r['cd_band']:.1e} | {r['predicted']:.5f} | {r['step']:g} | "
                     f"{ls} | {r['accepted'] or 'none (step halves)'} |")  # fmt: skip
    best = min([first] + [v["cd"] for r in rows for v in r["line"].values() if np.isfinite(v["cd"])])
    if rows:
        lines += ["", f"Incumbent Cd {first:.5f} -> best line-search run {best:.5f} ({100 * (best / first - 1):+.1f} %)."]
        for i, r in enumerate(rows, 1):
            half = r["cd_band"] / 2
            kinds = [pair_verdict(r["cd"], half, r["probes"][n]) for n in names]
            low = min((v for pr in r["probes"].values() for v in (pr["cd"], pr.get("cd_inwards", np.inf)) if np.isfinite(v)),
                      default=np.nan)  # fmt: skip
            lines += ["", f"Iteration {i}: of the {len(names)} pairs, {kinds.count('minimum')} have both moves above the "
                      f"incumbent by more than half its band (+-{half:.1e}: the incumbent is a minimum along them), "
                      f"{kinds.count('within band')} stay within it, {kinds.count('descent')} have a move below it; "
                      f"lowest probe {low:.5f} ({100 * (low / r['cd'] - 1):+.1f} %)."]  # fmt: skip
        lines += ["", "Per pair, each iteration: Cd outwards (its measured move) / inwards (where slack) and the derivative "
                  "(dCd per chord of surface move; central where slack):", "",
                  "| pair | " + " | ".join(f"it {i}: outwards | it {i}: inwards | it {i}: dCd/ds" for i in range(1, len(rows) + 1))
                  + f" | it {len(rows)}: along the pair |", "|---|" + "---|---|---|" * len(rows) + "---|"]  # fmt: skip
        for n in names:
            cells = []
            for r in rows:
                pr, gk = r["probes"][n], r["gradient"].get(n)
                cells += [f"{pr['cd']:.5f} ({pr.get('moved', r['step']):.4f} c)",
                          f"{pr['cd_inwards']:.5f} ({pr['moved_inwards']:.4f} c)" if "cd_inwards" in pr else "blocked",
                          f"{gk:.3f}" if gk is not None else "-"]  # fmt: skip
            lines.append(f"| {n} | " + " | ".join(cells) + f" | {pair_verdict(rows[-1]['cd'], rows[-1]['cd_band'] / 2, rows[-1]['probes'][n])} |")
        lines += ["", "Line-search runs' largest surface move from the incumbent: " + "; ".join(
            f"it {i} {n}: {v['moved']:.4f} c" for i, r in enumerate(rows, 1) for n, v in r["line"].items() if "moved" in v) + "."]
    (res / "cfd_descent.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if rows:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
        a1.plot(range(1, len(rows) + 1), [r["cd"] for r in rows], "o-", label="incumbent (CFD)")
        for i, r in enumerate(rows, 1):
            a1.scatter([i] * len(r["line"]), [v["cd"] for v in r["line"].values()], marker="x", color="C1",
                       label="line search (CFD)" if i == 1 else None)  # fmt: skip
        a1.set_xticks(range(1, len(rows) + 1))
        a1.set_xlabel("iteration"), a1.set_ylabel("Cd"), a1.legend(), a1.grid(alpha=0.3)
        r = rows[-1]
        x = np.arange(len(names))
        a2.axhspan(r["cd"] - r["cd_band"] / 2, r["cd"] + r["cd_band"] / 2, color="C0", alpha=0.15,
                   label=f"incumbent, iteration {len(rows)} (band)")  # fmt: skip
        a2.axhline(r["cd"], color="C0", lw=1)
        a2.plot(x, [r["probes"][n]["cd"] for n in names], "^", color="C3", label="pair moved outwards")
        a2.plot(x, [r["probes"][n].get("cd_inwards", np.nan) for n in names], "v", color="C2", label="pair moved inwards")
        a2.set_xticks(x, names, rotation=90, fontsize=7)
        a2.set_ylabel(f"Cd (CFD), pair moved {r['step']:g} c"), a2.legend(fontsize=8), a2.grid(alpha=0.3)
        fig.suptitle("OpenFOAM steepest descent over mirrored bump pairs")
        fig.tight_layout()
        fig.savefig(res / "cfd_descent.png", dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    raise SystemExit(main())
