"""The one registry of sampling methods: UI, CLI, tests and the study all read METHODS.

generate(method, n, dim=2, seed=0, domain="square", **params) validates everything at the door (ValueError
naming the parameter and its allowed range) and returns float64 (n, dim) in [0, 1), clamped
so that a float32 cast never gives 1.0. domain="disc" puts dimensions 0 and 1 in the disc of radius 1/2 centred
at (1/2, 1/2): natively for a method with a disc generator (Poisson disk, best candidate: distances in the disc),
through Shirley & Chiu's concentric map for every other (domain.py; strata survive).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..common.unit_interval import clamp_unit
from . import best_candidate as _bc
from . import cmj as _cmj
from . import domain as _domain
from . import faure as _faure
from . import fpo as _fpo
from . import lattice as _lat
from . import lloyd as _lloyd
from . import orthogonal_array as _oa
from . import owen as _owen
from . import patterns as _p
from . import pmj as _pmj
from . import poisson as _pd
from . import randomize as _rand

MAX_POINTS = 50_000_000


@dataclass(frozen=True)
class Param:
    name: str
    kind: type  # int, float, bool or str (one of choices)
    default: Any
    minimum: float | None = None
    maximum: float | None = None
    description: str = ""
    optional: bool = False  # default None means "derived" (e.g. poisson radius from n)
    choices: tuple[str, ...] = ()  # the allowed values of a str parameter

    def range_text(self) -> str:
        if self.kind is np.ndarray:
            return "a 2-D array of positive weights"
        if self.kind is bool:
            return "true or false"
        if self.kind is str:
            return "one of " + ", ".join(self.choices)
        lo = "-inf" if self.minimum is None else f"{self.minimum:g}"
        hi = "inf" if self.maximum is None else f"{self.maximum:g}"
        return f"[{lo}, {hi}]"

    def check(self, method: str, value):
        if value is None and self.optional:
            return None
        if self.kind is np.ndarray:
            arr = np.asarray(value, dtype=np.float64)
            if arr.ndim != 2 or arr.size == 0 or not np.isfinite(arr).all() or (arr <= 0).any():
                raise ValueError(f"{self.name}: {method} expects a 2-D array of positive finite weights, "
                                 f"got shape {arr.shape}")
            return arr
        if self.kind is bool:
            if not isinstance(value, (bool, np.bool_)):
                raise ValueError(f"{self.name}: {method} expects true or false, got {value!r}")
            return bool(value)
        if self.kind is str:
            if value not in self.choices:
                raise ValueError(f"{self.name}: {method} allows {self.range_text()}, got {value!r}")
            return str(value)
        if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise ValueError(f"{self.name}: {method} expects a number in {self.range_text()}, got {value!r}")
        if self.kind is int and float(value) != int(value):
            raise ValueError(f"{self.name}: {method} expects an integer in {self.range_text()}, got {value!r}")
        value = self.kind(value)
        if not math.isfinite(value) or (self.minimum is not None and value < self.minimum) or (
                self.maximum is not None and value > self.maximum):
            raise ValueError(f"{self.name}: {method} allows {self.range_text()}, got {value!r}")
        return value


@dataclass(frozen=True)
class Method:
    name: str
    label: str
    description: str
    func: Callable
    params: tuple[Param, ...] = ()
    deterministic: bool = False
    progressive: bool = False  # every prefix is itself a valid pattern of the method
    min_dim: int = 1
    max_dim: int = 10
    n_rule: str = "any"  # "any", "power" (n = K^dim), "max_fill" (n may be omitted), "listed" (n_values)
    family: str = "stochastic"
    many: Callable | None = None  # (n, dim, rng, count, **params) -> (count, n, dim), if vectorized
    cached: Callable | None = None  # (n, dim, seed, **params) -> points or None: a disk cache, same bits
    # (indices uint64 array, dim, seed32) -> (..., dim) points of one screen-wide sequence at any index:
    # what the zsobol decorrelation mode needs of its method (None: the method cannot be used there).
    at_index: Callable | None = None
    # The decorrelation mode comparisons and the study always render this method with, whatever mode they
    # are given (regular: the lecture's pixel-centre grid, the same pattern in every pixel); None: the one asked.
    default_mode: str | None = None
    # Independent uniform samples: in independent mode each (pixel, pass) is hashed, by numpy and by the
    # pattern camera alike, instead of a table per pixel (2-D, default parameters).
    hashed_in_camera: bool = False
    # Independent mode computed inside the pattern camera from one 32-bit seed per pixel (2-D): the name of
    # the camera's kernel (addon/blender/pattern_camera.py), the seeds (rng, count) -> uint32 as ``many`` draws
    # them, and (indices, dim, seeds, **params) -> points, equal to ``many``'s (count, n, dim) rows.
    camera_kernel: str | None = None
    pixel_seeds: Callable | None = None
    at_seeds: Callable | None = None
    in_default_study: bool = True  # part of the study's default method list
    max_n: int = MAX_POINTS  # largest n whose time and memory stay bounded (best candidate grows faster than n)
    stream: int = 1  # the version of its points: raised when the same seed and parameters give other bits,
    # so results, study points and checkpoints made with other bits are never reused
    # n_rule "listed": (dim, **params) -> (rule text, the allowed n in ascending order), e.g. Fibonacci numbers
    n_values: Callable | None = None
    look_for: str = ""  # what to look for in its points and periodogram (the classroom's caption teaches it)
    # (n, dim, rng, **params) -> points in the disc of radius 1/2 centred at (1/2, 1/2), run natively there
    # (distances in the disc); None: domain="disc" maps the square pattern through the concentric map.
    disc: Callable | None = None

    def caption(self) -> str:
        """What the method does and what to look for: the point-set figure's caption."""
        return f"{self.label}: {self.description}. Look for: {self.look_for}"

    def to_json(self) -> dict:
        return {
            "name": self.name, "label": self.label, "description": self.description, "look_for": self.look_for,
            "deterministic": self.deterministic, "progressive": self.progressive,
            "min_dim": self.min_dim, "max_dim": self.max_dim, "n_rule": self.n_rule, "family": self.family,
            "default_mode": self.default_mode, "hashed_in_camera": self.hashed_in_camera,
            "camera_kernel": self.camera_kernel,
            "in_default_study": self.in_default_study,
            "domains": list(_domain.DOMAINS) if self.max_dim >= 2 else ["square"],
            "disc": "native" if self.disc is not None else "concentric map",
            "params": [{"name": p.name, "type": "array" if p.kind is np.ndarray else p.kind.__name__,
                        "default": p.default,
                        "min": p.minimum, "max": p.maximum, "description": p.description,
                        **({"choices": list(p.choices)} if p.choices else {})}
                       for p in self.params],
        }


_SCRAMBLE = Param("scramble", bool, False, description="random digit permutations per digit position")


def _randomize(default: str, choices: tuple[str, ...] = _rand.RANDOMIZATIONS) -> Param:
    text = _rand.DESCRIPTION if len(choices) > 2 else _rand.SHIFT_DESCRIPTION
    return Param("randomize", str, default, description=text, choices=choices)


_SHIFT = _randomize("none", _rand.SHIFT_ONLY)
_JITTER = Param("jitter", bool, True, description="jitter inside the substratum (off: its centre)")

METHODS: dict[str, Method] = {m.name: m for m in [
    Method("regular", "Regular", "Uniform grid, one sample at each cell centre (K^dim points)",
           _p.regular, deterministic=True, n_rule="power", family="stratified", default_mode="shared",
           look_for=(
               "a perfect lattice. Its periodogram is isolated bright spikes at the grid's frequency and "
               "its multiples and dark elsewhere: a scene frequency near a spike aliases into a clean "
               "false pattern (moire, jaggies).")),
    Method("random", "Random", "N independent uniform samples", _p.random, progressive=True,
           many=_p.random_many, hashed_in_camera=True,
           look_for=(
               "clumps and holes. The periodogram is flat noise right down to the centre (white noise): "
               "the error is noise at every scale, and it falls only as 1/sqrt(N).")),
    Method("jitter", "Jittered", "One uniform sample in each of K^dim equal cells", _p.jitter,
           n_rule="power", family="stratified", many=_p.jitter_many,
           look_for=(
               "no clumps across cells, one point in each. The periodogram has no spikes and a darker "
               "centre: low frequencies carry less noise than random's, so aliases become fine noise.")),
    Method("semijitter", "Semi-jittered",
           "One sample per cell, moving only within a centred box of the given fraction of the cell",
           _p.semijitter, params=(Param("amplitude", float, 0.5, 0.0, 1.0,
                                        "box size as a fraction of the cell: 1 = jitter, 0 = regular"),),
           n_rule="power", family="stratified", many=_p.semijitter_many, in_default_study=False,
           look_for=(
               "the grid showing through. At small amplitude the lattice's spikes remain in the "
               "periodogram; as the amplitude grows towards 1 they fade into jitter's noise.")),
    Method("nrooks", "N-rooks", "One sample in every row and column (Latin hypercube)", _p.nrooks,
           family="stratified", many=_p.nrooks_many,
           look_for=(
               "each row and each column holds exactly one point, yet points may still line up along "
               "diagonals. The periodogram is dark along the two axes only.")),
    Method("hammersley", "Hammersley", "(i/N, g_2(i), g_3(i), ...): fixed N, excellent discrepancy",
           _p.hammersley, params=(_SCRAMBLE,), deterministic=True, family="low-discrepancy",
           look_for=(
               "an even spread with x = i/N in rows; the periodogram has a dark centre and a regular, "
               "lattice-like structure of peaks (the unscrambled set can alias like a grid).")),
    Method("halton", "Halton", "(g_2(i), g_3(i), g_5(i), ...) radical inverses in the first primes",
           _rand.halton, params=(_SCRAMBLE, _randomize("none")), deterministic=True, progressive=True,
           family="low-discrepancy",
           look_for=(
               "an even spread that any prefix keeps (add points one at a time). The periodogram is dark "
               "near the centre and along the axes, with a few isolated peaks from the prime bases 2 and 3.")),
    Method("lp", "Larcher-Pillichshammer", "(i/N, LP(i)): base-2 radical inverse with XOR of digits",
           _p.lp, deterministic=True, min_dim=2, max_dim=2, family="low-discrepancy", in_default_study=False,
           look_for=(
               "an almost regular but never aligned arrangement: a (0,m,2)-net, one point in every "
               "elementary box; the periodogram is dark near the centre with a few strong peaks.")),
    Method("poisson", "Poisson disk",
           "Dart throwing with a minimum distance in a random order (1-3-D: maximal fill); with n given, "
           "the first n darts kept at the derived radius",
           _pd.poisson_disk,
           params=(Param("radius", float, None, 1e-6, math.sqrt(10.0), "minimum distance (default from n)",
                         optional=True),
                   Param("toroidal", bool, True, description="distances wrap around the unit square")),
           n_rule="max_fill", family="blue-noise",
           disc=lambda n, dim, rng, radius=None, toroidal=True: _pd.poisson_disk(n, dim, rng, radius, False, True),
           look_for=(
               "no two points closer than the radius, no clumps, no lattice. The periodogram is a dark "
               "disc around the centre ringed by one bright ring at the mean spacing (blue noise): "
               "aliases become high-frequency noise.")),
    Method("best_candidate", "Best candidate (Mitchell)",
           "Sample k+1 is the farthest of k*q random candidates from its k predecessors",
           _bc.best_candidate,
           params=(Param("quality", int, 10, 1, 1000, "q: candidates per existing sample"),
                   Param("toroidal", bool, True, description="distances wrap around the unit square"),
                   Param("density", np.ndarray, None, description="weight map (rows top-down): denser where "
                         "larger, a non-uniform metric", optional=True)),
           progressive=True, family="blue-noise", cached=_bc.cached_or_none, max_n=1 << 20, stream=_bc.STREAM,
           disc=_bc.best_candidate_disc,
           look_for=(
               "the Poisson-disk look (a dark centre and one bright ring in the periodogram: blue "
               "noise), built one point at a time, so every prefix is itself well spread.")),
    Method("lloyd", "Lloyd relaxation (CVT)",
           "Uniform random points moved, all at once and again and again, to the centroids of their Voronoi cells on "
           "the torus (Lloyd 1982): a centroidal Voronoi tessellation, converged by default",
           _lloyd.lloyd,
           params=(Param("iterations", int, None, 1, 10_000, "Lloyd steps (default: until no point moves more than "
                         f"{_lloyd.CONVERGED:g} d_hex, at most {_lloyd.MAX_ITERATIONS})", optional=True),),
           min_dim=2, max_dim=2, family="blue-noise", max_n=1 << 14, in_default_study=False,
           look_for=(
               "cells of almost equal size and shape, each point at its cell's centre: very even spacing (rho about "
               "0.8) with patches of hexagonal order. The periodogram has a dark centre and a sharp bright ring, "
               "sharper than Poisson disk's: the regularity that can show as faint aliasing.")),
    Method("fpo", "Farthest-point optimization",
           "Schloemer, Heck & Deussen 2011: each point in turn moves to the centre of the largest empty circle near "
           "it, on the torus, until the minimum distance stops growing (rho about 0.93)",
           _fpo.fpo,
           params=(Param("iterations", int, None, 1, 10_000, "sweeps over all points (default: until the minimum "
                         f"distance grows by less than {_fpo.CONVERGED:g} in {_fpo.WINDOW} sweeps)", optional=True),),
           min_dim=2, max_dim=2, family="blue-noise", max_n=1 << 14, in_default_study=False,
           look_for=(
               "the largest minimum distance of any method here (rho about 0.93, dart throwing about 0.75) without "
               "a lattice: the periodogram has a wide dark centre and a strong ring, and psa's effective Nyquist is "
               "high.")),
    Method("sobol", "Sobol (scrambled)", "scipy's scrambled Sobol' (LMS + digital shift), Cycles' baseline",
           _rand.sobol, params=(_randomize("lms"),), progressive=True, max_dim=10, family="low-discrepancy",
           look_for=(
               "a scrambled (0,m,2)-net: for N = 2^m every elementary box holds one point. The "
               "periodogram is dark near the centre and along the axes (grid-aligned structure).")),
    Method("sobol_owen", "Sobol (Owen, Burley)",
           "Sobol' with Burley 2020's hash-based nested uniform (Owen) scrambling per dimension and a "
           "scrambled (shuffled) index; every 2^m prefix stays a (0,m,2)-net in dims 1-2",
           _owen.sobol_owen, params=(Param("shuffle", bool, True, description="scramble the index too "
                                           "(Burley's shuffling: a different Sobol' block per seed)"),),
           progressive=True, max_dim=_owen.MAX_DIM, family="low-discrepancy", many=_owen.sobol_owen_many,
           at_index=_owen.sobol_owen_at, camera_kernel="owen_sobol", pixel_seeds=_owen.seeds_from,
           at_seeds=_owen.sobol_owen_at_seeds,
           default_mode="independent",  # per-pixel seeds (Burley): a shift on top would break the nets
           look_for=(
               "every 2^m prefix a (0,m,2)-net (one point per elementary box) with no structure left "
               "over: the periodogram is dark near the centre and otherwise even noise.")),
    Method("pmj02", "Progressive multi-jittered (0,2)",
           "Christensen, Kensler, Kilpatrick 2018, generated as Helmer et al. 2021 do (an Owen-scrambled "
           "digital (0,2)-sequence drawn digit by digit): every prefix of 2^m points is a (0,m,2)-net and "
           "stratified in 1-D (2-D sequence)",
           _pmj.pmj02, progressive=True, max_dim=2, family="low-discrepancy", many=_pmj.pmj02_many,
           stream=2,  # stream 1: the 2018 construction's search, one point at a time (other bits)
           look_for=(
               "stratification everywhere at once: 1-D projections, 2-D strata and elementary boxes, for "
               "every prefix. The periodogram is dark near the centre and along the axes.")),
    Method("pmj02bn", "Progressive MJ (0,2), blue noise",
           "pmj02 whose every new point is the best of 10 candidates inside its valid region (farthest "
           "from the points so far): the same nets, better spacing (Christensen et al. 2018)",
           _pmj.pmj02bn, progressive=True, max_dim=2, family="blue-noise", max_n=1 << 20,
           in_default_study=False,
           look_for=(
               "pmj02's strata and elementary boxes (its periodogram is as dark near the centre and along "
               "the axes as pmj02's) with fewer close pairs of points: compare the two point sets.")),
    Method("fibonacci", "Fibonacci lattice", "Rank-1 lattice {i (1, F_(k-1)) / F_k} for n = F_k a Fibonacci number",
           _lat.fibonacci, params=(_SHIFT,), deterministic=True, min_dim=2, max_dim=2, n_rule="listed",
           n_values=_lat.fibonacci_n_values, family="lattice", many=_lat.shifted_many(_lat.fibonacci),
           in_default_study=False,
           look_for=(
               "a tilted lattice in which every point has the same neighbours: the best-spread rank-1 lattice in "
               "2-D. Its periodogram is isolated spikes on the dual lattice around a dark centre; a shift moves the "
               "points, not the spikes.")),
    Method("korobov", "Korobov lattice", "Rank-1 lattice {i (1, a, a^2, ...) / n}; a searched by the P_2 criterion",
           _lat.korobov, params=(Param("a", int, None, 1, MAX_POINTS - 1, "generator a < n (default: searched)",
                                       optional=True), _SHIFT),
           deterministic=True, family="lattice", many=_lat.shifted_many(_lat.korobov), in_default_study=False,
           look_for=(
               "rows of equally spaced points on a sheared lattice {i (1, a) / n}; with the searched a it is as even "
               "as the Fibonacci lattice at any n. Its periodogram is dual-lattice spikes around a dark centre.")),
    Method("lattice", "Lattice sequence (Cools-Kuo-Nuyens)",
           "Extensible rank-1 lattice {phi_2(i) z} in radical-inverse order: every 2^m prefix is a lattice",
           _lat.lattice_sequence, params=(_SHIFT,), deterministic=True, progressive=True, family="lattice",
           many=_lat.shifted_many(_lat.lattice_sequence), max_n=1 << _lat.CKN_BITS, in_default_study=False,
           look_for=(
               "every power-of-two prefix filling the square as a lattice, and the points between powers filling in "
               "lattice rows (add them one at a time). The periodogram is dual-lattice spikes around a dark centre.")),
    Method("kronecker", "Kronecker R_d (Roberts)", "{i alpha}, alpha_j = phi_d^-j with phi_d^(d+1) = phi_d + 1",
           _lat.kronecker, params=(_SHIFT,), deterministic=True, progressive=True, family="lattice",
           many=_lat.shifted_many(_lat.kronecker), in_default_study=False,
           look_for=(
               "points added at a constant irrational step {i alpha}: evenly spread at every n yet never periodic. "
               "The periodogram is dark near the centre with scattered sharp peaks (where k . alpha is near an "
               "integer).")),
    Method("cmj", "Correlated multi-jittered (Kensler)",
           "Kensler 2013: jittered on an m x n grid and N-rooks, with correlated (shared) shuffles",
           _cmj.cmj, min_dim=2, max_dim=2, family="stratified", many=_cmj.cmj_many, in_default_study=False,
           look_for=(
               "one point in every cell of the m x n grid and in every 1/N row and column, placed by shuffles shared "
               "between rows: like jitter but more even. The periodogram is dark near the centre and along both "
               "axes.")),
    Method("oa_bose", "Orthogonal array (Bose, strength 2)",
           "Jarosz et al. 2019: every 2-D projection stratified on the q x q grid, 1-D N-rooks; n = q^2 for a prime or "
           "a prime power q (arithmetic in GF(q)), up to q + 1 dimensions",
           _oa.bose, params=(_JITTER,), n_rule="listed", n_values=_oa.bose_n_values, family="stratified",
           in_default_study=False,
           look_for=(
               "one point in every q x q cell of every pair of dimensions (project a 3-D set onto other dimensions) "
               "and in every 1/N row and column: CMJ's strata in each 2-D view; a dark periodogram centre and axes.")),
    Method("oa_bush", "Orthogonal array (Bush, strength t)",
           "Jarosz et al. 2019: every t-D projection stratified on the q^t grid, 1-D N-rooks; n = q^t for a prime or "
           "a prime power q (GF(q)), up to q dimensions",
           _oa.bush, params=(Param("strength", int, 2, 2, 8, "t: every t-dimensional projection is stratified"),
                             _JITTER),
           n_rule="listed", n_values=_oa.bush_n_values, family="stratified", in_default_study=False,
           look_for=(
               "strata in every t-dimensional projection on the q^t grid and one point per 1/N row in 1-D: with t = "
               "2 like Bose; with a larger t each 2-D view has several points per cell, so it looks closer to "
               "N-rooks.")),
    Method("faure", "Faure", "(0, s)-sequence in base b = the smallest prime >= dim (Pascal-matrix generators)",
           _faure.faure, params=(_randomize("none"),), deterministic=True, progressive=True,
           family="low-discrepancy", in_default_study=False,
           look_for=(
               "a digital (0,s)-sequence in base b (base 2 in 2-D, a (0,m,2)-net like Sobol'): raw, it shows regular "
               "diagonal structure; with randomize = owen the periodogram is dark near the centre with little "
               "structure.")),
]}


def stream_of(name: str) -> int | None:
    """The stream version of a registered method (None for what the registry does not make)."""
    m = METHODS.get(name)
    return m.stream if m is not None else None


def method(name: str) -> Method:
    if name not in METHODS:
        raise ValueError(f"method: unknown {name!r}; allowed: {', '.join(METHODS)}")
    return METHODS[name]


def allowed_n_text(dim: int, near: int, name: str = "n") -> str:
    k = max(1, round(near ** (1.0 / dim)))
    examples = sorted({max(1, c) ** dim for c in (k - 1, k, k + 1)})
    return f"{name} = K^{dim} (e.g. {', '.join(map(str, examples))})"


def _listed(m: Method, dim: int, params: dict | None) -> tuple[str, list[int]]:
    values = {p.name: p.default for p in m.params} | dict(params or {})
    assert m.n_values is not None
    text, allowed = m.n_values(dim, **values)
    return text, [v for v in allowed if v <= m.max_n]


def check_n(m: Method, n, dim: int, params: dict | None = None, name: str = "n") -> int | None:
    """n as the method allows it in dim dimensions (params: the method's checked parameters, defaults if None);
    errors name the count as `name` (a render's count is its spp)."""
    if n is None:
        if m.n_rule == "max_fill":
            return None
        raise ValueError(f"{name}: {m.name} needs a sample count, an integer in [1, {MAX_POINTS}]")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_POINTS:
        raise ValueError(f"{name}: must be an integer in [1, {MAX_POINTS}], got {n!r}")
    n = int(n)
    if n > m.max_n:
        raise ValueError(f"{name}: {m.name} allows {name} in [1, {m.max_n}] (its time and memory grow faster than "
                         f"{name}), got {n}")
    if m.n_rule == "power" and _p.grid_side(n, dim) is None:
        raise ValueError(f"{name}: {m.name} in {dim}-D needs {allowed_n_text(dim, n, name)}, got {n}")
    if m.n_values is not None:
        text, allowed = _listed(m, dim, params)
        text = re.sub(r"\bn\b", name, text)  # the rule in the count's own name (spp in a render)
        if n not in allowed:
            near = sorted({max((v for v in allowed if v < n), default=allowed[0]),
                           min((v for v in allowed if v > n), default=allowed[-1])})
            raise ValueError(f"{name}: {m.name} in {dim}-D needs {text} (nearest: {', '.join(map(str, near))}), "
                             f"got {n}")
    return n


def nearest_n(name: str, n: int, dim: int = 2, **params) -> int:
    """The allowed sample count of a method nearest to n (the smaller on a tie), for callers with a preferred n."""
    m = method(name)
    if m.n_values is not None:
        allowed = _listed(m, dim, check_params(m, params))[1]
    elif m.n_rule == "power":
        k = max(1, round(n ** (1.0 / dim)))
        allowed = [c**dim for c in (k - 1, k, k + 1) if c >= 1]
    else:
        return n
    return min(allowed, key=lambda v: (abs(v - n), v))


def check_params(m: Method, params: dict) -> dict:
    known = {p.name: p for p in m.params}
    unknown = set(params) - set(known)
    if unknown:
        allowed = ", ".join(known) or "none"
        raise ValueError(f"{sorted(unknown)[0]}: not a parameter of {m.name} (allowed: {allowed})")
    return {p.name: p.check(m.name, params.get(p.name, p.default)) for p in m.params}


def check_dim(m: Method, dim) -> int:
    if isinstance(dim, bool) or not isinstance(dim, (int, np.integer)) or not m.min_dim <= dim <= m.max_dim:
        raise ValueError(f"dim: {m.name} allows an integer in [{m.min_dim}, {m.max_dim}], got {dim!r}")
    return int(dim)


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**63:
        raise ValueError(f"seed: must be an integer in [0, 2^63), got {seed!r}")
    return int(seed)


def _many_rng(seed: int) -> np.random.Generator:
    """The generator of generate_many's count patterns (and of a camera kernel's per-pattern seeds)."""
    return np.random.default_rng([check_seed(seed), 2])


def camera_seeds(name: str, count: int, seed: int) -> np.ndarray:
    """The count 32-bit seeds a camera-kernel method's generate_many(name, n, count, seed=seed) gives its
    patterns (Method.pixel_seeds on generate_many's generator): the pattern camera computes them from these."""
    m = method(name)
    if m.pixel_seeds is None:
        raise ValueError(f"method: {name} has no camera kernel (pixel_seeds)")
    return np.asarray(m.pixel_seeds(_many_rng(seed), count), dtype=np.uint32)


def generate_many(name: str, n: int | None, count: int, *, dim: int = 2, seed: int = 0, domain: str = "square",
                  **params) -> np.ndarray:
    """count independent patterns, (count, n, dim): vectorized where the method allows, else one
    generate() per pattern with seeds drawn from seed. Same seed, same bits, either way. domain as generate()."""
    m = method(name)
    dim = check_dim(m, dim)
    values = check_params(m, params)
    n = check_n(m, n, dim, values)
    domain = _check_domain(m, dim, domain, params)
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or not 1 <= count <= MAX_POINTS // (n or 1):
        raise ValueError(f"count: must be an integer in [1, {MAX_POINTS // (n or 1)}] (count x n <= {MAX_POINTS}), "
                         f"got {count!r}")
    rng = _many_rng(seed)
    if m.many is not None and (domain == "square" or m.disc is None):
        many = clamp_unit(np.ascontiguousarray(m.many(n, dim, rng, count, **values), dtype=np.float64))
        if domain == "disc":
            many = clamp_unit(_domain.concentric(many.reshape(-1, dim)).reshape(many.shape))
        return many
    seeds = rng.integers(0, 2**62, size=count)
    return np.stack([generate(name, n, dim=dim, seed=int(s), domain=domain, **params) for s in seeds])


def _check_domain(m: Method, dim: int, domain, params: dict) -> str:
    """The domain as generate() allows it for this method and dimension."""
    domain = _domain.check_domain(domain)
    if domain == "square":
        return domain
    if dim < 2:
        raise ValueError(f"domain: disc needs dim >= 2 (it maps dimensions 0 and 1), got dim = {dim}")
    if m.disc is not None:
        if dim != 2:
            raise ValueError(f"domain: {m.name} runs natively in the disc in 2-D only, got dim = {dim}")
        if params.get("toroidal") is True:
            raise ValueError(f"toroidal: the disc has no wrap-around; leave toroidal out (or false) with {m.name} "
                             "in domain disc")
        if params.get("density") is not None:
            raise ValueError(f"density: {m.name} in domain disc takes no density map")
    return domain


def generate(name: str, n: int | None, *, dim: int = 2, seed: int = 0, domain: str = "square",
             **params) -> np.ndarray:
    """Points of a registered method: float64 (n, dim), every value in [0, 1), float32-safe. domain "disc": dimensions
    0 and 1 in the disc of radius 1/2 centred at (1/2, 1/2) (module docstring)."""
    m = method(name)
    dim = check_dim(m, dim)
    values = check_params(m, params)
    n = check_n(m, n, dim, values)
    seed = check_seed(seed)
    if _check_domain(m, dim, domain, params) == "disc":
        if m.disc is None:
            return clamp_unit(_domain.concentric(generate(name, n, dim=dim, seed=seed, **params)))
        native = {k: v for k, v in values.items() if k not in ("toroidal", "density")}
        try:
            return clamp_unit(np.asarray(m.disc(n, dim, np.random.default_rng(seed), **native), dtype=np.float64))
        except MemoryError:
            raise ValueError(f"n: {name} with n = {n} in the disc needs more memory than is free; lower n") from None
    try:
        points = m.cached(n, dim, seed, **values) if m.cached is not None else None
    except (OSError, ValueError, EOFError):  # an unreadable or unwritable cache costs a recomputation
        points = None
    except MemoryError:
        points = None  # computed below, where a MemoryError becomes a ValueError
    if points is not None and np.shape(points) != (n, dim):
        points = None
    try:
        if points is None:  # computed here for this call: clamped in place, not copied
            return clamp_unit(np.asarray(m.func(n, dim, np.random.default_rng(seed), **values), dtype=np.float64))
        return clamp_unit(np.array(points, dtype=np.float64))  # a cached table may be shared: clamp a copy
    except MemoryError:
        gib = (n or 0) * dim * 8 / 2**30
        raise ValueError(f"n: {name} with n = {n} in {dim}-D needs more memory than is free ({gib:.2f} "
                         "GiB for the points alone plus working memory); lower n") from None
