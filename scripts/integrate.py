"""Run the integrand suite: error convergence slopes per method, beside the published rates (Pilleboue 2015).

  ./scripts/lab integrate                                  # JSON on stdout (default methods, n = 2^4 .. 2^14)
  ./scripts/lab integrate --table                          # the markdown table instead
  ./scripts/lab integrate --methods random,jitter --max-log2 12 --seeds 16 --out out/integrate
  ./scripts/lab integrate --domain disc --table             # over the disc of radius 0.5 centred at (0.5, 0.5)

Each method integrates random discs, half-planes (Heaviside) and Gaussians with n points for --seeds seeds; the mean
squared error against the exact integrals is fitted as n^slope. A method written METHOD:key=value[:key=value...]
takes those parameters (e.g. halton:randomize=owen); the default list randomizes the deterministic ones. lloyd and
fpo (and best candidate in the disc) run to n = 256 in the default list (their generation grows faster than n;
measures/integrands.py gives the times); named in --methods they run every n asked.

--domain disc: the points are the methods' patterns in the disc (Poisson disk and best candidate natively, every other
method through Shirley & Chiu's concentric map) and the integrands live in it: discs inside it, its segments cut by
half-planes, a centred Gaussian and plane waves cos(k.x + phi), each with its integral from geometry (Bessel J_1 for
the waves). A points:FILE row then holds points in the disc.
"""

from __future__ import annotations

import json
import time

import _cli

from addon.core.measures.integrands import (
    DEFAULT_MAX_N,
    DEFAULT_ROWS,
    DISC_DEFAULT_ROWS,
    PUBLISHED,
    convergence,
    estimate,
    families,
    instances,
)
from addon.core.samplers.registry import METHODS, check_params, method

DEFAULT_METHODS = ",".join(DEFAULT_ROWS)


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
    names = list(results["config"]["families"])
    head = " | ".join(f"{f} slope" for f in names)
    lines = [f"| method | {head} | Pilleboue et al. 2015 (discontinuous / smooth) |",
             "|---|" + "---|" * (len(names) + 1)]
    for row, r in results["methods"].items():
        cells = [f"mse {r[f]['mse'][0]:.3g} at n = {r['n'][0]}" if r[f]["slope"] is None else
                 f"{r[f]['slope']:.2f} ± {r[f]['slope_stderr']:.2f}" for f in names]
        published = PUBLISHED.get(row)
        if r.get("n_cap"):
            cells[0] += f" (n ≤ {r['n_cap']})"
        lines.append(f"| {row} | " + " | ".join(cells) + " | "
                     + (f"{published[0]:g} / {published[1]:g}" if published else "–") + " |")
    return "\n".join(lines)


def point_file_errors(row: str, problems: dict, domain: str = "square") -> dict:
    """A point file's mean squared integration error per family at its n (one set: no seeds, no slope)."""
    import numpy as np

    from addon.core.samplers.domain import inside_disc
    from addon.core.samplers.point_files import load_point_file

    x = load_point_file(row.partition(":")[2], label="--methods", dim=2)
    if domain == "disc" and not inside_disc(x, 1e-12).all():
        outside = int((~inside_disc(x, 1e-12)).sum())
        raise _cli.UsageError(f"--methods: {row.partition(':')[2]} has {outside} of {len(x)} points outside the disc "
                              "of radius 0.5 centred at (0.5, 0.5) (--domain disc integrates over it)")
    out: dict = {"n": [len(x)]}
    for name, (q, exact) in problems.items():
        e = estimate(name, x, q, domain) - exact
        out[name] = {"mse": [float(np.mean(e * e))], "slope": None, "slope_stderr": None}
    return out


def main(args) -> int:
    from addon.core.samplers.decorrelation import is_points

    domain = args.domain
    default = args.methods is None
    listed = ",".join(DISC_DEFAULT_ROWS if domain == "disc" else DEFAULT_ROWS) if default else args.methods
    texts = _cli.parse_list(listed, "--methods")  # an empty --methods is refused, not the default
    rows = [parse_row(r) for r in texts]
    lo = _cli.check_int(args.min_log2, "--min-log2", 0, 20)
    hi = _cli.check_int(args.max_log2, "--max-log2", lo + 1, 20)
    seeds = _cli.check_int(args.seeds, "--seeds", 2, 1000)
    count = _cli.check_int(args.instances, "--instances", 1, 1000)
    out = _cli.out_dir(args.out) if args.out else None
    problems = instances(args.seed, count, domain)
    ns = [2**k for k in range(lo, hi + 1)]
    results: dict = {"config": {"n": ns, "seeds": seeds, "instances": count, "instance_seed": args.seed,
                                "domain": domain, "families": list(families(domain))}, "published": PUBLISHED,
                     "methods": {}}
    bar = _cli.progress_bar(len(rows), "integrate", "method", quiet=args.quiet)
    for (name, params), text in zip(rows, texts):
        start, cpu = time.perf_counter(), time.process_time()
        cap = DEFAULT_MAX_N.get(text) if default else None
        if is_points(name):
            fit = point_file_errors(name, problems, domain)
        else:
            fit = convergence(name, ns, seeds, problems, domain=domain, max_n=cap, **params)
        where = ("native" if METHODS[name].disc is not None else "concentric map") if not is_points(name) else "file"
        results["methods"][text] = {"method": name, "params": params, **fit, "n_cap": cap,
                                    **({"disc_points": where} if domain == "disc" else {}),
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
    p.add_argument("--methods", default=None,
                   help=f"comma-separated METHOD[:key=value...] (default: {DEFAULT_METHODS}; in the disc also poisson, "
                        f"best_candidate; methods: {', '.join(METHODS)})")
    p.add_argument("--domain", default="square", choices=("square", "disc"),
                   help="integrate over the unit square (default) or the disc of radius 0.5 centred at (0.5, 0.5)")
    p.add_argument("--min-log2", type=int, default=4, help="smallest n = 2^K (default 4)")
    p.add_argument("--max-log2", type=int, default=14, help="largest n = 2^K (default 14)")
    p.add_argument("--seeds", type=int, default=16, help="randomizations per n (default 16)")
    p.add_argument("--instances", type=int, default=16, help="random integrands per family (default 16)")
    p.add_argument("--seed", type=int, default=0, help="seed of the integrand instances")
    p.add_argument("--table", action="store_true", help="print the markdown table instead of JSON")
    p.add_argument("--out", help="also write DIR/integrate.json and DIR/integrate.md")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    _cli.run(main, p)
