"""Maps of the critical deviation angle over vibration (or other) parameters (Sec. 4).

Every grid point needs a search (:mod:`mvds.search`); here all points of a grid are searched
*together*: each bisection round is one compiled, parallel call over all points still
bracketing (numba ``prange``), so a 37 x 17 torsional map is a few dozen calls, not
thousands of Python-level simulations.

Results are ``xarray.Dataset`` objects: dims named after the swept parameters, coordinates
with units, attrs with every parameter, the solver settings and the mvds version.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from . import analytic
from .drive import Drive
from .engine.kernel import run_rows
from .engine.layout import OutcomeKind, result_column
from .errors import RunError
from .parameters import (
    AxialVibration,
    Design,
    Operation,
    ParameterError,
    SolverSettings,
    TorsionalVibration,
    check_search_option,
)
from .presets import PAPER_HIGH_SPEED, SPEED_120_RPM
from .search import (
    DEFAULT_TOLERANCE,
    initial_bracket,
    resolve_horizon,
    widen,
)
from .simulation import DeviationRows, check_budget, point_drive

__all__ = [
    "PAPER_AXIAL_GRID",
    "PAPER_AXIAL_LEVELS",
    "PAPER_TORSIONAL_GRID",
    "MapRun",
    "PaperMap",
    "axial_map",
    "axial_run",
    "complete_map",
    "coupled_difference",
    "map_summary",
    "paper_grid",
    "paper_maps",
    "search_many",
    "speed_overlay",
    "speed_run",
    "study_run",
    "torsional_map",
    "torsional_run",
]

#: Steps of the paper's grids (full, --quick): Fig. 11 A (deg/s) and B (rad/s), Fig. 13 E (mm)
#: and F (rad/s), Fig. 4 by simulation (number of speeds).
_GRID_STEPS = {"torsional": ((20.0, 1.0), (80.0, 4.0)), "axial": ((1.0, 10.0), (2.5, 30.0)),
               "speed": (50, 12)}


def paper_grid(kind: str, quick: bool = False) -> dict:
    """The paper's map grids, SI.

    ``torsional`` (Fig. 11): A 0-720 deg/s (rad/s) x B 2-18 rad/s, 37 x 17 points;
    ``axial`` (Fig. 13): E 0-10 mm (m) x F 10-100 rad/s, 11 x 10; ``speed`` (Fig. 4 by
    simulation): 50 shell speeds 0.25-12.56 rad/s. ``quick``: coarse grids over the same ranges.

    Parameters
    ----------
    kind : {"torsional", "axial", "speed"}
        Which grid.
    quick : bool
        Coarse grid (fewer points, same ranges).

    Returns
    -------
    dict of ndarray
        ``amplitude`` and ``frequency`` (torsional, axial) or ``speed``.
    """
    if kind not in _GRID_STEPS:
        raise ParameterError(f"grid kind {kind!r} is not allowed: use one of "
                             f"{sorted(_GRID_STEPS)}")
    step = _GRID_STEPS[kind][1 if quick else 0]
    if kind == "torsional":
        return {"amplitude": np.arange(0.0, math.radians(720.0) + 1e-9, math.radians(step[0])),
                "frequency": np.arange(2.0, 18.0 + 1e-9, step[1])}
    if kind == "axial":
        return {"amplitude": np.arange(0.0, 10.0 + 1e-9, step[0]) * 1e-3,
                "frequency": np.arange(10.0, 100.0 + 1e-9, step[1])}
    return {"speed": np.linspace(0.25, PAPER_HIGH_SPEED, step)}


#: Fig. 11: A 0-720 deg/s, B 2-18 rad/s (the paper's ranges; 37 x 17 points).
PAPER_TORSIONAL_GRID = paper_grid("torsional")
#: Fig. 13: E 0-10 mm, F 10-100 rad/s.
PAPER_AXIAL_GRID = paper_grid("axial")


def _points_horizon(points, horizon):
    """(duration s, auto) of the runs of a search over ``points``: as
    :func:`mvds.search.resolve_horizon`, and by default under speed profiles the longest
    profile plus :data:`mvds.search.DEFAULT_HORIZON` (the settling time after it)."""
    drives = [point_drive(pt, 0.0) for pt in points]
    vibrating = any(d.vibrating for d in drives)
    profiles = [d.profile.duration for d in drives if d.profile is not None]
    return resolve_horizon(horizon, vibrating, max(profiles) if profiles else None)


def _point_rows(design, speed, points, friction, contact, solver):
    """Speeds, designs and the :class:`mvds.simulation.DeviationRows` of the points of a
    search (the deviation is set per round)."""
    drives = [point_drive(pt, speed) for pt in points]
    spd = np.array([d.speed for d in drives])
    designs = [design.replace(**pt["design"]) if pt.get("design") else design
               for pt in points]
    rows = DeviationRows([{"design": dz, "drive": dr,
                           "initial_angle": float(pt.get("initial_angle", 0.0))}
                          for pt, dr, dz in zip(points, drives, designs, strict=True)],
                         friction, contact, solver)
    return spd, designs, rows


def _end_scan(rotates, lo, hi, rows, size):
    """Widen the top of the brackets (``lo``, ``hi``, rad, updated in place) until nothing
    rotates there (at most 8 times), check the bottom (1e-6 rad where ``lo`` does not
    rotate), and scan ``size`` evenly spaced points: returns rotates, shape (n, size).

    The scan's end points reuse the runs at the final ``hi`` and ``lo`` when those were
    already simulated (identical inputs give identical runs), so only the interior points
    and the ends not yet known are run.
    """
    n = rows.size
    rot_hi = np.full(n, -1)  # -1 unknown, else 0/1 at the current hi
    for _ in range(8):  # widen the top until nothing rotates there
        r = rotates(hi, rows)
        rot_hi = np.where(r, -1, 0)
        if not r.any():
            break
        hi[:] = np.where(r, widen(lo, hi), hi)
    r_lo = rotates(lo, rows)
    lo[:] = np.where(r_lo, lo, 1e-6)
    frac = np.linspace(0.0, 1.0, size)
    grid = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
    known = np.zeros((n, size), dtype=bool)
    rot = np.zeros((n, size), dtype=bool)
    known[:, 0], rot[:, 0] = r_lo, r_lo
    known[:, -1], rot[:, -1] = rot_hi >= 0, rot_hi == 1
    todo = np.flatnonzero(~known.ravel())
    rot.ravel()[todo] = rotates(grid.ravel()[todo], np.repeat(rows, size)[todo])
    return rot


def search_many(design: Design, speed: float, points: list[dict], *, friction=None,
                contact=None, horizon: float | str | None = None,
                tolerance: float = DEFAULT_TOLERANCE, scan: int = 5) -> dict:
    """Critical deviation angle at many excitation points at once.

    ``points``: dicts with a ``drive`` (:class:`mvds.drive.Drive`) or the classic optional
    ``torsional`` / ``axial`` (TorsionalVibration /
    AxialVibration), ``speed`` (rad/s, default ``speed``), and ``design`` (Design field
    overrides, SI), ``profile`` (SpeedProfile) and ``initial_angle`` (rad). Returns arrays
    (rad): ``lower`` (rotates), ``upper`` (does not), ``critical`` (midpoint),
    ``transitions`` (1: monotonic), ``simulations``.

    Parameters
    ----------
    design : Design
        The platform.
    speed : float
        Shell speed, rad/s (default of the points).
    points : list of dict
        The excitation points (see above).
    friction : FrictionModel, optional
        Friction law and the optional bearing and mud torques (default: Coulomb).
    contact : ContactModel, optional
        Axial contact model (default: Eq. 30, compliant).
    horizon : float (s) or "auto", optional
        Duration of each run (:func:`mvds.search.resolve_horizon`).
    tolerance : float
        Width of the final bracket on the deviation, rad.
    scan : int
        Points of the coarse monotonicity scan.
    """
    n = len(points)
    if n == 0:
        raise ParameterError("search_many needs at least one point")
    tolerance = check_search_option("tolerance", tolerance)
    horizon, _auto = _points_horizon(points, horizon)
    solver = SolverSettings(duration=horizon, stop_when_decided=True)
    spd, designs, inputs = _point_rows(design, speed, points, friction, contact, solver)
    sims = np.zeros(n, dtype=int)

    def rotates(devs, rows):
        out = run_rows(*inputs.at(devs, rows))
        check_budget(out, horizon)
        np.add.at(sims, rows, 1)
        return result_column(out, "outcome") == OutcomeKind.ROTATES

    lo, hi = (np.array(b) for b in zip(*[initial_bracket(dz, float(w))
                                          for dz, w in zip(designs, spd, strict=True)],
                                        strict=True))
    all_rows = np.arange(n)
    frac = np.linspace(0.0, 1.0, int(scan))
    rot = _end_scan(rotates, lo, hi, all_rows, frac.size)
    grid = lo[:, None] + (hi - lo)[:, None] * frac[None, :]
    transitions = np.count_nonzero(rot[:, 1:] != rot[:, :-1], axis=1)
    down = rot[:, :-1] & ~rot[:, 1:]
    has = down.any(axis=1)
    k = np.where(has, frac.size - 2 - np.argmax(down[:, ::-1], axis=1), 0)
    lo = np.where(has, grid[all_rows, k], np.nan)
    hi = np.where(has, grid[all_rows, k + 1], np.nan)
    active = has & (hi - lo > tolerance)
    while active.any():
        idx = np.flatnonzero(active)
        mid = 0.5 * (lo[idx] + hi[idx])
        r = rotates(mid, idx)
        lo[idx] = np.where(r, mid, lo[idx])
        hi[idx] = np.where(r, hi[idx], mid)
        active = has & (hi - lo > tolerance)
    return {"lower": lo, "upper": hi, "critical": 0.5 * (lo + hi), "transitions": transitions,
            "simulations": sims, "horizon": horizon, "tolerance": tolerance}


def _dataset(res, dims, coords, attrs):
    import xarray as xr

    from . import __version__

    shape = tuple(len(c[1]) for c in coords)
    data = {
        "critical_deviation": (dims, res["critical"].reshape(shape),
                               {"units": "rad", "long_name": "critical deviation angle"}),
        "lower": (dims, res["lower"].reshape(shape),
                  {"units": "rad", "long_name": "largest deviation found to rotate"}),
        "upper": (dims, res["upper"].reshape(shape),
                  {"units": "rad", "long_name": "smallest deviation found not to rotate"}),
        "transitions": (dims, res["transitions"].reshape(shape),
                        {"units": "1", "long_name": "outcome changes in the coarse scan "
                                                    "(1: monotonic)"}),
        "simulations": (dims, res["simulations"].reshape(shape), {"units": "1"}),
    }
    ds = xr.Dataset(data, coords={name: (name, vals, {"units": u, "long_name": ln})
                                  for name, vals, u, ln in coords})
    ds.attrs.update({"mvds_version": __version__, "horizon_s": res["horizon"],
                     "tolerance_rad": res["tolerance"], **attrs})
    return ds


def _design_attrs(design, speed, friction, contact):
    import json

    return {"design": json.dumps(design.to_dict()), "speed_rad_s": float(speed),
            "friction": json.dumps(friction.to_dict()),
            "contact": json.dumps(contact.to_dict())}


def torsional_map(design: Design | None = None, speed: float = SPEED_120_RPM,
                  amplitudes=None, frequencies=None, phase: float = 0.0, axial=None,
                  friction=None, contact=None, horizon=None,
                  tolerance: float = DEFAULT_TOLERANCE, scan: int = 5):
    """Fig. 11 (and Fig. 15 with ``axial``): critical deviation angle over torsional
    amplitude A (rad/s) x frequency B (rad/s) at mean speed ``speed`` (rad/s), computed in
    this process (see :func:`torsional_run` for stores and executors).

    Parameters
    ----------
    design : Design, optional
        The platform (default: Table 2).
    speed : float
        Mean shell speed, rad/s (default 120 r/min).
    amplitudes : array_like, optional
        A, rad/s (default: the paper's grid).
    frequencies : array_like, optional
        B, rad/s (default: the paper's grid).
    phase : float
        C, rad.
    axial : AxialVibration, optional
        Add an axial vibration (Fig. 15).
    friction : FrictionModel, optional
        Friction law and the optional bearing and mud torques (default: Coulomb).
    contact : ContactModel, optional
        Axial contact model (default: Eq. 30, compliant).
    horizon : float (s) or "auto", optional
        Simulated duration of each run, s (default: :func:`mvds.search.default_horizon`;
        "auto": :func:`mvds.search.resolve_horizon`).
    tolerance : float
        Width of the final bracket on the deviation, rad.
    scan : int
        Points of the coarse monotonicity scan.
    """
    return torsional_run(design, speed, amplitudes, frequencies, phase, axial,
                         friction=friction, contact=contact, horizon=horizon,
                         tolerance=tolerance, scan=scan).run(workers=0)


def axial_map(design: Design | None = None, speed: float = SPEED_120_RPM, amplitudes=None,
              frequencies=None, phase: float = 0.0, friction=None, contact=None,
              horizon=None, tolerance: float = DEFAULT_TOLERANCE, scan: int = 5):
    """Fig. 13: critical deviation angle over axial amplitude E (m) x frequency F (rad/s),
    computed in this process (see :func:`axial_run`).

    Parameters
    ----------
    design : Design, optional
        The platform (default: Table 2).
    speed : float
        Mean shell speed, rad/s (default 120 r/min).
    amplitudes : array_like, optional
        E, m (default: the paper's grid).
    frequencies : array_like, optional
        F, rad/s (default: the paper's grid).
    phase : float
        G, rad.
    friction : FrictionModel, optional
        Friction law and the optional bearing and mud torques (default: Coulomb).
    contact : ContactModel, optional
        Axial contact model (default: Eq. 30, compliant).
    horizon : float (s) or "auto", optional
        Simulated duration of each run, s (default: :func:`mvds.search.default_horizon`;
        "auto": :func:`mvds.search.resolve_horizon`).
    tolerance : float
        Width of the final bracket on the deviation, rad.
    scan : int
        Points of the coarse monotonicity scan.
    """
    return axial_run(design, speed, amplitudes, frequencies, phase, friction=friction,
                     contact=contact, horizon=horizon, tolerance=tolerance,
                     scan=scan).run(workers=0)


# ------------------------------------------------------ resumable, parallel map execution


def _worker_init(parent_pid: int) -> None:
    """Pool worker start-up: exit when the parent process dies (SIGKILL included), and leave
    SIGINT to the parent (which shuts the pool down)."""
    import signal
    import sys
    import threading
    import time

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG: killed with the parent
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog acts
            pass
    if os.getppid() != parent_pid:  # the parent died before prctl took effect
        os._exit(1)

    def watchdog():  # portable fallback (runs whenever the worker releases the GIL)
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watchdog, daemon=True, name="mvds-parent-watchdog").start()


def _quiet_dask_logs():
    """Silence distributed's own error logging (its tracebacks of a lost connection) while a
    map runs on a cluster; returns the function that restores the levels."""
    import logging

    names = ["distributed", *(n for n in logging.root.manager.loggerDict
                              if n.startswith("distributed."))]
    old = {n: logging.getLogger(n).level for n in names}
    for n in names:
        logging.getLogger(n).setLevel(logging.CRITICAL + 1)

    def restore():
        for n, level in old.items():
            logging.getLogger(n).setLevel(level)

    return restore


def _is_comm_error(exc) -> bool:
    """True for the errors of a lost connection to a Dask scheduler."""
    from concurrent.futures import CancelledError

    from distributed.comm.core import CommClosedError

    return isinstance(exc, CommClosedError | OSError | TimeoutError | CancelledError)


def _vib_payload(pt, speed: float) -> dict:
    """A map point as plain data: its design overrides, its drive (:meth:`Drive.to_dict`)
    and its initial angle."""
    out = {"design": pt.get("design"), "drive": point_drive(pt, speed).to_dict()}
    if pt.get("initial_angle"):
        out["initial_angle"] = float(pt["initial_angle"])
    return out


def _task(payload: dict, start: int, stop: int) -> dict:
    """Worker: search the points [start, stop) of a map payload (plain, picklable data)."""
    import numba

    from .parameters import ContactModel, FrictionModel

    if payload.get("threads"):
        numba.set_num_threads(int(payload["threads"]))
    design = Design(**payload["design"])
    friction = FrictionModel(**payload["friction"])
    contact = ContactModel(**payload["contact"])
    pts = []
    for pt in payload["points"][start:stop]:
        q = {"drive": Drive.from_dict(pt["drive"])}
        if pt.get("design"):
            q["design"] = pt["design"]
        if pt.get("initial_angle"):
            q["initial_angle"] = pt["initial_angle"]
        pts.append(q)
    res = search_many(design, payload["speed"], pts, friction=friction, contact=contact,
                      horizon=payload["horizon"], tolerance=payload["tolerance"],
                      scan=payload["scan"])
    return {"start": start, "stop": stop,
            **{k: np.asarray(res[k]) for k in ("lower", "upper", "critical", "transitions",
                                                 "simulations")}}


_MAP_VARS = ("critical_deviation", "lower", "upper", "transitions", "simulations")


class _MemoryStore(dict):
    """The arrays of a map run without a store: the same item and ``attrs`` interface as the
    Zarr group :meth:`MapRun.run` writes to."""

    def __init__(self, n: int, chunk: int, attrs: dict):
        super().__init__()
        for name in _MAP_VARS:
            self[name] = (np.full(n, -1, dtype=np.int64)
                          if name in ("transitions", "simulations") else np.full(n, np.nan))
        self["done"] = np.zeros(math.ceil(n / chunk), dtype=bool)
        self.attrs = attrs


class MapRun:
    """A map as a list of points plus its settings: executes in chunks, optionally into a
    resumable Zarr store, on a local process pool or a Dask cluster.

    Parameters
    ----------
    kind : str
        Name of the map (torsional, axial, coupled, speed, study:...).
    dims : tuple of str
        Dimension names.
    coords : list of tuple
        (name, values, unit, long name) per dimension.
    points : list of dict
        The points, as for :func:`search_many`.
    design : Design, optional
        The platform.
    speed : float
        Mean shell speed, rad/s.
    friction : FrictionModel, optional
        Friction law and the optional bearing and mud torques (default: Coulomb).
    contact : ContactModel, optional
        Axial contact model (default: Eq. 30, compliant).
    horizon : float (s) or "auto", optional
        Simulated duration of each run, s (default: :func:`mvds.search.default_horizon`;
        "auto": :func:`mvds.search.resolve_horizon`).
    tolerance : float
        Width of the final bracket on the deviation, rad.
    scan : int
        Points of the coarse monotonicity scan.
    attrs : dict, optional
        Extra dataset attributes.
    """

    def __init__(self, kind, dims, coords, points, design=None, speed=SPEED_120_RPM,
                 friction=None, contact=None, horizon=None, tolerance=DEFAULT_TOLERANCE,
                 scan: int = 5, attrs=None):
        from .parameters import ContactModel, FrictionModel

        self.kind = kind
        self.dims = dims
        self.coords = coords
        self.points = points
        self.design = Design() if design is None else design
        self.speed = float(speed)
        self.friction = FrictionModel() if friction is None else friction
        self.contact = ContactModel() if contact is None else contact
        self.horizon, auto = _points_horizon(points, horizon)
        self.tolerance = check_search_option("tolerance", tolerance)
        if isinstance(scan, bool) or int(scan) != scan or scan < 3:
            raise ParameterError(f"scan = {scan!r} is not allowed: must be an integer >= 3")
        self.scan = int(scan)
        self.attrs = dict(attrs or {})
        if auto:  # every run until decided, capped at self.horizon
            self.attrs["horizon_rule"] = "auto"

    def payload(self, threads: int | None = None) -> dict:
        """The map as plain, picklable data for a worker.

        Parameters
        ----------
        threads : int, optional
            numba threads per worker.
        """
        return {"design": self.design.to_dict(), "friction": self.friction.to_dict(),
                "contact": self.contact.to_dict(), "speed": self.speed,
                "horizon": self.horizon, "tolerance": self.tolerance, "scan": self.scan,
                "points": [_vib_payload(p, self.speed) for p in self.points],
                "threads": threads}

    def settings(self) -> dict:
        """What determines the results, as plain data.

        Returns
        -------
        dict
            Kind, mvds version, design, friction, contact, speed (rad/s), horizon (s),
            tolerance (rad), scan, number of points and a hash of the grid. Stored in the
            Zarr attrs; a resume with other settings is refused naming the first that
            differs.
        """
        import hashlib
        import json

        from . import __version__

        pts = json.dumps([_vib_payload(p, self.speed) for p in self.points], sort_keys=True)
        return {"kind": self.kind, "mvds": __version__, "design": self.design.to_dict(),
                "friction": self.friction.to_dict(), "contact": self.contact.to_dict(),
                "speed": self.speed, "horizon": self.horizon, "tolerance": self.tolerance,
                "scan": self.scan, "points": len(self.points),
                "grid": hashlib.sha256(pts.encode()).hexdigest()}

    def fingerprint(self) -> str:
        """Hash of everything that determines the results (refuses mixing on resume)."""
        import hashlib
        import json

        return hashlib.sha256(json.dumps(self.settings(), sort_keys=True).encode()).hexdigest()

    # ---- storage
    def _refusal(self, path, stored: dict) -> str:
        """Which setting differs between a store and this run, in words."""
        mine = self.settings()
        if not stored:
            return "it records no settings (written by an older mvds)"
        for key, val in mine.items():
            old = stored.get(key)
            if isinstance(val, dict) and isinstance(old, dict):
                for k in val:
                    if old.get(k) != val[k]:
                        return f"{key}.{k} = {old.get(k)!r} there, {val[k]!r} in this run"
            elif old != val:
                if key == "grid":
                    return "the grid points differ (same number of points)"
                return f"{key} = {old!r} there, {val!r} in this run"
        return "the settings differ"

    def _open_store(self, path, chunk, resume):
        n = len(self.points)
        fp = self.fingerprint()
        if path is None:  # no store asked: plain arrays (a Zarr group in memory costs ~10 ms
            return _MemoryStore(n, chunk, {"fingerprint": fp, "kind": self.kind,  # a chunk)
                                           "points": n, "chunk": chunk,
                                           "settings": self.settings()})
        import zarr
        from zarr.codecs import Crc32cCodec, ZstdCodec

        root = None if path is None else __import__("pathlib").Path(path)
        exists = root is not None and root.exists() and (not root.is_dir()
                                                         or any(root.iterdir()))
        if exists and not resume:
            raise ParameterError(f"store {str(path)!r} exists: use --resume to continue it, "
                                 "or choose another folder")
        if exists:
            try:
                g = zarr.open_group(str(path), mode="a")
                attrs = dict(g.attrs)
                arrays = {name: g[name] for name in (*_MAP_VARS, "done")}
            except Exception as exc:  # any damage to the metadata: unreadable store
                raise RunError(f"store {str(path)!r} is damaged or not an mvds map store "
                               f"({type(exc).__name__}: {str(exc).splitlines()[0][:120]}); "
                               "remove it or choose another --out") from None
            if attrs.get("fingerprint") != fp:
                raise ParameterError(
                    f"store {str(path)!r} was written with other parameters: "
                    f"{self._refusal(path, attrs.get('settings', {}))}; refusing to resume "
                    "into it (choose another --out, or run with the same parameters)")
            bad = [k for k, a in arrays.items()
                   if a.shape != ((n,) if k != "done" else (math.ceil(n / attrs["chunk"]),))]
            if bad:
                raise RunError(f"store {str(path)!r} is damaged (array {bad[0]!r} has the wrong "
                               "shape); remove it or choose another --out")
            return g
        g = zarr.open_group(str(path), mode="w")
        # every chunk carries a CRC32C checksum (Zarr v3 codec): truncation and corruption are
        # detected on read; empty chunks are written too, so a missing chunk is damage
        codec = {"compressors": [ZstdCodec(), Crc32cCodec()],
                 "config": {"write_empty_chunks": True}}
        for name in _MAP_VARS:
            dtype = "i8" if name in ("transitions", "simulations") else "f8"
            fill = -1 if dtype == "i8" else np.nan
            g.create_array(name, shape=(n,), chunks=(chunk,), dtype=dtype, fill_value=fill,
                           **codec)
        # completion flags: one chunk each, written after the chunk's data
        g.create_array("done", shape=(math.ceil(n / chunk),), chunks=(1,), dtype="bool",
                       fill_value=False, compressors=[Crc32cCodec()])
        g.attrs.update({"fingerprint": fp, "kind": self.kind, "points": n, "chunk": chunk,
                        "settings": self.settings()})
        return g

    @staticmethod
    def _verify(g, chunk, n):
        """Chunks marked done whose data is all present, readable and complete; the others
        marked done but damaged (missing, truncated or corrupt: checksum) are returned as
        ``damaged`` and unmarked, so they are recomputed."""
        from zarr.core.sync import sync

        nchunks = math.ceil(n / chunk)
        present = {}
        for name in _MAP_VARS:
            async def keys(prefix=f"{name}/"):
                return [k async for k in g.store.list_prefix(prefix)]
            arr = g[name]
            listed = set(sync(keys()))
            present[name] = {i for i in range(nchunks)
                             if f"{name}/{arr.metadata.encode_chunk_key((i,))}" in listed}
        done, damaged = [], []
        for i in range(nchunks):
            try:
                flag = bool(g["done"][i])
            except Exception:  # a damaged flag: not known to be complete
                flag = False
            if not flag:
                continue
            ok = all(i in present[name] for name in _MAP_VARS)
            if ok:
                sl = slice(i * chunk, min(n, (i + 1) * chunk))
                try:
                    data = {name: g[name][sl] for name in _MAP_VARS}
                    ok = bool(np.all(data["simulations"] >= 1))
                except Exception:  # checksum mismatch, truncated or undecodable chunk
                    ok = False
            (done if ok else damaged).append(i)
        for i in damaged:
            g["done"][i] = False
        return done, damaged

    def run(self, store=None, resume: bool = False, workers: int | None = None,
            scheduler: str | None = None, chunk: int = 32, progress: bool = False,
            retries: int = 2, connect_timeout: float = 10.0, worker_timeout: float = 60.0):
        """Compute every unfinished chunk and return the map as an xarray.Dataset.

        Parameters
        ----------
        store : str or os.PathLike, optional
            Zarr (v3) folder. Every chunk is written with a CRC32C checksum and marked done
            only after its data; on ``resume`` chunks marked done are verified (present,
            checksum, complete) and the damaged ones recomputed
            (``attrs["damaged_chunks_recomputed"]``), never read as NaN.
        resume : bool
            Continue an existing store written with the same settings (else refused, naming
            the setting that differs).
        workers : int, optional
            0 or None (default): in this process, numba threads on all cores; N: a pool of N
            spawned processes (one thread each; they exit when this process dies).
        scheduler : str or distributed.Client, optional
            An existing Dask distributed scheduler address (or client).
        chunk : int
            Grid points per task (>= 1).
        progress : bool
            Show a tqdm progress bar.
        retries : int
            Attempts after the first for a failing chunk, then RuntimeError.
        connect_timeout, worker_timeout : float, s
            Dask: time to reach the scheduler, and to wait for its first worker (RunError
            with what to do after either).

        Returns
        -------
        xarray.Dataset
            The map (rad), coordinates with units, attrs with every setting.
        """
        import time

        if isinstance(chunk, bool) or int(chunk) != chunk or chunk < 1:
            raise ParameterError(f"chunk = {chunk!r} is not allowed: must be a positive integer")
        g = self._open_store(store, int(chunk), resume)
        chunk = int(g.attrs["chunk"])
        n = len(self.points)
        todo, damaged = self._todo(g, chunk, n, store is not None and resume)
        t0 = time.perf_counter()
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=math.ceil(n / chunk), initial=math.ceil(n / chunk) - len(todo),
                       unit="chunk", desc=f"map {self.kind}")
        failures = {}

        def write(res):
            sl = slice(res["start"], res["stop"])
            g["critical_deviation"][sl] = res["critical"]
            for name in ("lower", "upper", "transitions", "simulations"):
                g[name][sl] = res[name]
            g["done"][res["start"] // chunk] = True  # after the data: completion record
            if bar is not None:
                bar.update(1)

        bounds = {i: (i * chunk, min(n, (i + 1) * chunk)) for i in todo}
        try:
            self._execute(bounds, write, failures, workers, scheduler, retries,
                          (connect_timeout, worker_timeout))
        finally:
            if bar is not None:
                bar.close()
        if failures:
            raise RuntimeError(f"map {self.kind}: {len(failures)} chunk(s) failed after "
                               f"{retries} retries: " + "; ".join(
                                   f"points {bounds[i][0]}-{bounds[i][1] - 1}: {e}"
                                   for i, e in sorted(failures.items())))
        ds = self._to_dataset(g)
        ds.attrs["elapsed_s"] = time.perf_counter() - t0
        ds.attrs["damaged_chunks_recomputed"] = len(damaged)
        return ds

    def _todo(self, g, chunk: int, n: int, resume: bool):
        """Chunks still to compute, and those found damaged on resume (recomputed)."""
        damaged = self._verify(g, chunk, n)[1] if resume else []
        done = np.asarray(g["done"][:], dtype=bool)  # one read, not one per chunk
        return [i for i in range(math.ceil(n / chunk)) if not done[i]], damaged

    def _execute(self, bounds, write, failures, workers, scheduler, retries, timeouts):
        """Run the chunks ``bounds`` (index -> point range) on the chosen executor."""
        if workers is None:
            workers = 0
        if scheduler is not None:
            self._run_dask(scheduler, bounds, write, failures, retries, *timeouts)
        elif workers == 0 or len(bounds) <= 1:
            payload = self.payload()
            for i in bounds:
                self._attempt(lambda i=i: _task(payload, *bounds[i]), i, write, failures,
                              retries)
        else:
            self._run_pool(int(workers), bounds, write, failures, retries)

    @staticmethod
    def _attempt(fn, i, write, failures, retries):
        for k in range(retries + 1):
            try:
                write(fn())
                failures.pop(i, None)
                return
            except Exception as exc:  # reported below, never dropped
                failures[i] = f"{type(exc).__name__}: {exc}"
                if k == retries:
                    return

    def _run_pool(self, workers, bounds, write, failures, retries):
        """Local process pool (spawned workers, one numba thread each). Failed chunks are
        retried in a fresh pool (a crashed worker breaks the whole pool). Workers die with
        this process (SIGKILL included: parent-death signal and a watchdog thread); on an
        interrupt they are killed at once, not waited for."""
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        payload = self.payload(threads=1)
        ctx = mp.get_context("spawn")
        pending = list(bounds)
        for _attempt in range(retries + 1):
            if not pending:
                break
            ex = ProcessPoolExecutor(max_workers=min(workers, len(pending)), mp_context=ctx,
                                     initializer=_worker_init, initargs=(os.getpid(),))
            try:
                futs = {ex.submit(_task, payload, *bounds[i]): i for i in pending}
                pending = []
                for fut in as_completed(futs):
                    i = futs[fut]
                    try:
                        write(fut.result())
                        failures.pop(i, None)
                    except Exception as exc:
                        failures[i] = f"{type(exc).__name__}: {exc}"
                        pending.append(i)
            except BaseException:
                procs = list(getattr(ex, "_processes", {}).values())
                ex.shutdown(wait=False, cancel_futures=True)
                for proc in procs:
                    proc.kill()
                raise
            ex.shutdown(wait=True)

    def _run_dask(self, scheduler, bounds, write, failures, retries, connect_timeout=10.0,
                  worker_timeout=60.0):
        from distributed import Client, as_completed

        hint = ("finished chunks are kept in --out: rerun with --resume, locally (without "
                "--scheduler) if the cluster is gone")
        if isinstance(scheduler, Client):
            client = scheduler
        else:
            try:
                client = Client(scheduler, timeout=connect_timeout)
            except (OSError, TimeoutError, ValueError, TypeError) as exc:
                raise RunError(f"cannot reach the Dask scheduler {scheduler!r} within "
                               f"{connect_timeout:g} s ({str(exc).splitlines()[0][:100]}); "
                               "check the address (e.g. tcp://host:8786) and that the "
                               "scheduler runs, or run locally without --scheduler") from None
        done = [0]
        quiet = _quiet_dask_logs()  # a lost scheduler is reported once, below, not logged
        try:
            try:
                client.wait_for_workers(1, timeout=worker_timeout)
            except (TimeoutError, OSError) as exc:
                raise RunError(f"no worker joined the Dask scheduler {scheduler!r} within "
                               f"{worker_timeout:g} s ({type(exc).__name__}); start workers "
                               "(dask worker ADDRESS) or run locally without --scheduler"
                               ) from None
            payload = self.payload(threads=1)
            fut_of = {client.submit(_task, payload, *bounds[i], pure=False,
                                    retries=retries): i for i in bounds}
            for fut in as_completed(list(fut_of)):
                i = fut_of[fut]
                try:
                    write(fut.result())
                    done[0] += 1
                except Exception as exc:
                    if client.status != "running":
                        raise
                    failures[i] = f"{type(exc).__name__}: {exc}"
        except RunError:
            raise
        except Exception as exc:
            if client.status == "running" and not _is_comm_error(exc):
                raise
            raise RunError(f"lost the Dask scheduler {scheduler!r} after {done[0]} of "
                           f"{len(bounds)} chunks ({type(exc).__name__}); {hint}") from None
        finally:
            if not isinstance(scheduler, Client):
                try:
                    client.close(timeout=connect_timeout)
                except Exception:  # the scheduler may be gone already
                    pass
            quiet()

    def _to_dataset(self, g):
        res = {"critical": g["critical_deviation"][:], "lower": g["lower"][:],
               "upper": g["upper"][:], "transitions": g["transitions"][:],
               "simulations": g["simulations"][:], "horizon": self.horizon,
               "tolerance": self.tolerance}
        attrs = _design_attrs(self.design, self.speed, self.friction, self.contact)
        attrs.update(self.attrs)
        solver = SolverSettings()
        attrs.update({"map": self.kind, "scan_points": self.scan, "solver_rtol": solver.rtol,
                      "solver_atol": solver.atol, "solver_max_step_s": solver.max_step,
                      "chunk": int(g.attrs["chunk"])})
        attrs["fingerprint"] = g.attrs["fingerprint"]
        return _dataset(res, self.dims, self.coords, attrs)


def torsional_run(design=None, speed=SPEED_120_RPM, amplitudes=None, frequencies=None,
                  phase=0.0, axial=None, **kw) -> MapRun:
    """The Fig. 11 (or, with ``axial``, Fig. 15) map as a :class:`MapRun`.

    Parameters
    ----------
    design : Design, optional
        The platform.
    speed : float
        Mean shell speed, rad/s.
    amplitudes : array_like, optional
        A, rad/s.
    frequencies : array_like, optional
        B, rad/s.
    phase : float
        C, rad.
    axial : AxialVibration, optional
        Add an axial vibration (Fig. 15).
    **kw
        Passed to :class:`MapRun` (friction, contact, horizon, tolerance, scan, attrs).
    """
    A = PAPER_TORSIONAL_GRID["amplitude"] if amplitudes is None else np.asarray(amplitudes)
    B = PAPER_TORSIONAL_GRID["frequency"] if frequencies is None else np.asarray(frequencies)
    pts = [{"torsional": TorsionalVibration(float(a), float(b), phase), "axial": axial}
           for a in A for b in B]
    return MapRun("torsional" if axial is None else "coupled", ("amplitude", "frequency"),
                  [("amplitude", A, "rad/s", "torsional amplitude A (Eq. 33)"),
                   ("frequency", B, "rad/s", "torsional frequency B (Eq. 33)")], pts, design,
                  speed, attrs={"axial": "none" if axial is None else str(axial.to_dict()),
                                "torsional_phase_rad": phase}, **kw)


def axial_run(design=None, speed=SPEED_120_RPM, amplitudes=None, frequencies=None, phase=0.0,
              **kw) -> MapRun:
    """The Fig. 13 map as a :class:`MapRun`.

    Parameters
    ----------
    design : Design, optional
        The platform.
    speed : float
        Mean shell speed, rad/s.
    amplitudes : array_like, optional
        E, m.
    frequencies : array_like, optional
        F, rad/s.
    phase : float
        G, rad.
    **kw
        Passed to :class:`MapRun` (friction, contact, horizon, tolerance, scan, attrs).
    """
    E = PAPER_AXIAL_GRID["amplitude"] if amplitudes is None else np.asarray(amplitudes)
    F = PAPER_AXIAL_GRID["frequency"] if frequencies is None else np.asarray(frequencies)
    pts = [{"axial": AxialVibration(float(e), float(f), phase)} for e in E for f in F]
    return MapRun("axial", ("amplitude", "frequency"),
                  [("amplitude", E, "m", "axial amplitude E (Eq. 35)"),
                   ("frequency", F, "rad/s", "axial frequency F (Eq. 35)")], pts, design,
                  speed, attrs={"axial_phase_rad": phase}, **kw)


#: The three axial levels of Sec. 4.3 (E in m, F in rad/s): mild ~1 g, moderate ~5 g,
#: severe ~10 g.
PAPER_AXIAL_LEVELS = {"mild": (0.004, 50.0), "moderate": (0.008, 80.0), "severe": (0.010, 100.0)}


def speed_run(design=None, speeds=None, **kw) -> MapRun:
    """Fig. 4 by simulation: the critical deviation angle over the shell speed (rad/s).

    Parameters
    ----------
    design : Design, optional
        The platform.
    speeds : array_like, optional
        Shell speeds, rad/s (default: :func:`paper_grid` ``speed``).
    **kw
        Passed to :class:`MapRun` (friction, contact, horizon, tolerance, scan, attrs).
    """
    w = paper_grid("speed")["speed"] if speeds is None else np.asarray(speeds, dtype=float)
    pts = [{"speed": float(x)} for x in w]
    return MapRun("speed", ("speed",), [("speed", w, "rad/s", "shell angular velocity")], pts,
                  design, attrs={}, **kw)


@dataclass(frozen=True)
class PaperMap:
    """One map of a paper figure: where it is written (``stem``), how it is computed
    (``run``), its title and the severity classes drawn on it (``"torsional"``, Eq. 34;
    ``"axial"``, Eq. 37; or None).

    Parameters
    ----------
    stem : str
        File name stem.
    run : MapRun
        How it is computed.
    title : str
        Figure title.
    severity : str or None
        Severity classes drawn.
    """

    stem: str
    run: MapRun
    title: str
    severity: str | None


def paper_maps(kind: str, design: Design | None = None, speed: float = SPEED_120_RPM,
               quick: bool = False, study=None, **kw) -> list[PaperMap]:
    """The maps of a paper figure (or a study), ready to run.

    ``torsional``: Fig. 11; ``coupled``: Fig. 11 and the three Fig. 15 maps (torsional with
    the mild, moderate and severe axial levels of Sec. 4.3); ``axial``: Fig. 13; ``speed``:
    Fig. 4 by simulation; ``study``: the TOML study file ``study``.

    Parameters
    ----------
    kind : {"torsional", "coupled", "axial", "speed", "study"}
        Which figure.
    design : Design
        The platform (default: Table 2).
    speed : float
        Mean shell speed, rad/s (not used by ``speed``; a study may set its own).
    quick : bool
        Coarse grids over the same ranges (:func:`paper_grid`).
    study : str or path
        The study file, for ``kind="study"``.
    **kw
        Passed to :class:`MapRun` (friction, contact, horizon, tolerance, scan).

    Returns
    -------
    list of PaperMap
    """
    design = Design() if design is None else design
    maps = []
    if kind in ("torsional", "coupled"):
        g = paper_grid("torsional", quick)
        A, B = g["amplitude"], g["frequency"]
        maps.append(PaperMap("fig11_torsional", torsional_run(design, speed, A, B, **kw),
                             "Fig. 11: torsional vibration", "torsional"))
        if kind == "coupled":
            for level, (E, F) in PAPER_AXIAL_LEVELS.items():
                maps.append(PaperMap(
                    f"fig15_{level}",
                    torsional_run(design, speed, A, B, axial=AxialVibration(E, F, 0.0), **kw),
                    f"Fig. 15: torsional + {level} axial (E={E * 1e3:g} mm, F={F:g} rad/s)",
                    "torsional"))
    elif kind == "axial":
        g = paper_grid("axial", quick)
        maps.append(PaperMap("fig13_axial", axial_run(design, speed, g["amplitude"],
                                                      g["frequency"], **kw),
                             "Fig. 13: axial vibration", "axial"))
    elif kind == "speed":
        maps.append(PaperMap("fig04_speed_simulated",
                             speed_run(design, paper_grid("speed", quick)["speed"], **kw),
                             "Fig. 4 by simulation", None))
    elif kind == "study":
        if study is None:
            raise ParameterError("a study map needs a study file")
        import pathlib

        maps.append(PaperMap(f"study_{pathlib.Path(study).stem}", study_run(study, design, **kw),
                             "study", None))
    else:
        raise ParameterError(f"map kind {kind!r} is not allowed: use torsional, coupled, "
                             "axial, speed or study")
    return maps


def coupled_difference(ds, base):
    """Add ``difference``: the coupled map's critical angle minus the torsional-only one
    (Fig. 15 against Fig. 11), rad. Returns ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        A coupled (torsional + axial) map.
    base : xarray.Dataset
        The torsional-only map on the same grid.

    Returns
    -------
    xarray.Dataset
    """
    ds["difference"] = ds.critical_deviation - base.critical_deviation
    ds["difference"].attrs.update(units="rad", long_name="coupled minus torsional only")
    return ds


def speed_overlay(ds, design):
    """Add the closed-form critical angle to a speed map: ``analytic`` (Eqs. 21/11, no
    damping) and ``analytic_stiction`` (with static friction), rad. Returns ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        A map over ``speed`` (rad/s).
    design : Design
        Its platform.

    Returns
    -------
    xarray.Dataset
    """
    ds["analytic"] = ("speed", analytic.alpha_crit(design, ds.speed.values),
                      {"units": "rad", "long_name": "Eq. (21)/(11), no damping"})
    ds["analytic_stiction"] = ("speed", analytic.alpha_crit(design, ds.speed.values,
                                                            stiction=True),
                               {"units": "rad", "long_name": "with static friction"})
    return ds


def complete_map(kind: str, stem: str, ds, done: dict, design):
    """The derived variables of a figure's map: the coupled difference (Fig. 15 maps, against
    ``done["fig11_torsional"]``) and the analytic overlay (Fig. 4). Returns ``ds``.

    Parameters
    ----------
    kind : str
        The figure kind of :func:`paper_maps`.
    stem : str
        This map's stem.
    ds : xarray.Dataset
        This map.
    done : dict of xarray.Dataset
        Maps of the same figure computed before, by stem.
    design : Design
        The platform.

    Returns
    -------
    xarray.Dataset
    """
    if kind == "coupled" and stem != "fig11_torsional":
        coupled_difference(ds, done["fig11_torsional"])
    if kind == "speed":
        speed_overlay(ds, design)
    return ds


def map_summary(kind: str, results: dict) -> dict:
    """Numbers that summarise a figure's maps (critical angles in deg).

    Parameters
    ----------
    kind : str
        The figure kind.
    results : dict of xarray.Dataset
        The maps, by stem.

    Returns
    -------
    dict
        ``map``, ``points``, ``points_without_critical_angle``, ``simulations``, the range
        of the critical angle over the points that have one (None when none has), the points
        not monotonic in the deviation, ``damaged_chunks_recomputed`` (resumed stores), the
        horizon, and per coupled map the largest difference to the torsional-only map.
    """
    crit = np.concatenate([np.degrees(ds.critical_deviation.values).ravel()
                           for ds in results.values()])
    ok = np.isfinite(crit)
    first = next(iter(results.values()))
    summary = {"map": kind, "points": int(crit.size),
               "points_without_critical_angle": int((~ok).sum()),
               "simulations": int(sum(int(ds.simulations.sum()) for ds in results.values())),
               "critical_deviation_deg_min": float(crit[ok].min()) if ok.any() else None,
               "critical_deviation_deg_max": float(crit[ok].max()) if ok.any() else None,
               "non_monotonic_points": int(sum(int((ds.transitions.values > 1).sum())
                                               for ds in results.values())),
               "damaged_chunks_recomputed": int(sum(
                   int(ds.attrs.get("damaged_chunks_recomputed", 0))
                   for ds in results.values())),
               "horizon_s": float(first.attrs["horizon_s"])}
    for stem, ds in results.items():
        if "difference" in ds:
            diff = np.abs(np.degrees(ds.difference.values))
            summary[f"{stem}_max_abs_difference_deg"] = (
                float(diff[np.isfinite(diff)].max()) if np.isfinite(diff).any() else None)
    return summary


#: Most grid points a study file may define (each point is a full critical-angle search).
MAX_STUDY_POINTS = 100_000


def _study_start(table: dict, where: str, path, speed_given: bool) -> dict:
    """The ``[start]`` table of a study: ``profile`` (SpeedProfile of ``speed_file``) and
    ``initial_angle`` (rad), as point entries for :func:`search_many`."""
    import pathlib

    from .simulation import SpeedProfile

    unknown = sorted(set(table) - {"speed_file", "initial_angle"})
    if unknown:
        raise ParameterError(f"{where}, [start]: unknown key(s) {unknown}; allowed: "
                             "speed_file, initial_angle")
    out = {}
    if "speed_file" in table:
        if speed_given:
            raise ParameterError(f"{where}, [start]: speed_file defines the shell speed by "
                                 "itself: drop the [operation] speed (or the swept speed)")
        f = pathlib.Path(str(table["speed_file"]))
        out["profile"] = SpeedProfile.from_csv(f if f.is_absolute()
                                               else pathlib.Path(path).parent / f)
    if "initial_angle" in table:
        from .parameters import parse_initial_angle

        try:
            out["initial_angle"] = parse_initial_angle(table["initial_angle"])
        except ParameterError as exc:
            raise ParameterError(f"{where}, [start]: {exc}") from None
    return out


def study_run(path, design=None, **kw) -> MapRun:
    """A grid of design / operation parameters from a TOML study file.

    Layout::

        [grid]                       # one or more swept parameters (names or symbols)
        block_radius = ["35 mm", "40 mm", "45 mm"]
        valve_pressure = { start = "0.5 MPa", stop = "1.5 MPa", num = 5 }
        speed = ["30 rpm", "120 rpm"]    # the operation's speed may be swept too
        [torsional]                  # optional fixed vibration (Eq. 33)
        amplitude = "720 deg/s"
        frequency = "18 rad/s"
        [axial]                      # optional (Eq. 35)
        [design]                     # optional fixed design changes
        [operation]                  # optional: speed = "120 rpm"
        [start]                      # optional start-up of every run
        speed_file = "ramp.csv"      # the shell speed by itself (path relative to this file;
                                     # not with [operation] speed or a swept speed)
        initial_angle = "20 deg"     # the block released at this deflection angle

    Parameters
    ----------
    path : str or os.PathLike
        The TOML study file (read by :func:`mvds.files.load_toml_file`).
    design : Design, optional
        Base design the ``[design]`` table and the grid change (default: Table 2).
    **kw
        Passed to :class:`MapRun` (friction, contact, horizon, tolerance, scan).

    Returns
    -------
    MapRun
        One point per grid combination.

    Raises
    ------
    ParameterError
        Unreadable file or any rule broken: unknown table or key, a value that is not a
        quantity, ``num`` not a positive integer, more than :data:`MAX_STUDY_POINTS` points,
        a field twice (alias and name, or swept and fixed), an operation parameter other
        than the speed (the deviation is what the search finds), a speed outside
        0..MAX_SPEED, a vibration amplitude without its frequency.
    """
    import itertools
    import pathlib

    from .files import load_toml_file

    path = pathlib.Path(path)
    where = f"study file {str(path)!r}"
    data = load_toml_file(path, "study file")
    unknown = set(data) - {"grid", "torsional", "axial", "design", "operation", "start"}
    if unknown:
        raise ParameterError(f"{where}: unknown table(s) {sorted(unknown)}; allowed: grid, "
                             "torsional, axial, design, operation, start")
    for table in data:
        if not isinstance(data[table], dict):
            raise ParameterError(f"{where}: {table!r} must be a table ([{table}])")
    if not data.get("grid"):
        raise ParameterError(f"{where}: needs a [grid] table with at least one swept "
                             "parameter")

    import contextlib

    @contextlib.contextmanager
    def tagged(table):
        try:
            yield
        except ParameterError as exc:
            raise ParameterError(f"{where}, [{table}]: {exc}") from None

    base = Design() if design is None else design
    with tagged("design"):
        base = Design.from_mapping(data.get("design", {}), base=base)
    op = {}
    for k, v in data.get("operation", {}).items():
        with tagged("operation"):
            name, si = Operation.parse_value(k, v)
        if name != "speed":
            raise ParameterError(f"{where}, [operation]: {k!r} does not apply to a study (the "
                                 "deviation is what the search finds); allowed: speed")
        if name in op:
            raise ParameterError(f"{where}, [operation]: speed given twice; keep one")
        op[name] = si
    speed = op.get("speed", SPEED_120_RPM)
    with tagged("operation"):
        Operation(speed=speed)
    tors = axial = None
    with tagged("torsional"):
        if "torsional" in data:
            tors = TorsionalVibration.from_mapping(data["torsional"])
    with tagged("axial"):
        if "axial" in data:
            axial = AxialVibration.from_mapping(data["axial"])
    start = _study_start(data.get("start", {}), where, path,
                         "speed" in op or any(Operation.knows(k) for k in data["grid"]))
    if start.get("profile") is not None:
        speed = 0.0  # the file gives the whole shell speed
    fixed = {Design.spec(k).name for k in data.get("design", {})}
    dims, coords, axes = [], [], []
    total = 1
    for key, spec in data["grid"].items():
        cls = Design if Design.knows(key) else Operation if Operation.knows(key) else None
        if cls is None:
            raise ParameterError(f"{where}: unknown grid parameter {key!r}")
        fs = cls.spec(key)
        if cls is Operation and fs.name != "speed":
            raise ParameterError(f"{where}: grid parameter {key!r}: of the operation only the "
                                 "speed can be swept (the deviation is what the search finds)")
        if fs.name in dims:
            raise ParameterError(f"{where}: grid parameter {fs.name} given twice (alias and "
                                 "name?); keep one")
        if fs.name in fixed or (fs.name == "speed" and "speed" in op):
            raise ParameterError(f"{where}: {fs.name} is both swept in [grid] and fixed in "
                                 f"[{'design' if cls is Design else 'operation'}]; keep one")
        if isinstance(spec, dict):
            if set(spec) != {"start", "stop", "num"}:
                raise ParameterError(f"{where}: grid {key!r} needs start, stop and num")
            num = spec["num"]
            if isinstance(num, bool) or not isinstance(num, int) or num < 1:
                raise ParameterError(f"{where}: grid {key!r}: num = {num!r} is not allowed: "
                                     "must be a positive integer")
            if num > MAX_STUDY_POINTS:
                raise ParameterError(f"{where}: grid {key!r}: num = {num} is more than the "
                                     f"{MAX_STUDY_POINTS} points a study may have")
            with tagged("grid"):
                lo = cls.parse_value(key, spec["start"])[1]
                hi = cls.parse_value(key, spec["stop"])[1]
            vals = np.linspace(lo, hi, num)
        elif isinstance(spec, list) and spec:
            with tagged("grid"):
                vals = np.array([cls.parse_value(key, v)[1] for v in spec])
        else:
            raise ParameterError(f"{where}: grid {key!r} must be a list of values or "
                                 "{start, stop, num}")
        total *= vals.size
        if total > MAX_STUDY_POINTS:
            raise ParameterError(f"{where}: the grid has more than {MAX_STUDY_POINTS} points; "
                                 "split the study or use fewer values")
        if cls is Operation:
            with tagged("grid"):
                Operation(speed=vals)
        dims.append(fs.name)
        coords.append((fs.name, vals, fs.unit or "1", fs.description))
        axes.append((cls, fs.name, vals))
    points = []
    for combo in itertools.product(*[a[2] for a in axes]):
        pt = {"torsional": tors, "axial": axial, "design": {}, **start}
        for (cls, name, _vals), v in zip(axes, combo, strict=True):
            if cls is Design:
                pt["design"][name] = float(v)
            else:
                pt["speed"] = float(v)
        points.append(pt)
    # validate every combination now (clear message, one Table 1 warning per field)
    names = [a[1] for a in axes if a[0] is Design]
    if names:
        base.replace(**{n: np.array([pt["design"][n] for pt in points]) for n in names})
    import warnings

    from .parameters import RangeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RangeWarning)
        for pt in points:
            base.replace(**pt["design"])
    return MapRun(f"study:{path.stem}", tuple(dims), coords, points, base, speed,
                  attrs={"study_file": str(path)}, **kw)
