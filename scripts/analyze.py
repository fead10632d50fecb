"""Print the analysis of a point set (.npy or .csv) as JSON.

  ./scripts/lab patterns halton --n 256 --out out/halton.npy
  ./scripts/lab analyze out/halton.npy
  ./scripts/lab analyze out/halton.npy --toroidal
  ./scripts/lab analyze out/poisson.npy --pcf-plot out/poisson_pcf.png --periodogram out/poisson_spectrum.png
  ./scripts/lab analyze out/poisson_disc.npy --domain disc

The JSON holds the L2-star, centred, wrap-around, symmetric and mixture L2 discrepancies, spacing and (2-D) the
star discrepancy, periodogram and pair correlation function g(r) (r in units of the hexagonal packing distance;
random points give g ~ 1), and the frontier measures (addon/core/measures/frontier.py): effective_nyquist and
oscillation of the radial power spectrum as psa defines them (2-D, N <= 4096), t_value of a base-2 net (n = 2^m; d-D:
the worst 2-D projection, every pair under t_value_pairs) and diaphony (Zinterhof, normalized as UTK: one point
gives 1); --pcf-plot draws g(r) as a PNG. Measures that need 2-D points are listed under
"omitted" (and said in one line on stderr) for other dimensions.

--domain disc: a set in the disc of radius 0.5 centred at (0.5, 0.5) (patterns --domain disc). The JSON's
"measured_on" says what each measure is of: discrepancies, t_value, diaphony and the spectrum measures of the
inverse concentric map's preimage in the unit square; min_distance and rho of the disc set (rho against d_hex of
the disc's area); the pair correlation and coverage radius are omitted.

A .csv holds one point a line, comma-separated numbers in [0, 1]; one header line (e.g. x,y) is
allowed. The first bad line (not a number, NaN, outside [0, 1], a different count) is named.
"""

from __future__ import annotations

from pathlib import Path

import _cli
import numpy as np

from addon.core.measures.analysis import analyze

MAX_POINTS = 20_000  # the L2-star discrepancy is O(N^2 d): 4e8 pair products at this size


def load_points(path: Path) -> np.ndarray:
    """The file's points by the core's one loader (addon/core/samplers/point_files.py: the first bad line named)."""
    from addon.core.samplers.point_files import load_point_file

    return load_point_file(path, label="FILE", max_points=MAX_POINTS)


def main(args, prog: str = "analyze") -> int:
    path = _cli.in_file(args.file, (".npy", ".csv"), "FILE")
    points = load_points(path)
    try:
        result = analyze(points, toroidal=args.toroidal, domain=getattr(args, "domain", "square"))
    except ValueError as exc:
        raise _cli.UsageError(f"FILE: {path}: {exc}") from None
    if args.pcf_plot:
        if result.get("domain") == "disc":
            raise _cli.UsageError("--pcf-plot: the pair correlation is of sets in the unit torus; not computed with "
                                  "--domain disc")
        if "pair_correlation" not in result:
            raise _cli.UsageError(f"--pcf-plot: the pair correlation is 2-D only; {path} is {points.shape[1]}-D")
        plot_pcf(result["pair_correlation"], _cli.out_file(args.pcf_plot, (".png",), "--pcf-plot"), path.stem)
    if args.periodogram:
        if points.shape[1] != 2:
            raise _cli.UsageError(f"--periodogram: the periodogram is 2-D only; {path} is {points.shape[1]}-D")
        write_periodogram(points, _cli.out_file(args.periodogram, (".png",), "--periodogram"))
    _cli.print_json(result)
    if result.get("omitted"):
        reasons = sorted(set(result["omitted"].values()))
        _cli.note(f"not computed: {', '.join(result['omitted'])} ({'; '.join(reasons)})", prog)
    return 0


def write_periodogram(points: np.ndarray, out: Path) -> None:
    """The periodogram as the figures draw it (raster.periodogram_image of analysis.periodogram), as a PNG."""
    from addon.core.figures.raster import periodogram_image
    from addon.core.measures.analysis import periodogram
    from addon.core.render.exr_io import write_png

    write_png(out, srgb8=periodogram_image(np.asarray(periodogram(points[:, :2])["image"]), 512))


def plot_pcf(pcf: dict, out: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from addon.core.render.exr_io import atomic_write

    fig, ax = plt.subplots(figsize=(5, 3.2), dpi=120)
    ax.axhline(1.0, color="0.6", lw=0.8, ls="--")
    ax.plot(pcf["r"], pcf["g"], color="tab:blue", lw=1.5, drawstyle="steps-mid")
    ax.set(xlabel="r / d_hex (hexagonal packing distance)", ylabel="g(r)", title=f"pair correlation: {title}",
           xlim=(0, max(pcf["r"]) * 1.02), ylim=(0, None))
    fig.tight_layout()
    atomic_write(out, lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)


if __name__ == "__main__":
    p = _cli.parser(__doc__)
    p.add_argument("file", metavar="FILE", help="an (N, dim) .npy, or a .csv of one point a line (one header line "
                                                "allowed)")
    p.add_argument("--toroidal", action="store_true", help="distances wrap around the unit square")
    p.add_argument("--pcf-plot", help="also draw the pair correlation function g(r) as this PNG (2-D)")
    p.add_argument("--periodogram", help="also write the periodogram (2-D) as this PNG")
    p.add_argument("--domain", default="square", choices=("square", "disc"),
                   help="square (default) or disc: a set in the disc of radius 0.5 centred at (0.5, 0.5)")
    _cli.run(lambda args: main(args, p.prog), p)
