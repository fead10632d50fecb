"""Numbers that describe a point set: discrepancy, spacing, coverage and spectrum.

Every function returns plain numbers (and the periodogram also an image array for boards).
"""

from __future__ import annotations

import math

import numpy as np

from ..samplers.poisson import hexagonal_distance

L2_CHUNK_ELEMENTS = 1 << 24  # pairs x dims held at once by the Warnock double sum


def _check_points(points: np.ndarray, dim: int | None = None) -> np.ndarray:
    x = np.asarray(points, dtype=np.float64)
    if x.ndim != 2 or len(x) == 0:
        raise ValueError(f"points: expected a non-empty (N, dim) array, got shape {x.shape}")
    if dim is not None and x.shape[1] != dim:
        raise ValueError(f"points: this measure is {dim}-D only, got {x.shape[1]}-D")
    bad = ~((x >= 0) & (x <= 1)).all(axis=1)  # NaN compares False: bad too
    if bad.any():
        row = int(np.argmax(bad))
        raise ValueError(f"points: coordinates must lie in [0, 1]; row {row} (counting from 0) is "
                         f"{np.array2string(x[row], separator=', ', threshold=8)}")
    return x


def l2_star_discrepancy(points) -> float:
    """Warnock's closed form, the double sum taken in row chunks (memory O(chunk), not O(N^2))."""
    x = _check_points(points)
    n, d = x.shape
    first = 3.0**-d
    # The three terms nearly cancel for good sets: sum exactly (fsum) to keep ~1e-15 relative.
    second = 2.0 ** (1 - d) / n * math.fsum(np.prod(1.0 - x * x, axis=1))
    third = _pair_sum(x, lambda a, b: 1.0 - np.maximum(a, b)) / (n * n)
    return math.sqrt(max(0.0, math.fsum([first, -second, third])))


def _pair_sum(x: np.ndarray, kernel) -> float:
    """sum_i sum_j prod_k kernel(x_ik, x_jk), in row chunks (memory O(chunk)), summed exactly (fsum)."""
    n, d = x.shape
    rows = max(1, L2_CHUNK_ELEMENTS // (n * d))
    parts: list[float] = []
    for start in range(0, n, rows):
        parts.extend(np.prod(kernel(x[start:start + rows, None, :], x[None, :, :]), axis=2).sum(axis=1))
    return math.fsum(parts)


def symmetric_discrepancy(points) -> float:
    """Hickernell's symmetric L2 discrepancy (1998): SD^2 = (4/3)^d - 2/n sum_i prod_k (1 + 2 x_ik - 2 x_ik^2)
    + 2^d / n^2 sum_i sum_j prod_k (1 - |x_ik - x_jk|). scipy.stats.qmc has no SD; this is its closed form."""
    x = _check_points(points)
    n, d = x.shape
    second = 2.0 / n * math.fsum(np.prod(1 + 2 * x - 2 * x * x, axis=1))
    third = 2.0**d / (n * n) * _pair_sum(x, lambda a, b: 1 - np.abs(a - b))
    return math.sqrt(max(0.0, math.fsum([(4 / 3) ** d, -second, third])))


SCIPY_DISCREPANCIES = {"centered": "CD", "wraparound": "WD", "mixture": "MD"}


def l2_discrepancy(points, kind: str) -> float:
    """Hickernell's centred or wrap-around, or Zhou et al.'s mixture L2 discrepancy through
    scipy.stats.qmc.discrepancy (which returns the square: the root is given, like l2_star_discrepancy), or
    the symmetric one (symmetric_discrepancy)."""
    from scipy.stats import qmc

    x = _check_points(points)
    if kind == "symmetric":
        return symmetric_discrepancy(x)
    if kind not in SCIPY_DISCREPANCIES:
        raise ValueError(f"kind: one of {', '.join(SCIPY_DISCREPANCIES)}, symmetric; got {kind!r}")
    return math.sqrt(max(0.0, float(qmc.discrepancy(x, method=SCIPY_DISCREPANCIES[kind]))))


L2_LABELS = {"centered_l2_discrepancy": "centred L2", "wraparound_l2_discrepancy": "wrap-around L2",
             "mixture_l2_discrepancy": "mixture L2", "symmetric_l2_discrepancy": "symmetric L2"}


def l2_discrepancies(points) -> dict:
    """The centred, wrap-around, mixture and symmetric L2 discrepancies (l2_discrepancy) by name."""
    x = _check_points(points)
    return {f"{kind}_l2_discrepancy": l2_discrepancy(x, kind) for kind in (*SCIPY_DISCREPANCIES, "symmetric")}


PCF_BINS = 40
PCF_RANGE = 2.5  # r_max in units of the hexagonal packing distance


def pair_correlation(points, bins: int = PCF_BINS, r_max: float = PCF_RANGE) -> dict:
    """The pair correlation function g(r) of a 2-D point set on the torus (UTK's PCF, with a box kernel):
    g = pairs at toroidal distance in [r1, r2) over the n (n - 1) / 2 pi (r2^2 - r1^2) expected of uniform points,
    so random points give g ~ 1 and a blue-noise set g ~ 0 below its minimum distance. r is in units of the
    hexagonal packing distance d_hex(n) (so sets of any n compare), bins of equal width up to r_max (and at most
    0.5 in the unit torus, where a disc still has area pi r^2)."""
    from scipy.spatial import cKDTree

    x = _check_points(points, 2)
    n = len(x)
    if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 1000:
        raise ValueError(f"bins: must be an integer in [1, 1000], got {bins!r}")
    if not isinstance(r_max, (int, float)) or not 0 < r_max <= 10:
        raise ValueError(f"r_max: must be a number in (0, 10] (units of d_hex), got {r_max!r}")
    unit = hexagonal_distance(n)
    reach = min(r_max * unit, 0.5)
    edges = np.linspace(0.0, reach, bins + 1)
    counts = np.zeros(bins)
    if n > 1:
        wrapped = np.mod(x, 1.0)
        pairs = cKDTree(wrapped, boxsize=1.0).query_pairs(reach, output_type="ndarray")
        d = np.abs(wrapped[pairs[:, 0]] - wrapped[pairs[:, 1]])
        d = np.minimum(d, 1.0 - d)
        counts = np.histogram(np.hypot(d[:, 0], d[:, 1]), bins=edges)[0].astype(np.float64)
    expected = n * (n - 1) / 2 * math.pi * np.diff(edges**2)
    return {"r": ((edges[:-1] + edges[1:]) / 2 / unit).tolist(), "g": (counts / expected).tolist(),
            "unit": unit}


MAX_STAR_POINTS = 4096


def star_discrepancy_2d(points) -> float:
    """Exact D* = sup over anchored boxes |count/N - area|, over all critical corners.

    Corners lie at point coordinates (or 1); closed boxes bound count/N - area from above,
    open boxes bound area - count/N. A 2-D cumulative count table makes it O(N^2).
    """
    x = _check_points(points, 2)
    n = len(x)
    if n > MAX_STAR_POINTS:
        raise ValueError(f"points: exact star discrepancy allows N <= {MAX_STAR_POINTS}, got {n}")
    xs = np.unique(np.append(x[:, 0], 1.0))
    ys = np.unique(np.append(x[:, 1], 1.0))
    rx = np.searchsorted(xs, x[:, 0])
    ry = np.searchsorted(ys, x[:, 1])
    hist = np.zeros((len(xs), len(ys)), dtype=np.int64)
    np.add.at(hist, (rx, ry), 1)
    closed = hist.cumsum(0).cumsum(1)  # points with x <= xs[a] and y <= ys[b]
    area = np.outer(xs, ys)
    over = float(np.max(closed / n - area))
    open_count = np.zeros_like(closed)
    open_count[1:, 1:] = closed[:-1, :-1]  # points with x < xs[a] and y < ys[b]
    under = float(np.max(area - open_count / n))
    return float(max(over, under))


def min_distance(points, toroidal: bool = False) -> float:
    from scipy.spatial import cKDTree

    x = _check_points(points)
    if len(x) < 2:
        return math.inf
    tree = cKDTree(np.mod(x, 1.0) if toroidal else x, boxsize=1.0 if toroidal else None)
    d, _ = tree.query(np.mod(x, 1.0) if toroidal else x, k=2)
    return float(d[:, 1].min())


def normalized_radius(points, toroidal: bool = False) -> float:
    """rho = d_min / d_hex (2-D): about 0.72-0.79 for good blue noise, 1 for a hexagonal lattice."""
    x = _check_points(points, 2)
    return min_distance(x, toroidal) / hexagonal_distance(len(x))


def coverage_radius(points, toroidal: bool = False) -> float:
    """Radius of the largest empty circle centred in the unit square (2-D).

    Candidates are circumcentres of the Delaunay triangles of the points together with
    their periodic copies (torus) or their mirror images across the square's sides, which
    makes the Voronoi vertices on the boundary and the corners circumcentres too.
    """
    from scipy.spatial import Delaunay, cKDTree

    x = _check_points(points, 2)
    copies = []
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            if toroidal:
                copies.append(x + (a, b))
            else:
                cx = x[:, 0] if a == 0 else (-x[:, 0] if a < 0 else 2.0 - x[:, 0])
                cy = x[:, 1] if b == 0 else (-x[:, 1] if b < 0 else 2.0 - x[:, 1])
                copies.append(np.stack([cx, cy], axis=1))
    cloud = np.unique(np.concatenate(copies), axis=0)
    tri = Delaunay(cloud)
    p = cloud[tri.simplices]  # (T, 3, 2)
    a, b, c = p[:, 0], p[:, 1], p[:, 2]
    d = 2 * (a[:, 0] * (b[:, 1] - c[:, 1]) + b[:, 0] * (c[:, 1] - a[:, 1]) + c[:, 0] * (a[:, 1] - b[:, 1]))
    ok = np.abs(d) > 1e-300
    a2, b2, c2 = (a * a).sum(1), (b * b).sum(1), (c * c).sum(1)
    ux = (a2 * (b[:, 1] - c[:, 1]) + b2 * (c[:, 1] - a[:, 1]) + c2 * (a[:, 1] - b[:, 1]))[ok] / d[ok]
    uy = (a2 * (c[:, 0] - b[:, 0]) + b2 * (a[:, 0] - c[:, 0]) + c2 * (b[:, 0] - a[:, 0]))[ok] / d[ok]
    centres = np.stack([ux, uy], axis=1)
    eps = 1e-12
    inside = ((centres >= -eps) & (centres <= 1 + eps)).all(axis=1)
    centres = np.clip(centres[inside], 0.0, 1.0)
    tree = cKDTree(x, boxsize=1.0 + 1e-12 if toroidal else None)
    dist, _ = tree.query(np.mod(centres, 1.0) if toroidal else centres)
    return float(dist.max())


MAX_PERIODOGRAM_WORK = 4e9  # (2K+1)^2 * N complex products


def periodogram(points, k_max: int = 32) -> dict:
    """P(k) = |sum_j exp(-2 pi i k.x_j)|^2 / N on the integer grid |kx|, |ky| <= k_max (2-D).

    Returns the image (2K+1, 2K+1) with k = 0 in the centre (DC set to 0 for display), the
    radial average per integer |k|, and the anisotropy per ring in dB (10 log10 var/mean^2).
    """
    x = _check_points(points, 2)
    n = len(x)
    if not isinstance(k_max, int) or not 1 <= k_max <= 512:
        raise ValueError(f"k_max: must be an integer in [1, 512], got {k_max!r}")
    if (2 * k_max + 1) ** 2 * n > MAX_PERIODOGRAM_WORK:
        raise ValueError(f"k_max: {k_max} with N = {n} exceeds {MAX_PERIODOGRAM_WORK:.0e} products; lower k_max")
    k = np.arange(-k_max, k_max + 1)
    ex = np.exp(-2j * np.pi * np.outer(k, x[:, 0]))
    ey = np.exp(-2j * np.pi * np.outer(k, x[:, 1]))
    power = np.abs(ey @ ex.T) ** 2 / n  # rows ky (top = -K), columns kx
    image = power.copy()
    image[k_max, k_max] = 0.0
    radius = np.rint(np.hypot(*np.meshgrid(k, k))).astype(int)
    rings = np.arange(1, k_max + 1)
    radial, anisotropy = [], []
    for r in rings:
        ring = power[radius == r]
        mean = ring.mean()
        radial.append(float(mean))
        anisotropy.append(float(10 * np.log10(ring.var() / mean**2)) if mean > 0 and ring.var() > 0 else -np.inf)
    return {"image": image, "frequencies": rings.tolist(), "radial_mean": radial, "anisotropy_db": anisotropy}


DISC_MEASURED_ON = {
    "square preimage": "discrepancies, star discrepancy, t_value, diaphony, periodogram, effective_nyquist and "
                       "oscillation: of the inverse concentric map's preimage in the unit square (what the disc set "
                       "was made from, or would be; the map keeps areas, so uniformity there is uniformity in the "
                       "disc; computed in floats, a round trip within ~1e-15, so a point exactly on an interval's "
                       "edge, like unscrambled Hammersley's i / N, may cross it)",
    "disc": "min_distance (plane distances in the disc) and rho = min_distance / d_hex of N points in the disc's "
            "area pi / 4",
}
DISC_OMITTED = {"pair_correlation": "normalised for the unit torus; not computed for a disc set",
                "coverage_radius": "the largest empty circle of the unit square; not computed for a disc set"}


def analyze(points, toroidal: bool = False, domain: str = "square") -> dict:
    """All measures that apply to the point set's dimension, as JSON-ready numbers; with the frontier measures
    (measures.frontier.frontier_measures: effective_nyquist, oscillation, t_value, t_value_pairs, diaphony).

    domain "disc": a set in the disc of radius 1/2 centred at (1/2, 1/2) (dimensions 0 and 1): what each measure is
    of is said under "measured_on" (DISC_MEASURED_ON); the pair correlation and coverage radius are omitted."""
    from ..samplers.domain import check_domain, disc_hexagonal_distance, inside_disc, inverse_concentric

    if check_domain(domain) == "disc":
        x = _check_points(points)
        if x.shape[1] < 2:
            raise ValueError(f"points: a disc set is at least 2-D, got {x.shape[1]}-D")
        if toroidal:
            raise ValueError("toroidal: the disc has no wrap-around; leave it off with domain disc")
        outside = ~inside_disc(x, 1e-12)
        if outside.any():
            row = int(np.argmax(outside))
            raise ValueError(f"points: domain disc needs dimensions 0, 1 in the disc of radius 0.5 centred at "
                             f"(0.5, 0.5); row {row} (counting from 0) is {x[row, :2].tolist()}")
        out = analyze(inverse_concentric(x))
        for key in DISC_OMITTED:
            out.pop(key, None)
        out["min_distance"] = min_distance(x, False)
        if x.shape[1] == 2:
            out["rho"] = out["min_distance"] / disc_hexagonal_distance(len(x))
        omitted = {k: v for k, v in out.get("omitted", {}).items() if k not in DISC_OMITTED}
        out["omitted"] = (DISC_OMITTED if x.shape[1] == 2 else {}) | omitted
        return {"domain": "disc", "measured_on": DISC_MEASURED_ON, **out}
    return _analyze_square(points, toroidal)


def _analyze_square(points, toroidal: bool) -> dict:
    from .frontier import frontier_measures

    x = _check_points(points)
    out = {"n": len(x), "dim": x.shape[1], "l2_star_discrepancy": l2_star_discrepancy(x), **l2_discrepancies(x),
           "min_distance": min_distance(x, toroidal)}
    frontier = frontier_measures(x)
    omitted = frontier.pop("omitted", {})
    out.update(frontier)
    if x.shape[1] != 2:  # said, not silently left out
        out["omitted"] = {k: f"needs 2-D points; this set is {x.shape[1]}-D" for k in TWO_D_MEASURES} | omitted
        return out
    if omitted:
        out["omitted"] = omitted
    out["pair_correlation"] = pair_correlation(x)
    out["rho"] = normalized_radius(x, toroidal)
    out["coverage_radius"] = coverage_radius(x, toroidal)
    if len(x) <= MAX_STAR_POINTS:
        out["star_discrepancy"] = star_discrepancy_2d(x)
    else:
        out["omitted"] = {"star_discrepancy": f"exact only up to {MAX_STAR_POINTS} points; this set has {len(x)}",
                          **out.get("omitted", {})}
    spec = periodogram(x, 16)
    out["periodogram_radial_mean"] = spec["radial_mean"]
    out["periodogram_anisotropy_db"] = spec["anisotropy_db"]
    return out


TWO_D_MEASURES = ("pair_correlation", "rho", "coverage_radius", "star_discrepancy", "periodogram_radial_mean",
                  "periodogram_anisotropy_db", "effective_nyquist", "oscillation")  # what analyze() gives for 2-D
# sets only


LOW_FREQUENCY = 0.25  # cycles per pixel: the "low" band of an error image is |f| <= half of Nyquist


def error_spectrum(error, low: float = LOW_FREQUENCY) -> dict:
    """Error as a picture: the radially averaged power spectrum of an error image (image minus reference;
    (H, W) or (H, W, C), channels averaged) and its low-frequency fraction.

    power(f) = |DFT(e - mean e)|^2 / (H W) on the image's own frequency grid (cycles per pixel), so white
    error of variance s^2 is flat at s^2. low_fraction is the share of the non-DC energy with |f| <= low;
    white_low_fraction is the same share for a flat spectrum (the share of frequency bins), so
    blueness = low_fraction / white_low_fraction is about 1 for white error and below 1 for blue error.
    radial_power averages rings of width 1 / min(H, W) up to Nyquist (0.5).
    """
    e = np.asarray(error, dtype=np.float64)
    if e.ndim == 3:
        e = e.mean(axis=2)
    if e.ndim != 2 or min(e.shape) < 2:
        raise ValueError(f"error: expected an (H, W) or (H, W, C) image with H, W >= 2, got shape {np.shape(error)}")
    if not np.isfinite(e).all():
        raise ValueError("error: the error image holds NaN or infinite values")
    if isinstance(low, bool) or not isinstance(low, (int, float)) or not 0 < low < 0.5 * math.sqrt(2):
        raise ValueError(f"low: a frequency in (0, {0.5 * math.sqrt(2):.4f}) cycles per pixel, got {low!r}")
    h, w = e.shape
    power = np.abs(np.fft.fft2(e - e.mean())) ** 2 / (h * w)
    f = np.hypot(np.fft.fftfreq(h)[:, None], np.fft.fftfreq(w)[None, :])
    ac = f > 0
    low_bins = ac & (f <= low + 1e-12)
    total = float(power[ac].sum())
    white = float(low_bins.sum()) / float(ac.sum())
    low_fraction = float(power[low_bins].sum() / total) if total > 0 else white
    rings = max(1, min(h, w) // 2)
    ring = np.floor(f * 2 * rings).astype(np.int64)  # ring r holds r / (2 rings) <= |f| < (r + 1) / (2 rings)
    keep = ac & (ring < rings)
    sums = np.bincount(ring[keep], weights=power[keep], minlength=rings)
    counts = np.bincount(ring[keep], minlength=rings)
    radial = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    return {"frequencies": ((np.arange(rings) + 0.5) / (2 * rings)).tolist(), "radial_power": radial.tolist(),
            "low": float(low), "low_fraction": low_fraction, "white_low_fraction": white,
            "blueness": low_fraction / white}
