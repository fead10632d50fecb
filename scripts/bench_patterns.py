"""Benchmark the pattern core side by side with references in one run; prints JSON, ratios first.

  ./scripts/lab bench-patterns [--quick] [--max-m M]

Every figure is a ratio to a reference timed in the same process (scipy, plain `sobol`, the naive
best-candidate search, numpy's own uniform draw), so it travels between machines; absolute seconds
follow. Each function runs once as a warm-up (discarded), then in rounds side by side with its
reference, 1-9 times by its cost (cheap rows more), and each side's median is kept.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time

import _cli
import numpy as np

from addon.core.samplers.registry import METHODS, generate

BUDGET_S = 2.0  # seconds of repeats per function and row (one run at least)


def clock(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return time.perf_counter() - wall, time.process_time() - cpu, result


def side_by_side(fns: dict, budget: float, at_least: int = 1) -> tuple[dict, dict]:
    """{name: {"s", "cpu_s", "repeats"}} medians, and each function's last result."""
    warm = {name: clock(fn)[0] for name, fn in fns.items()}
    repeats = {name: max(at_least, min(9, int(budget / max(w, 1e-4)))) for name, w in warm.items()}
    runs, results = {name: [] for name in fns}, {}
    for r in range(max(repeats.values())):
        for name, fn in fns.items():
            if r < repeats[name]:
                wall, cpu, results[name] = clock(fn)
                runs[name].append((wall, cpu))
    medians = {name: {"s": statistics.median(w for w, _ in runs[name]),
                      "cpu_s": statistics.median(c for _, c in runs[name]), "repeats": repeats[name]} for name in fns}
    return medians, results


def row(case: str, ours: dict, reference: dict, reference_name: str, goal: float | None = None, **extra) -> dict:
    ratio = ours["s"] / reference["s"]
    out = {"case": case, "ratio": round(ratio, 3), "reference": reference_name}
    if goal is not None:
        out.update(goal_ratio=goal, meets_goal=bool(ratio <= goal))
    out.update(ratio_cpu=round(ours["cpu_s"] / reference["cpu_s"], 3), ours_s=ours["s"], reference_s=reference["s"],
               repeats=[ours["repeats"], reference["repeats"]], **{k: v for k, v in extra.items() if v is not None})
    return out


def uncached(name: str, n: int, dim: int = 2):
    """generate(name, n) computed every time: a method with a disk cache gets an empty cache folder."""
    if METHODS[name].cached is None:
        return lambda: generate(name, n, dim=dim)

    def run():
        before = os.environ.get("SAMPLING_LAB_CACHE")
        with tempfile.TemporaryDirectory(prefix="bench_cache_") as folder:
            os.environ["SAMPLING_LAB_CACHE"] = folder
            try:
                return generate(name, n, dim=dim)
            finally:
                if before is None:
                    del os.environ["SAMPLING_LAB_CACHE"]
                else:
                    os.environ["SAMPLING_LAB_CACHE"] = before
    return run


def halton_rows(budget):
    from scipy.stats import qmc

    for dim, goal in ((2, 0.2), (10, 0.5)):
        t, res = side_by_side({"ours": lambda d=dim: generate("halton", 10**6, dim=d),
                               "scipy": lambda d=dim: qmc.Halton(d, scramble=False).random(10**6)}, budget)
        ours, ref = res["ours"], res["scipy"]
        ulp = float((np.abs(ours - ref) / np.spacing(np.maximum(ours, ref).clip(1e-300))).max())
        yield row(f"halton 1e6 x {dim}-D", t["ours"], t["scipy"], "scipy qmc.Halton(scramble=False)", goal,
                  max_ulp_vs_scipy=ulp)


def sequence_rows(budget, max_m):
    """sobol_owen (2-D, 10-D) and the pmj family (2-D) at 2^12, 2^16, 2^20 against plain sobol."""
    from scipy.stats import qmc

    pmj_goal_s = {12: 0.02, 16: 0.3, 20: 5.0}  # the issue's absolute goals for pmj02 (a quiet 2-core machine)
    for m in (12, 16, 20):
        if m > max_m:
            yield {"case": f"2^{m} rows", "skipped": f"--max-m {max_m}"}
            continue
        n = 1 << m
        for dim in (2, 10):
            fns = {"sobol": lambda d=dim: generate("sobol", n, dim=d),
                   "scipy": lambda d=dim: qmc.Sobol(d, scramble=True, rng=0).random(n),
                   "sobol_owen": lambda d=dim: generate("sobol_owen", n, dim=d)}
            pmj = [name for name in ("pmj02", "pmj02bn") if name in METHODS] if dim == 2 else []
            fns.update({name: uncached(name, n) for name in pmj})
            t, _ = side_by_side(fns, budget)
            yield row(f"sobol_owen 2^{m} x {dim}-D", t["sobol_owen"], t["sobol"], "sobol (registry: scipy LMS + shift)",
                      3.0 if m == 20 else None, ratio_vs_scipy_raw=round(t["sobol_owen"]["s"] / t["scipy"]["s"], 3),
                      scipy_raw_s=t["scipy"]["s"])
            for name in pmj:
                yield row(f"{name} 2^{m} x 2-D", t[name], t["sobol"], "sobol (registry: scipy LMS + shift)",
                          issue_goal_s=pmj_goal_s[m] if name == "pmj02" else None,
                          cache="an empty cache folder every call (computed and stored)")
            if dim == 2:
                yield from ({"case": f"{name} 2^{m} x 2-D", "skipped": f"{name} is not in registry.METHODS"}
                            for name in ("pmj02", "pmj02bn") if name not in METHODS)


def poisson_row(quick):
    from scipy.spatial import cKDTree
    from scipy.stats import qmc

    from addon.core.samplers.poisson import hexagonal_distance

    def coverage(points):
        tree = cKDTree(points)
        d, _ = tree.query(np.random.default_rng(0).random((10**6, 2)))
        dmin = tree.query(points, k=2)[0][:, 1].min()
        return {"points": len(points), "rho": dmin / hexagonal_distance(len(points)),
                "uncovered_fraction": float(np.mean(d >= 0.01))}

    # scipy's fill_space takes seconds: its own budget gives it one or two runs, ours several.
    t, res = side_by_side({"ours": lambda: generate("poisson", None, radius=0.01, toroidal=False, seed=1),
                           "scipy": lambda: qmc.PoissonDisk(d=2, radius=0.01, rng=1).fill_space()},
                          0.5 if quick else BUDGET_S)
    return row("poisson maximal r=0.01", t["ours"], t["scipy"], "scipy qmc.PoissonDisk.fill_space", 1 / 25,
               goal_rho=0.78, coverage_ours=coverage(res["ours"]), coverage_scipy=coverage(res["scipy"]))


def best_candidate_rows(quick, budget):
    from scipy.spatial import cKDTree

    from addon.core.samplers.best_candidate import best_candidate, best_candidate_naive
    from addon.core.samplers.poisson import hexagonal_distance

    def dmin_rho(pts):
        return float(cKDTree(pts, boxsize=1.0).query(pts, k=2)[0][:, 1].min() / hexagonal_distance(len(pts)))

    small = 400  # the naive O(k q k) search, the reference, where it still runs in seconds
    fns = {"naive": lambda: best_candidate_naive(small, 2, np.random.default_rng(0))}
    # Timed on the computation itself (generate() would serve a shipped or cached table).
    sizes = (small, 2560) if quick else (small, 2560, 16384)
    fns.update({n: (lambda n=n: best_candidate(n, 2, np.random.default_rng(0))) for n in sizes})
    # The naive search is memory-bound and swings more with a shared machine than ours: 3 runs at least.
    t, res = side_by_side(fns, budget, at_least=1 if quick else 3)
    naive, fast = res["naive"], res[small]
    same = np.flatnonzero((naive != fast).any(axis=1))
    # Steps with < 2048 candidates draw them all (the same bits); later ones draw only those that
    # can win, so the points differ from there on but are Mitchell's (test_audit checks each step).
    reference = f"the naive {small}-point search, q=10"
    yield row(f"best_candidate q=10 n={small}", t[small], t["naive"], reference,
              identical_first=int(same[0]) if same.size else small, rho_ours=dmin_rho(fast), rho_naive=dmin_rho(naive))
    for n, goal in ((2560, 0.3), (16384, 4.0)):
        if n in sizes:
            yield row(f"best_candidate q=10 n={n}", t[n], t["naive"], reference, goal, rho=dmin_rho(res[n]))


def optimized_rows(quick, budget):
    """fpo and lloyd against naive references doing the same work: FPO's sweep point after point (the paper's
    order, fpo.sweep_sequential) and Lloyd steps through scipy.spatial.Voronoi with one shoelace polygon per cell
    (the audit's oracle), both for the same number of sweeps or steps; then one converged run of each, its rho
    beside the published figure."""
    from scipy.spatial import Voronoi

    from addon.core.samplers import fpo, lloyd
    from addon.core.samplers.poisson import hexagonal_distance

    def rho(pts):
        from scipy.spatial import cKDTree

        pts = np.mod(pts, 1.0)
        return float(cKDTree(pts, boxsize=1.0).query(pts, k=2)[0][:, 1].min() / hexagonal_distance(len(pts)))

    def voronoi_step(x):
        tiles = np.concatenate([x + (sx, sy) for sx in (0, -1, 1) for sy in (0, -1, 1)])
        vor = Voronoi(tiles)
        out = np.empty_like(x)
        for i in range(len(x)):
            poly = vor.vertices[vor.regions[vor.point_region[i]]]
            poly = poly[np.argsort(np.arctan2(*(poly - poly.mean(0)).T[::-1]))]
            px, py = poly[:, 0], poly[:, 1]
            qx, qy = np.roll(px, -1), np.roll(py, -1)
            cross = px * qy - qx * py
            area = cross.sum() / 2
            out[i] = ((px + qx) * cross).sum() / (6 * area), ((py + qy) * cross).sum() / (6 * area)
        return np.mod(out, 1.0)

    sweeps = 10 if quick else 30
    for n in (256,) if quick else (256, 1024):
        start = np.random.default_rng(0).random((n, 2))
        t, res = side_by_side({"ours": lambda s=start: fpo.optimize(s, sweeps)[0],
                               "naive": lambda s=start: fpo.optimize(s, sweeps, fpo.sweep_sequential)[0]}, budget)
        wall, _, (done, count) = clock(lambda s=start: fpo.optimize(s))
        naive = None
        if not quick and n == 256:  # time to convergence, point by point (seconds at this size)
            naive_s, _, (naive_done, naive_count) = clock(lambda s=start: fpo.optimize(s, None, fpo.sweep_sequential))
            naive = {"s": naive_s, "sweeps": naive_count, "rho": rho(naive_done), "ratio": round(wall / naive_s, 3)}
        yield row(f"fpo n={n}, {sweeps} sweeps", t["ours"], t["naive"], "fpo.sweep_sequential (the paper's "
                  "point-by-point sweep), the same sweeps", rho_ours=rho(res["ours"]), rho_naive=rho(res["naive"]),
                  converged={"s": wall, "sweeps": count, "rho": rho(done)}, converged_naive=naive, published_rho=0.93,
                  published="Schloemer, Heck & Deussen 2011: rho ~ 0.93 (local and global FPO)")

        def steps(x, k=sweeps):
            for _ in range(k):
                x = voronoi_step(x)
            return x
        t, res = side_by_side({"ours": lambda s=start: lloyd.relax(s, sweeps)[0], "naive": lambda s=start: steps(s)},
                              budget)
        wall, _, (done, count, _) = clock(lambda s=start: lloyd.relax(s))
        yield row(f"lloyd n={n}, {sweeps} steps", t["ours"], t["naive"], "scipy.spatial.Voronoi + a shoelace "
                  "polygon per cell, the same steps", max_difference=float(np.abs(res["ours"] - res["naive"]).max()),
                  converged={"s": wall, "steps": count, "rho": rho(done)})


def other_rows(budget):
    """The remaining methods at 10^6 x 2-D, against drawing as many uniform numbers with numpy."""
    for name in ("regular", "random", "jitter", "semijitter", "nrooks", "hammersley", "lp", "sobol"):
        n = 1000**2 if METHODS[name].n_rule == "power" else 10**6
        t, _ = side_by_side({"ours": lambda name=name, n=n: generate(name, n),
                             "numpy": lambda n=n: np.random.default_rng(0).random((n, 2))}, budget)
        yield row(f"{name} {n} x 2-D", t["ours"], t["numpy"], "numpy default_rng().random((n, 2))")


def main(args) -> int:
    import scipy

    max_m = _cli.check_int(args.max_m if args.max_m is not None else (16 if args.quick else 20), "--max-m", 12, 20)
    budget = BUDGET_S / 4 if args.quick else BUDGET_S
    records = [{"case": "setup", "numpy": np.__version__, "scipy": scipy.__version__, "cpus": os.cpu_count(),
                "ratio": "median seconds of ours / median of the reference, timed side by side in this run"}]
    records += list(halton_rows(budget))
    records += list(sequence_rows(budget, max_m))
    records.append(poisson_row(args.quick))
    records += list(best_candidate_rows(args.quick, budget))
    records += list(optimized_rows(args.quick, budget))
    records += list(other_rows(budget))
    _cli.print_json(records)
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--quick", action="store_true",
                   help="shorter repeats, rows up to 2^16 points, no 16384-point best candidate (< 2 min)")
    p.add_argument("--max-m", type=int, default=None,
                   help="largest m of the 2^m-point rows (sobol_owen, pmj02, pmj02bn): 12..20 (default 20, --quick 16)")
    _cli.run(main, p)
