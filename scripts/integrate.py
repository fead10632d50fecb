"""Run the integrand suite: error convergence slopes per method, beside the published rates (Pilleboue 2015).

  ./scripts/lab integrate                                  # JSON on stdout (default methods, n = 2^4 .. 2^14)
  ./scripts/lab integrate --table                          # the markdown table instead
  ./scripts/lab integrate --methods random,jitter --max-log2 12 --seeds 16 --out out/integrate

Each method integrates random discs, half-planes (Heaviside) and Gaussians with n points for --seeds seeds; the mean
squared error against the exact integrals is fitted as n^slope. A method written METHOD:key=value[:key=value...]
takes those parameters (e.g. halton:randomize=owen); the default list randomizes the deterministic ones.
"""

from __future__ import annotations

import json
import time

import _cli

from addon.core.measures.integrands import FAMILIES, PUBLISHED, convergence, instances
from addon.core.samplers.registry import METHODS, check_params, method

DEFAULT_METHODS = ("random,jitter,nrooks,cmj,oa_bose,sobol,sobol:randomize=owen,sobol_owen,halton:randomize=owen,"
                   "faure:randomize=owen,pmj02,lattice:randomize=shift,kronecker:randomize=shift,"
                   "fibonacci:randomize=shift,korobov:randomize=shift")


def parse_row(text: str) -> tuple[str, dict]:
    from addon.core.runs.request import points_row
    from addon.core.samplers.decorrelation import is_points

    if is_points(text):  # a user's own 2-D point set: its error at its one n (no slope)
        return points_row(text.partition(":")[2]), {}
    name, *items = text.split(":")
    m = method(name)
    if not m.min_dim <= 2 <= m.max_dim:
        raise _cli.UsageError(f"--methods: {name} has no 2-D points")
    params = _cli.parse_params(items)
    check_params(m, params)
    return name, params


def table(results: dict) -> str:
    names = list(FAMILIES)
    head = " | ".join(f"{f} slope" for f in names)
    lines = [f"| method | {head} | Pilleboue et al. 2015 (discontinuous / smooth) |",
             "|---|" + "---|" * (len(names) + 1)]
    for row, r in results["methods"].items():
        cells = [f"mse {r[f]['mse'][0]:.3g} at n = {r['n'][0]}" if r[f]["slope"] is None else
                 f"{r[f]['slope']:.2f} ± {r[f]['slope_stderr']:.2f}" for f in names]
        published = PUBLISHED.get(row)
        lines.append(f"| {row} | " + " | ".join(cells) + " | "
                     + (f"{published[0]:g} / {published[1]:g}" if published else "–") + " |")
    return "\n".join(lines)


def point_file_errors(row: str, problems: dict) -> dict:
    """A point file's mean squared integration error per family at its n (one set: no seeds, no slope)."""
    import numpy as np

    from addon.core.samplers.point_files import load_point_file

    x = load_point_file(row.partition(":")[2], label="--methods", dim=2)
    out: dict = {"n": [len(x)]}
    for name, (q, exact) in problems.items():
        e = FAMILIES[name].value(x, q).mean(axis=1) - exact
        out[name] = {"mse": [float(np.mean(e * e))], "slope": None, "slope_stderr": None}
    return out


def main(args) -> int:
    from addon.core.samplers.decorrelation import is_points

    rows = [parse_row(r) for r in _cli.parse_list(args.methods, "--methods")]
    lo = _cli.check_int(args.min_log2, "--min-log2", 0, 20)
    hi = _cli.check_int(args.max_log2, "--max-log2", lo + 1, 20)
    seeds = _cli.check_int(args.seeds, "--seeds", 2, 1000)
    count = _cli.check_int(args.instances, "--instances", 1, 1000)
    out = _cli.out_dir(args.out) if args.out else None
    problems = instances(args.seed, count)
    ns = [2**k for k in range(lo, hi + 1)]
    results: dict = {"config": {"n": ns, "seeds": seeds, "instances": count, "instance_seed": args.seed,
                                "families": list(FAMILIES)}, "published": PUBLISHED, "methods": {}}
    bar = _cli.progress_bar(len(rows), "integrate", "method", quiet=args.quiet)
    for (name, params), text in zip(rows, _cli.parse_list(args.methods, "--methods")):
        start, cpu = time.perf_counter(), time.process_time()
        fit = point_file_errors(name, problems) if is_points(name) else convergence(name, ns, seeds, problems,
                                                                                       **params)
        results["methods"][text] = {"method": name, "params": params, **fit,
                                    "seconds": round(time.perf_counter() - start, 2),
                                    "cpu_seconds": round(time.process_time() - cpu, 2)}
        bar.update()
    bar.close()
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "integrate.json").write_text(json.dumps(results, indent=2) + "\n")
        (out / "integrate.md").write_text(table(results) + "\n")
    if args.table:
        print(table(results))
    else:
        _cli.print_json(results)
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--methods", default=DEFAULT_METHODS,
                   help=f"comma-separated METHOD[:key=value...] (methods: {', '.join(METHODS)})")
    p.add_argument("--min-log2", type=int, default=4, help="smallest n = 2^K (default 4)")
    p.add_argument("--max-log2", type=int, default=14, help="largest n = 2^K (default 14)")
    p.add_argument("--seeds", type=int, default=16, help="randomizations per n (default 16)")
    p.add_argument("--instances", type=int, default=16, help="random integrands per family (default 16)")
    p.add_argument("--seed", type=int, default=0, help="seed of the integrand instances")
    p.add_argument("--table", action="store_true", help="print the markdown table instead of JSON")
    p.add_argument("--out", help="also write DIR/integrate.json and DIR/integrate.md")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _cli.run(main, p)
