"""Accuracy of trained pressure surrogates on their held-out CFD samples (``aero-opt surrogate-report``).

Reports per model: Cd mean absolute error in drag counts (1 count = 1e-4), mean relative Cd error,
R^2 of Cd, Cl mean absolute error, Cp RMSE, and the inference time; plus the floor set by the force
integral itself (trapezoidal integral of the CFD Cp at the vertices vs OpenFOAM's forceCoeffs Cd).
Plots: Cd parity and the surface Cp of the best, median and worst held-out cases.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
import torch

from aero_opt.cfd.store import SampleStore
from aero_opt.checkpoint import load_checkpoint
from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write, atomic_write_text
from surrogates.forces import edge_drag_contributions, pressure_force_coefficients


def _metrics(pred_cd, pred_cl, pred_cp, cd, cl, cp) -> dict:
    err = pred_cd - cd
    ss_res, ss_tot = float(np.sum(err**2)), float(np.sum((cd - cd.mean()) ** 2))
    return {"n": int(len(cd)), "cd_mae_counts": 1e4 * float(np.mean(np.abs(err))), "cd_bias_counts": 1e4 * float(np.mean(err)),
            "cd_max_err_counts": 1e4 * float(np.max(np.abs(err))),
            "cd_rel_err": float(np.mean(np.abs(err) / np.abs(cd))), "cd_r2": 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan"),
            "cl_mae": float(np.mean(np.abs(pred_cl - cl))), "cp_rmse": float(np.sqrt(np.mean((pred_cp - cp) ** 2)))}  # fmt: skip


def evaluate_model(model_path: Path, samples: list) -> dict:
    from aero_opt.surrogate.base import FlowConditions
    from surrogates.gcnn.surrogate import GCNNSurrogate

    sur = GCNNSurrogate(model_path, device="cpu")
    cond = FlowConditions(mach=float(sur.conditions.get("mach", 0.85)), alpha=float(sur.conditions.get("alpha", 0.0)))
    surf = torch.as_tensor(np.stack([s.surface for s in samples]), dtype=torch.float32)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # one airfoil is a small graph: one thread is fastest, and stable under load
    with torch.no_grad():
        pred = sur.predict(surf, cond)
        t = []
        for _ in range(20):
            t0 = time.perf_counter()
            sur.predict(surf[:1], cond)
            t.append(time.perf_counter() - t0)
    torch.set_num_threads(threads)
    return {"name": model_path.parent.name, "network": sur.network, "path": str(model_path),
            "cd": pred.cd.numpy().astype(float), "cl": pred.cl.numpy().astype(float), "cp": pred.cp.numpy().astype(float),
            "inference_ms": 1e3 * float(np.median(t))}  # one thread  # fmt: skip


SPLITS = {"holdout": "held-out", "validation": "validation"}


def _settled_words(samples: list) -> str:
    """``converged`` or, with limit cycles among ``samples``, how many of each."""
    n_osc = sum(s.status == "oscillating" for s in samples)
    if not n_osc:
        return "converged"
    return f"settled ({len(samples) - n_osc} converged, {n_osc} limit cycles at their mean Cd)"


def accuracy_report(models: list[Path], data: str | Path, out: Path, split: str = "holdout", preamble: str = "") -> Path:
    """Evaluate ``models`` on the held-out (test) samples of the first one, or on its ``validation`` samples;
    writes ``report.md``/``.json`` (``preamble`` lines after the title) and plots."""

    if not models:
        raise ConfigError("give at least one trained model.pt")
    for m in models:
        if not m.is_file():
            raise ConfigError(f"{m}: no such model file")
    if split not in SPLITS:
        raise ConfigError(f"unknown split '{split}'; choose one of: {', '.join(SPLITS)}")
    ck = load_checkpoint(models[0], map_location="cpu")
    holdout = set(ck.get("data", {}).get(f"{split}_keys", []))
    train_keys = set(ck.get("data", {}).get("train_keys", []))
    with SampleStore(data, readonly=True) as store:
        # limit cycles count where the model trained on them (``oscillating: true``), at their mean Cd
        settled = [s for s in store.samples(status=None) if s.status in ("converged", "oscillating")]
    samples = [s for s in settled if s.key in holdout]
    for m in models[1:]:
        seen = set(load_checkpoint(m, map_location="cpu").get("data", {}).get("train_keys", []))
        if seen & holdout:
            raise ConfigError(f"{m}: trained on {len(seen & holdout)} of the {SPLITS[split]} samples of {models[0]}; "
                              "models compared here must not have seen them")
    train = [s for s in settled if s.key in train_keys]
    if len(samples) < 2:
        raise ConfigError(f"{data}: only {len(samples)} of the model's {SPLITS[split]} samples are in the dataset")
    cd = np.array([s.cd for s in samples])
    cl = np.array([s.cl for s in samples])
    cp = np.stack([s.cp for s in samples])
    surf = torch.as_tensor(np.stack([s.surface for s in samples]))
    icd, icl = pressure_force_coefficients(surf, torch.as_tensor(cp), float(samples[0].conditions.get("alpha", 0.0)))
    floor = _metrics(icd.numpy(), icl.numpy(), cp, cd, cl, cp)
    results = [evaluate_model(m, samples) for m in models]
    for r in results:
        r["metrics"] = _metrics(r["cd"], r["cl"], r["cp"], cd, cl, cp)
    out.mkdir(parents=True, exist_ok=True)
    _plots(results, samples, cd, out)
    rows = ["| model | network | n | Cd MAE (counts) | Cd max err (counts) | Cd rel. err | Cd R^2 | Cl MAE | Cp RMSE | ms / airfoil |",
            "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in [{"name": "CFD Cp integral (floor)", "network": "-", "metrics": floor, "inference_ms": float("nan")}] + results:
        m = r["metrics"]
        rows.append(f"| {r['name']} | {r['network']} | {m['n']} | {m['cd_mae_counts']:.1f} | {m['cd_max_err_counts']:.1f} | "
                    f"{100 * m['cd_rel_err']:.1f} % | {m['cd_r2']:.3f} | {m['cl_mae']:.4f} | {m['cp_rmse']:.4f} | "
                    f"{r['inference_ms']:.1f} |")  # fmt: skip
    cfd_s = float(np.median([s.wall_time for s in samples]))
    speed = [f"- {r['name']}: {r['inference_ms']:.1f} ms per airfoil, {1e3 * cfd_s / r['inference_ms']:,.0f} times faster than "
             f"the median OpenFOAM run of these samples ({cfd_s:.0f} s)." for r in results]  # fmt: skip
    coverage = _coverage(train, samples, results[0], cd)
    drag = _by_drag(results[0], cd)
    regions = _error_by_region(samples, results[0], cd)
    text = "\n".join([f"# Pressure-surrogate accuracy on {SPLITS[split]} CFD samples", "",
                      *([preamble, ""] if preamble else []),
                      f"Dataset `{data}`: {len(samples)} {SPLITS[split]} {_settled_words(samples)} Euler samples (Mach/alpha "
                      f"{samples[0].conditions}), Cd {cd.min():.4f}-{cd.max():.4f}.", "", *rows, "",
                      "The floor row integrates the CFD Cp at the surface vertices with the same trapezoidal rule the "
                      "surrogates use and compares with OpenFOAM's forceCoeffs Cd: no surrogate can beat it.", "",
                      "Each model predicts as the `gcnn` surrogate does by default (`symmetrize: true`): the mean of the "
                      "network on the surface and on its mirror image about the chord line, exact at alpha 0.", "",
                      *coverage["lines"], *drag["lines"], *regions["lines"],
                      "Inference (median of 20 calls, one thread, no gradient) against the real solver:", "", *speed, "",
                      "Plots: `cd_parity.png`, `cp_best.png`, `cp_median.png`, `cp_worst.png` (cases ranked by the first "
                      "model's |Cd error|).", ""])  # fmt: skip
    atomic_write_text(out / "report.md", text)
    js = {"data": str(data), "split": split, "n_samples": len(samples), "floor": floor, "cfd_median_wall_s": cfd_s,
          "error_by_distance": coverage["bins"], "error_by_drag": drag["bins"], "error_by_region": regions["rows"],
          "models": [{k: v for k, v in r.items() if k not in ("cd", "cl", "cp")} for r in results]}  # fmt: skip
    atomic_write_text(out / "report.json", json.dumps(js, indent=2) + "\n")
    return out / "report.md"


def _coverage(train: list, samples: list, first: dict, cd: np.ndarray) -> dict:
    """The first model's Cd error by the held-out shape's distance to its nearest training shape."""
    from surrogates.gcnn.coverage import error_by_distance, nearest_distance

    if not train:
        return {"bins": [], "lines": []}
    alpha = float(samples[0].conditions.get("alpha", 0.0))
    dist = nearest_distance(np.stack([s.surface for s in samples]), np.stack([s.surface for s in train]),
                            mirror=abs(alpha) < 1e-12)  # fmt: skip
    bins = error_by_distance(dist, 1e4 * (first["cd"] - cd))
    lines = [f"Cd error of {first['name']} by the held-out shape's distance to its nearest training shape (RMS vertex "
             f"distance in chords; mirror images count at alpha 0). It says where the data is too sparse:", "",
             "| distance (c) | n | Cd MAE (counts) | mean error (counts) |", "|---|---|---|---|"]  # fmt: skip
    lines += [f"| {b['d_min']:.4f}-{b['d_max']:.4f} | {b['n']} | {b['mae']:.1f} | {b['bias']:+.1f} |" for b in bins]
    return {"bins": bins, "lines": lines + [""]}


def _by_drag(first: dict, cd: np.ndarray) -> dict:
    """The first model's Cd error by the sample's CFD Cd (low drag first: where optimised designs end)."""
    from surrogates.gcnn.coverage import error_by_drag

    bins = error_by_drag(cd, 1e4 * (first["cd"] - cd))
    fmt = lambda v, f: "-" if v is None else format(v, f)  # noqa: E731

    def rng(b: dict) -> str:
        if not np.isfinite(b["cd_min"]):
            return f"< {b['cd_max']:g}"
        return f">= {b['cd_min']:g}" if not np.isfinite(b["cd_max"]) else f"{b['cd_min']:g}-{b['cd_max']:g}"
    lines = [f"Cd error of {first['name']} by the sample's CFD Cd (below 0.01 is where drag-minimised designs end; "
             "a negative mean error there predicts them better than they are):", "",
             "| CFD Cd | n | Cd MAE (counts) | mean error (counts) |", "|---|---|---|---|"]  # fmt: skip
    lines += [f"| {rng(b)} | {b['n']} | {fmt(b['mae'], '.1f')} | {fmt(b['bias'], '+.1f')} |" for b in bins]
    return {"bins": [{**b, "cd_min": b["cd_min"] if np.isfinite(b["cd_min"]) else None,
                      "cd_max": b["cd_max"] if np.isfinite(b["cd_max"]) else None} for b in bins],  # JSON: no inf
            "lines": lines + [""]}


REGIONS = ((0.0, 0.1), (0.1, 0.5), (0.5, 0.9), (0.9, 1.0))  # by the edge midpoint's x/c, leading edge at 0


def _error_by_region(samples: list, first: dict, cd: np.ndarray) -> dict:
    """The first model's Cd error split along the chord: each edge's pressure drag with the predicted Cp
    minus the same with the CFD Cp (:func:`edge_drag_contributions`), summed over the edges of each
    region, plus the integration floor (CFD Cp integral minus forceCoeffs Cd); the rows sum to the error."""
    alpha = float(samples[0].conditions.get("alpha", 0.0))
    surf = torch.as_tensor(np.stack([s.surface for s in samples]), dtype=torch.float64)
    cfd = edge_drag_contributions(surf, torch.as_tensor(np.stack([s.cp for s in samples])), alpha).numpy()
    pred = edge_drag_contributions(surf, torch.as_tensor(first["cp"], dtype=torch.float64), alpha).numpy()
    x = surf[..., 0].numpy()
    xm = 0.5 * (x + np.roll(x, -1, axis=1))
    xc = (xm - x.min(axis=1, keepdims=True)) / np.ptp(x, axis=1, keepdims=True)
    diff = 1e4 * (pred - cfd)  # (N, S) counts
    rows = []
    for lo, hi in REGIONS:
        part = np.where((xc >= lo) & ((xc < hi) | (hi >= 1.0)), diff, 0.0).sum(axis=1)
        rows.append({"region": f"{lo:.1f}-{hi:.1f}", "bias": float(part.mean()), "mae": float(np.abs(part).mean())})
    floor = 1e4 * (cfd.sum(axis=1) - cd)
    rows.append({"region": "floor", "bias": float(floor.mean()), "mae": float(np.abs(floor).mean())})
    total = 1e4 * (first["cd"] - cd)
    lines = [f"Where the Cd error of {first['name']} comes from along the chord: the pressure drag of each surface "
             "edge with the predicted Cp minus that with the CFD Cp, summed over the edges whose midpoint lies in "
             "each x/c range (upper and lower surface together). The rows add up to the total:", "",
             "| x/c of the edges | mean error (counts) | mean abs. error (counts) |", "|---|---|---|"]  # fmt: skip
    lines += [f"| {r['region']} | {r['bias']:+.1f} | {r['mae']:.1f} |" for r in rows[:-1]]
    lines += [f"| integration floor (CFD Cp integral - forceCoeffs Cd) | {rows[-1]['bias']:+.1f} | {rows[-1]['mae']:.1f} |",
              f"| total | {total.mean():+.1f} | {np.abs(total).mean():.1f} |", ""]  # fmt: skip
    return {"rows": rows, "lines": lines}


def _plots(results: list[dict], samples: list, cd: np.ndarray, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aero_opt.surrogate.plot import plot_cp_curves

    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=110)
    lo, hi = cd.min() * 0.9, cd.max() * 1.1
    ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
    for r, mk in zip(results, "os^v"):
        ax.plot(cd, r["cd"], mk, ms=4, alpha=0.7, label=f"{r['name']} ({r['network']})")
    ax.set_xlabel("Cd (OpenFOAM)")
    ax.set_ylabel("Cd (surrogate)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_write(out / "cd_parity.png", lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)
    order = np.argsort(np.abs(results[0]["cd"] - cd))
    for label, idx in (("best", order[0]), ("median", order[len(order) // 2]), ("worst", order[-1])):
        s = samples[idx]
        curves = [("OpenFOAM", s.surface, s.cp)] + [(f"{r['name']}", s.surface, r["cp"][idx]) for r in results]
        errs = ", ".join(f"{r['name']} {1e4 * (r['cd'][idx] - s.cd):+.1f}" for r in results)
        plot_cp_curves(curves, out / f"cp_{label}.png", title=f"{label}: {s.spec}, Cd {s.cd:.4f}; error (counts): {errs}")
