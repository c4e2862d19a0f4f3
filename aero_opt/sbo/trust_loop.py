"""Trust-region SBO (Algorithm 1 made to converge): optimise the surrogate only where it has been checked.

Round 0 simulates the initial airfoil (the first incumbent), the design of experiments and the loop's
``start`` (another loop's incumbent, projected onto this study's constraints); the best becomes the
incumbent. Round k:

1. fine-tune the surrogate on every sample so far, starting from the previous round's weights (round 1:
   ``surrogate_init``, or the surrogate config's ``init``, e.g. the shipped GCNN);
2. minimise it from the incumbent with the study's constraints plus the trust region (no surface vertex
   more than ``radius`` chords from the incumbent's);
3. simulate the optimum and the optima of the optimistic bound mean - kappa x spread of the ensemble
   members' Cd (shapes predicted good that the members disagree on: where CFD teaches most), or, with
   ``explore: extrapolate``, first the optimum's step continued to the region's edge when it stopped short;
4. move the incumbent to the best converged CFD result if it beats it, and grow or shrink the radius by
   rho = actual / predicted improvement of that accepted step (without a move: of the optimum); a move
   to a candidate the surrogate predicted no gain for keeps the radius.

The loop stops after ``rounds`` rounds or when the radius falls below ``min_radius`` (with
``trust_region.restarts``, a region that moved the incumbent starts again at ``radius`` instead, as many
times as allowed). Every stage is
recorded in ``state.json`` when it ends and every CFD run is committed as it ends, so a killed loop
resumes where it was. ``rounds.md`` / ``rounds.json`` / ``rounds.png`` show each round.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

from aero_opt.errors import ConfigError
from aero_opt.io_utils import atomic_write, atomic_write_text


def _cfd(cfg, dcfg, db: Path, warm: Path | None, source: str, latents: dict, surfaces: dict | None, progress: bool,
         desc: str) -> dict:  # fmt: skip
    """Run the named shapes and return their samples by name. A shape already stored (by name, or the same
    surface to 1e-7 c under another name, e.g. a candidate equal to the incumbent) is not run again."""
    from aero_opt.cfd.store import SampleStore
    from aero_opt.samples.build import payloads, run_samples

    tasks = payloads(dcfg, [(source, name) for name in latents], warm, db, latents=latents, surfaces=surfaces)
    names = dict(zip((key for key, _ in tasks), latents))
    found: dict[str, object] = {}
    with SampleStore(db) as store:
        if surfaces is not None:
            for key, payload in tasks:
                hit = store.find_case(surfaces[names[key]], payload["conditions"], payload["template"])
                if hit is not None:
                    found[names[key]] = hit
        todo, seen = [], set()
        for key, payload in tasks:  # two candidates of one surface: one run
            sig = np.asarray(payload["surface"]).round(7).tobytes() if surfaces is not None else key.encode()
            if names[key] not in found and sig not in seen:
                todo.append((key, payload))
                seen.add(sig)
        run_samples(store, todo, workers=cfg.workers, scheduler=cfg.scheduler, progress=progress, desc=desc)
        by_key = {s.key: s for s in store.samples(status=None)}
        for key, name in names.items():
            if name not in found and key in by_key:
                found[name] = by_key[key]
            elif name not in found and surfaces is not None:
                found[name] = store.find_case(surfaces[name], tasks[0][1]["conditions"], dcfg.template)
    return {n: v for n, v in found.items() if v is not None}


def run_trust_region(cfg, progress: bool = True) -> str:
    """Run (or resume) the trust-region loop of the SBO config ``cfg``; returns ``rounds.md``'s text."""
    import torch

    from aero_opt.optimize import DesignProblem
    from aero_opt.optimize.problem import ConstraintTerm
    from aero_opt.sbo.stages import run_doe, shape_name, start_loop
    from aero_opt.constraint.region import SurfaceTrustRegion
    from aero_opt.sbo.trust_region import EDGE, displacement, improvement_ratio, member_spread, next_radius, region_after
    from aero_opt.study.context import encode_initial, initial_design, prepare, slug
    from aero_opt.study.schema import VerifySpec

    spec_tr = cfg.trust_region
    (spec,) = cfg.initial
    ls = start_loop(cfg)
    out, state, db, study, trainer, dcfg = ls.out, ls.state, ls.db, ls.study, ls.trainer, ls.dcfg
    warm = db.with_suffix(".warmstart.npz")
    if cfg.warm_start and not warm.is_file():
        from aero_opt.samples.build import warm_start_fields

        warm_start_fields(dataclasses.replace(dcfg, warm_start=True), warm, progress=progress)
    warm = warm if warm.is_file() else None
    exact = study.baseline == "outline"
    folder = out / "initial" / slug(spec)
    base = prepare(dataclasses.replace(study, device="cpu", verify=VerifySpec()), surrogate=False)
    z0 = encode_initial(base, spec, folder)
    design = initial_design(base, spec, z0, folder)

    def surface_of(z) -> np.ndarray:
        with torch.no_grad():
            return design(torch.as_tensor(z, dtype=torch.float32)).reshape(-1, 2).double().numpy()

    tr = state.data.setdefault("trust_region", {})
    if not state.done("initial"):
        name = shape_name(spec, "init", 0, z0.numpy())
        got = _cfd(cfg, dcfg, db, warm, "sbo-initial", {name: z0.numpy()}, {name: surface_of(z0)} if exact else None,
                   progress, "SBO initial airfoil CFD")[name]  # fmt: skip
        if got.status != "converged":
            raise ConfigError(f"{cfg.source}: the initial airfoil {spec}'s CFD run ended '{got.status}' "
                              f"({got.reason or 'no reason given'}); the loop needs a converged incumbent")  # fmt: skip
        tr.update(incumbent={"name": name, "z": z0.numpy().tolist(), "cd": got.cd, "cl": got.cl, "round": 0},
                  radius=spec_tr.radius, initial_cd=got.cd)  # fmt: skip
        state.mark("initial", cd=got.cd)
    if cfg.doe_samples and not state.done("doe-incumbent"):
        latents = run_doe(cfg, study, dcfg, db, warm, progress)  # samples already stored are not run again
        if not state.done("doe"):
            state.mark("doe")
        # the design of experiments' shapes are feasible by construction: the best one may start the region
        from aero_opt.cfd.store import SampleStore
        from aero_opt.samples.build import sample_key

        with SampleStore(db, readonly=True) as store:
            by_key = {x.key: x for x in store.samples(status="converged")}
        done = {n: by_key[k] for n in latents if (k := sample_key(n, dcfg.sample_conditions())) in by_key}
        best = min(done, key=lambda n: done[n].cd, default=None)
        if best is not None and done[best].cd < tr["incumbent"]["cd"]:
            tr["incumbent"] = {"name": best, "z": np.asarray(latents[best]).tolist(), "cd": done[best].cd,
                               "cl": done[best].cl, "round": 0}  # fmt: skip
        state.mark("doe-incumbent", incumbent=tr["incumbent"]["name"], cd=tr["incumbent"]["cd"])
    rows = state.data.get("rows", [])
    accepted = ("converged", "oscillating") if spec_tr.oscillating else ("converged",)
    if cfg.start is not None and not state.done("start"):
        zs = _start_code(cfg, design, base.terms, z0, base.settings.feasibility_tol)
        name = shape_name(spec, "start", 0, zs)
        got = _cfd(cfg, dcfg, db, warm, "sbo-start", {name: zs}, {name: surface_of(zs)} if exact else None, progress,
                   "SBO start CFD").get(name)  # fmt: skip
        status = got.status if got is not None else "missing"
        if got is not None and status in accepted and got.cd < tr["incumbent"]["cd"]:
            tr["incumbent"] = {"name": name, "z": zs.tolist(), "cd": got.cd, "cl": got.cl, "round": 0,
                               "start": cfg.start}  # fmt: skip
        state.mark("start", name=name, status=status, cd=got.cd if got is not None else None,
                   incumbent=tr["incumbent"]["name"])  # fmt: skip
    if spec_tr.oscillating and rows:
        _adopt_cycles(rows, tr, db, out, spec_tr.radius)
        state.data["rows"] = rows
        state.save()
    prev_model = None
    for k in range(1, cfg.rounds + 1):
        rdir = out / f"round-{k}"
        model_path = rdir / "surrogate" / "model.pt"
        if state.done(f"round-{k}"):
            prev_model = model_path
            continue
        restarted_at = tr.setdefault("restarted_at", [])  # the rounds that began a fresh region
        radius = region_after(spec_tr, float(tr["radius"]), len(restarted_at), _moved_in_region(tr))
        if radius is None:
            break
        if radius != float(tr["radius"]):  # a fresh region around the incumbent (trust_region.restarts)
            tr.update(radius=radius, region_from=tr["incumbent"]["name"])
            restarted_at.append(k)
            state.save()
        inc = tr["incumbent"]
        z_inc = design.start(torch.tensor(inc["z"], dtype=torch.float32))  # a DOE code gets zero surface modes
        if not state.done(f"train-{k}") or not model_path.is_file():  # a kept state holds the last round's model only
            init = str(prev_model) if prev_model is not None else cfg.surrogate_init
            options = {"init": init} if init is not None else {}
            if spec_tr.oscillating:
                options["oscillating"] = True
            trainer.train(cfg.surrogate_config, rdir / "surrogate", data=db, epochs=cfg.epochs, progress=progress,
                          jobs=cfg.workers, max_samples=0, **options)  # fmt: skip
            state.mark(f"train-{k}")
        prev_model = model_path
        scfg = dataclasses.replace(study, initial=(spec,), surrogate=trainer.surrogate, device="cpu",
                                   surrogate_options={"checkpoint": str(model_path)}, verify=VerifySpec(),
                                   out=str(rdir))  # fmt: skip
        ctx = prepare(scfg)
        centre = torch.as_tensor(surface_of(z_inc))
        region = ConstraintTerm(SurfaceTrustRegion(centre, radius), weight=spec_tr.weight,
                                mode="native" if _native(ctx) else "penalty")  # fmt: skip
        prob = DesignProblem(design, ctx.surrogate, ctx.conditions, z0, scfg.objective, [*ctx.terms, region],
                             scfg.latent_weight)  # fmt: skip
        f = rdir / "candidates.npz"
        if not f.is_file():
            codes, kinds = _candidates(design, ctx, scfg, spec_tr, z0, z_inc, centre, radius, region)
            with torch.no_grad():
                pred = [float(prob.evaluate(z.float()).prediction.cd.reshape(-1)[0]) for z in [z_inc, *codes]]
            spread = [member_spread(ctx.surrogate, ctx.conditions, design(z.float()).reshape(-1, 2)) for z in codes]
            rdir.mkdir(parents=True, exist_ok=True)
            atomic_write(f, lambda tmp: np.savez(open(tmp, "wb"), z=torch.stack(codes).numpy(), pred=np.array(pred[1:]),
                                                 pred_incumbent=pred[0], spread=np.array(spread), kinds=np.array(kinds)))  # fmt: skip
        with np.load(f) as d:
            codes_np, pred, pred_inc = d["z"], [float(x) for x in d["pred"]], float(d["pred_incumbent"])
            spread = [float(x) for x in d["spread"]]
            kinds = ([str(x) for x in d["kinds"]] if "kinds" in d.files else  # rounds recorded before explore existed
                     ["optimum"] + [f"bound {spec_tr.kappa * i:g}" for i in range(1, len(codes_np))])  # fmt: skip
        names = [shape_name(spec, f"tr{k}", i, z) for i, z in enumerate(codes_np)]
        latents = dict(zip(names, codes_np))
        got = _cfd(cfg, dcfg, db, warm, f"sbo-round-{k}", latents,
                   {n: surface_of(z) for n, z in latents.items()} if exact else None, progress,
                   f"SBO round {k} CFD")  # fmt: skip
        cands = []
        for i, n in enumerate(names):
            s = got.get(n)
            cands.append({"name": n, "kind": kinds[i], "predicted_cd": pred[i],
                          "member_spread": spread[i],
                          "cfd_cd": s.cd if s is not None and s.status in accepted else None,
                          "status": s.status if s is not None else "missing",
                          "displacement": displacement(design, torch.as_tensor(codes_np[i]), centre)})  # fmt: skip
        ok = [c for c in cands if c["cfd_cd"] is not None]
        best = min(ok, key=lambda c: c["cfd_cd"]) if ok else None
        moved = best is not None and best["cfd_cd"] < inc["cd"]
        if moved:
            j = names.index(best["name"])
            s = got[best["name"]]
            tr["incumbent"] = {"name": best["name"], "z": codes_np[j].tolist(), "cd": s.cd, "cl": s.cl, "round": k}
        # rho of the accepted step (the candidate the incumbent moved to), as in a classical trust region;
        # without a move, of the surrogate's optimum (0 when its run gave no Cd: oscillating, failed)
        step = best if moved else cands[0]
        rho = (improvement_ratio(inc["cd"], step["cfd_cd"], pred_inc, step["predicted_cd"])
               if step["cfd_cd"] is not None else 0.0)  # fmt: skip
        unpredicted = moved and not pred_inc - step["predicted_cd"] > 0
        new_radius = next_radius(spec_tr, radius, rho, at_edge=step["displacement"] >= EDGE * radius, unpredicted_gain=unpredicted)
        errs = [abs(c["predicted_cd"] - c["cfd_cd"]) for c in ok]
        row = {"round": k, "radius": radius, "next_radius": new_radius, "rho": rho, "rho_on": step["kind"],
               "incumbent_cd_before": inc["cd"], "predicted_incumbent_cd": pred_inc,
               "incumbent_cd": tr["incumbent"]["cd"], "incumbent": tr["incumbent"]["name"], "moved": moved,
               "cd_mae_counts": 1e4 * float(np.mean(errs)) if errs else None, "candidates": cands,
               "restarted": k in restarted_at}  # fmt: skip
        tr["radius"] = new_radius
        rows = [r for r in rows if r["round"] != k] + [row]
        state.data["rows"] = rows
        state.mark(f"round-{k}", rho=rho, radius=new_radius)
    np.save(out / "incumbent_z.npy", np.asarray(tr["incumbent"]["z"], dtype=np.float32))
    np.save(out / "incumbent_surface.npy", surface_of(tr["incumbent"]["z"]))
    text = rounds_markdown(cfg.name, spec, tr, rows)
    atomic_write_text(out / "rounds.md", text)
    atomic_write_text(out / "rounds.json", json.dumps({"initial_cd": tr["initial_cd"], "incumbent": {
        k: v for k, v in tr["incumbent"].items() if k != "z"}, "radius": tr["radius"], "rows": rows}, indent=2) + "\n")  # fmt: skip
    plot_rounds(tr, rows, out / "rounds.png")
    return text


def _moved_in_region(tr: dict) -> bool:
    """Whether the current region moved the incumbent: away from the one it was restarted around, or, in
    the first region, away from round 0's."""
    if "region_from" in tr:
        return tr["incumbent"]["name"] != tr["region_from"]
    return tr["incumbent"]["round"] > 0


def _candidates(design, ctx, scfg, spec_tr, z0, z_inc, centre, radius: float, region) -> tuple[list, list[str]]:
    """The round's design vectors and their kinds: the surrogate's optimum in the region (``optimum``),
    then per further candidate the optimum's step continued to the edge (``extrapolated``, with
    ``explore: extrapolate`` when the optimum stopped short) or the optimistic bound's optimum (``bound K``)."""
    import torch

    from aero_opt.optimize import DesignProblem, minimize
    from aero_opt.sbo.trust_region import ConfidenceBound, displacement, extrapolate_to_edge, pull_inside

    codes, kinds = [], []
    for j in range(spec_tr.candidates):
        if j == 1 and spec_tr.explore == "extrapolate" and _short(displacement(design, codes[0], centre), radius):
            codes.append(extrapolate_to_edge(design, z_inc, codes[0], centre, radius))
            kinds.append("extrapolated")
            continue
        sur = ctx.surrogate if j == 0 else ConfidenceBound(ctx.surrogate, spec_tr.kappa * j)
        prob = DesignProblem(design, sur, ctx.conditions, z0, scfg.objective, [*ctx.terms, region], scfg.latent_weight)
        res = minimize(prob, ctx.settings, start=z_inc)
        codes.append(pull_inside(design, z_inc, torch.as_tensor(res.z, dtype=torch.float32), centre, radius))
        kinds.append("optimum" if j == 0 else f"bound {spec_tr.kappa * j:g}")
    return codes, kinds


def _adopt_cycles(rows: list[dict], tr: dict, db: Path, out: Path, radius: float) -> None:
    """Count the finished rounds' limit cycles (``trust_region.oscillating`` turned on in a resumed loop):
    their candidates get their mean Cd, and the best of them becomes the incumbent when it beats it, with
    the radius back at ``radius`` (in place on ``rows`` and ``tr``)."""
    from aero_opt.cfd.store import SampleStore

    with SampleStore(db, readonly=True) as store:
        cycles = {(s.source, s.spec): s for s in store.samples(status="oscillating")}
    best = None
    for r in rows:
        for i, c in enumerate(r["candidates"]):
            s = cycles.get((f"sbo-round-{r['round']}", c["name"]))
            if c["cfd_cd"] is None and s is not None:
                c["cfd_cd"] = s.cd
                if best is None or s.cd < best[0].cd:
                    best = (s, r["round"], i)
    if best is not None and best[0].cd < tr["incumbent"]["cd"]:
        s, k, i = best
        with np.load(out / f"round-{k}" / "candidates.npz") as d:
            z = d["z"][i]
        adopted_at = max(r["round"] for r in rows) + 1
        tr["incumbent"] = {"name": s.spec, "z": z.tolist(), "cd": s.cd, "cl": s.cl, "round": k, "adopted": adopted_at}
        tr["radius"] = radius


def _start_code(cfg, design, terms: list, z0, tol: float) -> np.ndarray:
    """The design vector ``(d + K,)`` of ``cfg.start``, projected onto the study's geometric constraints
    (``terms``, holding within ``tol``) when it violates them."""
    import torch

    from aero_opt.study.doe import project_feasible

    z = np.load(cfg.start).reshape(-1)
    try:
        zt = design.start(torch.as_tensor(z, dtype=torch.float32))
    except ValueError as exc:
        raise ConfigError(f"{cfg.source}: start: {cfg.start}: {exc}") from None
    with torch.no_grad():
        initial = design(z0).reshape(-1, 2).to(torch.float64)
    zf = project_feasible(design, zt, initial, terms, tol=tol)
    if zf is None:
        names = ", ".join(t.constraint.name for t in terms if not t.constraint.needs_prediction)
        raise ConfigError(f"{cfg.source}: start: {cfg.start}: the design violates the study's constraints ({names}) "
                          "and 200 penalty steps did not bring it within them")  # fmt: skip
    return zf.astype(np.float32)


def _short(step: float, radius: float) -> bool:
    """Whether an optimum's step stopped short of the region's edge, yet moved (a step of zero has no
    direction to continue)."""
    from aero_opt.sbo.trust_region import EDGE

    return 0.02 * radius <= step < EDGE * radius


def _native(ctx) -> bool:
    from aero_opt.optimize.settings import supports_native

    return supports_native(ctx.settings.algorithm)


def rounds_markdown(name: str, spec: str, tr: dict, rows: list[dict]) -> str:
    """Per round: radius, rho, the incumbent, and each candidate's predicted and CFD Cd."""
    cd0 = tr["initial_cd"]
    fmt = lambda v, f=".5f": "-" if v is None else format(v, f)  # noqa: E731
    adopted = (f" (a limit cycle, made the incumbent when limit cycles began to count, before round "
               f"{tr['incumbent']['adopted']})" if "adopted" in tr["incumbent"] else "")  # fmt: skip
    if "start" in tr["incumbent"]:
        adopted += f" (the loop's start, `{tr['incumbent']['start']}`)"
    lines = [f"# Trust-region SBO: {name}", "",
             f"Initial airfoil {spec}: CFD Cd {cd0:.5f}. Incumbent now: CFD Cd {tr['incumbent']['cd']:.5f} "
             f"({100 * (tr['incumbent']['cd'] / cd0 - 1):+.1f} %), from round {tr['incumbent']['round']}{adopted}; "
             f"radius {tr['radius']:.4g} c.", "",
             "| round | incumbent Cd before | radius (c) | candidate | predicted Cd | members' spread | CFD Cd | CFD status | displacement (c) | rho | incumbent Cd after | surrogate error on the round (counts) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        for i, c in enumerate(r["candidates"]):
            head = (f"| {r['round']} | {r['incumbent_cd_before']:.5f} | {r['radius']:.4g} |" if i == 0 else "| | | |")
            on = r.get("rho_on", "optimum")  # rounds recorded before the accepted step set rho: the optimum's
            tail = (f" {r['rho']:.2f}{'' if on == 'optimum' else f' ({on})'} | {r['incumbent_cd']:.5f}"
                    f"{' (moved)' if r['moved'] else ''} | {fmt(r['cd_mae_counts'], '.1f')} |" if i == 0 else " | | |")  # fmt: skip
            lines.append(f"{head} {c['kind']} | {c['predicted_cd']:.5f} | {c['member_spread']:.5f} | {fmt(c['cfd_cd'])} | {c['status']} | "
                         f"{c['displacement']:.4f} |{tail}")  # fmt: skip
    lines += [f"\n{note}" for note in _incumbent_changes(rows)]
    restarts = [r for r in rows if r.get("restarted")]
    for i, r in enumerate(restarts, 1):
        lines.append(f"\nRound {r['round']} started a fresh region of {r['radius']:.4g} c around the incumbent "
                     f"(restart {i}, `trust_region.restarts`): the region before it had shrunk below `min_radius` "
                     "after moving the incumbent.")  # fmt: skip
    lines += ["", "rho: the accepted step's actual CFD improvement over the incumbent divided by the surrogate's predicted "
              "one (the candidate the incumbent moved to, named in brackets when it is not the optimum; without a move, "
              "the optimum's, 0 when its run gave no Cd or the surrogate predicted no gain); the radius shrinks below 0.25 "
              "and grows above 0.75 when that step reached the region's edge, and stays when the incumbent moved to a "
              "candidate the surrogate predicted no gain for. "
              "Candidates: `optimum` (the surrogate's, in the region), `bound K` (the optimum of the members' mean "
              "- K x their spread), `extrapolated` (the optimum's step continued to the region's edge, when it "
              "stopped short of it). CFD status `oscillating`: a limit cycle; with `trust_region.oscillating` its "
              "mean Cd over whole cycles counts (its band is in the dataset's `reason`), without it the run gives "
              "no Cd."]  # fmt: skip
    return "\n".join(lines) + "\n"


def _incumbent_changes(rows: list[dict]) -> list[str]:
    """A sentence for each round that began from another incumbent than the previous round ended with (limit
    cycles adopted when ``trust_region.oscillating`` was turned on in a resumed loop)."""
    notes = []
    for prev, r in zip(rows, rows[1:]):
        if abs(r["incumbent_cd_before"] - prev["incumbent_cd"]) > 1e-12:
            src = next(((q["round"], c["kind"]) for q in rows[:rows.index(r)] for c in q["candidates"]
                        if c["cfd_cd"] is not None and abs(c["cfd_cd"] - r["incumbent_cd_before"]) < 1e-12), None)  # fmt: skip
            what = f"round {src[0]}'s `{src[1]}` shape" if src else "an earlier round's shape"
            notes.append(f"Before round {r['round']} limit cycles began to count (`trust_region.oscillating`): "
                         f"{what}, a limit cycle of CFD Cd {r['incumbent_cd_before']:.5f}, became the incumbent "
                         f"(round {prev['round']} had ended at {prev['incumbent_cd']:.5f}) and the radius restarted "
                         f"at {r['radius']:.4g} c.")  # fmt: skip
    return notes


def plot_rounds(tr: dict, rows: list[dict], path: Path) -> None:
    """Incumbent and candidates' CFD Cd (and predictions) per round, radius on a second axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ks = [0] + [r["round"] for r in rows]
    ax.step(ks, [tr["initial_cd"]] + [r["incumbent_cd"] for r in rows], where="post", color="k", label="incumbent (CFD)")
    for r in rows:
        for c in r["candidates"]:
            mk = "o" if c["kind"] == "optimum" else "s"
            ax.plot(r["round"], c["predicted_cd"], mk, mfc="none", color="tab:blue")
            if c["cfd_cd"] is not None:
                ax.plot(r["round"], c["cfd_cd"], mk, color="tab:red")
    ax.plot([], [], "o", mfc="none", color="tab:blue", label="predicted (o optimum, s other candidates)")
    ax.plot([], [], "o", color="tab:red", label="CFD")
    ax.set_xlabel("round")
    ax.set_ylabel("Cd")
    ax2 = ax.twinx()
    ax2.step([r["round"] for r in rows], [r["radius"] for r in rows], where="mid", color="tab:green", alpha=0.6)
    ax2.set_ylabel("trust radius (c)", color="tab:green")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    from aero_opt.io_utils import atomic_write

    atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=120))
    plt.close(fig)
