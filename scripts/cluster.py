"""A Dask cluster by hand: Dask's own scheduler and workers, each able to import this checkout.

  ./scripts/lab cluster scheduler                          # on one machine: prints "Scheduler at: tcp://HOST:8786"
  ./scripts/lab cluster worker tcp://HOST:8786             # on each machine with this checkout (one per core)

then, from anywhere, the study: `study --scheduler tcp://HOST:8786 --out out/study` (a verb of ./scripts/lab).

Both are `dask scheduler` and `dask worker` (distributed's own command line) started with this checkout first on
PYTHONPATH: the workers run the study's points, and the scheduler must import them too, to read the task graph.
A worker has one thread (one Blender state per process); `--nworkers N` starts N of them. Every option after the
role (and the worker's ADDRESS) goes to Dask as it is, e.g. `scheduler --host 127.0.0.1 --port 0`
(`./scripts/lab cluster scheduler --help` is Dask's own help). Stop either with Ctrl-C.
"""

from __future__ import annotations

import argparse
import os
import sys

import _cli


def main(args) -> int:
    from addon.blender.study_cluster import checkout_env, dask_command

    argv = dask_command(args.role, args.address, args.extra)
    print(f"==> {args.role}: {' '.join(['dask', args.role, *argv[3:]])} (PYTHONPATH starts with {_cli.ROOT})",
          file=sys.stderr, flush=True)
    os.execve(sys.executable, argv, checkout_env())
    return 0  # not reached


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("role", choices=("scheduler", "worker"), help="scheduler or worker")
    p.add_argument("address", nargs="?", default=None, help="the scheduler's address (worker only)")
    p.add_argument("extra", nargs=argparse.REMAINDER, help="options passed to Dask as they are")
    _cli.run(main, p)
