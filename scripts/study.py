"""Speed against error: scenes x methods x spp x seeds, serial or on Dask workers.

  ./scripts/lab study --out out/study                      # the default study
  ./scripts/lab study --scenes edge,zone_plate --methods random,jitter \\
      --spp 1,4,16,64 --seeds 2 --workers 2 --out out/small              # a LocalCluster of 2 processes
  ./scripts/lab study ... --scheduler tcp://host:8786      # an existing Dask cluster

Seeds: without --seeds the study is adaptive: every cell (scene, row, spp) starts with 8 seeds, and seeds are
added where the 95 % interval of its expected RMSE is wider than --precision (10 %) of it, up to --max-seeds (32);
summary.md says where the cap was hit. --seeds N fixes N. Each seed is a new draw of the pattern and of its
per-pixel decorrelation; a deterministic pattern in shared mode (regular) gets one seed: every seed would give the
same bits. The first 2 seeds of a cell are timed; the others measure error only.

DIR/points.jsonl grows as points finish; rerunning skips finished points (resume).
Outputs: points.csv, points.json, errors.json (expected RMSE and its interval per cell), slopes.json,
summary.md, plot_<scene>.png.
"""

from __future__ import annotations

import json
import os
import sys

import _cli

from addon.core.study.statistics import MAX_SEEDS, MIN_SEEDS, PRECISION
from addon.core.study.sweep import default_methods

DEFAULT_SCENES = "checkerboard,edge,zone_plate"
DEFAULT_METHODS = ",".join(default_methods())  # the registry's in_default_study entries
DEFAULT_SPP = "1,4,16,64,256,1024"


def max_workers() -> int:
    return 4 * (os.cpu_count() or 1)


def request_of(args):
    """The study request of the parsed options (addon.core.study.driver.StudyRequest), checked at the door."""
    from addon.core.study.driver import StudyRequest, parse_fit_spp

    _cli.check_int(args.workers, "--workers", 0, max_workers())
    return StudyRequest(tuple(_cli.parse_list(args.scenes, "--scenes")), tuple(_cli.parse_list(args.methods,
                        "--methods")), tuple(_cli.parse_int_list(args.spp, "--spp")), args.evaluator, args.mode,
                        _cli.parse_resolution(args.resolution), args.seeds, args.max_seeds, args.precision,
                        parse_fit_spp(args.fit_spp), args.target).check()


def main(args) -> int:
    from addon.blender.study_cluster import connect, runner
    from addon.core.render.run_folder import claim_folder
    from addon.core.study.driver import run_study, study_outputs
    from addon.core.study.study_plots import write_plots

    req = request_of(args)
    if args.scheduler:  # a cluster that cannot run the points is refused before --out is made
        connect(args.scheduler).close()
    with claim_folder(args.out) as out:  # a refused run leaves no --out folder and no lock file
        def bar(total, initial):
            return _cli.progress_bar(total, "study", "point", initial=initial)

        records = run_study(req, out / "points.jsonl", runner(args.workers, args.scheduler, bar),
                            lambda line: print(line, file=sys.stderr))
        records, summary = study_outputs(req, records, out)
        write_plots(records, out, summary)
    print(json.dumps({"points": len(records), **summary.as_json()}, indent=1))
    return 0


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("--scenes", default=DEFAULT_SCENES)
    p.add_argument("--methods", default=DEFAULT_METHODS)
    p.add_argument("--spp", default=DEFAULT_SPP)
    p.add_argument("--seeds", type=int, default=None,
                   help=f"seeds per cell (default: adaptive, {MIN_SEEDS} to --max-seeds until --precision)")
    p.add_argument("--max-seeds", type=int, default=MAX_SEEDS, help=f"adaptive study: at most this many seeds a "
                                                                     f"cell (default {MAX_SEEDS})")
    p.add_argument("--precision", type=float, default=PRECISION,
                   help="adaptive study: the RMSE interval's half-width goal, a fraction of the RMSE (default 0.1)")
    p.add_argument("--fit-spp", default=None, help="LOW:HIGH: the spp range of the slopes (default: all)")
    p.add_argument("--evaluator", default="twin", choices=("twin", "cycles"))
    p.add_argument("--mode", default=None, help="decorrelation mode of every row (default: each method's own, "
                                                "else shift; method@mode picks one row's)")
    p.add_argument("--resolution", default=None, help="WxH (default: each scene's own)")
    p.add_argument("--target", type=float, default=0.01, help="RMSE for the 'first to reach' table")
    p.add_argument("--workers", type=int, default=0, help="Dask LocalCluster worker processes (0: serial)")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://...)")
    p.add_argument("--out", required=True)
    _cli.run(main, p)
