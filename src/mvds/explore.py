"""``mvds explore``: the design explorer, a local web app (Panel / HoloViz).

One page with four tabs:

- **Design**: every :class:`~mvds.parameters.Design` field as a text input typed like the
  command line (``"45 mm"``), parsed by :meth:`Design.from_mapping` (the CLI's parser, so an
  invalid value shows the CLI's message and a value outside Table 1 the
  :class:`~mvds.parameters.RangeWarning` text); the closed-form results of Section 2 (alpha_l
  Eq. 6, alpha_c Eq. 11, theta_C Eq. 5, omega_c Eq. 16, n_c Eq. 17, J and the block mass,
  Eq. 15) and the paper's Figs. 2, 4 and 5 for the current design with the design marked;
  export of the design as a TOML file that ``mvds analyze --config`` reads, figures as PNG.
- **Simulate**: :func:`mvds.simulate` at a deviation and speed (or an uploaded speed file,
  :meth:`SpeedProfile.from_csv`), with torsional (Eq. 33) and axial (Eq. 35) vibration;
  outcome, settled angle, time response and phase plane.
- **Critical angle**: :func:`mvds.search.critical_deviation` with progress and cancel.
- **Map**: a NetCDF map written by ``mvds map`` as a heat map with hover values.

Long work (simulations, searches) runs in a worker process owned by the browser session: the
server stays responsive (numba kernels hold the GIL, so a thread would not do), progress is
polled, and *cancel* ends the worker process (the next computation starts a fresh one). The
worker starts at the session's first computation, not when the page loads.

On a network (:func:`serve`, ``mvds explore``):

- **Bound to this machine by default** (127.0.0.1). A ``host`` that is not a loopback address
  (127.0.0.0/8, ``::1``, ``localhost``) is refused unless ``public`` (``--public``) is given;
  then a warning names the URLs it is reachable on (for ``0.0.0.0``/``::`` the addresses of
  the host name and of the default route's interface, and the loopback one). There is no
  login: anyone who reaches the address can use the explorer. The printed URL is one the
  server answers on.
- **Host and origin checks**: a request whose ``Host`` header is not one of those addresses
  (with ``localhost`` for a loopback bind, and the host name for ``0.0.0.0``/``::``) gets
  ``403`` before Bokeh makes a session (DNS rebinding); the websocket accepts only those
  origins (Bokeh's ``allow_websocket_origin``).
- **Caps** (documented defaults :data:`MAX_SESSIONS` = 8, :data:`MAX_WORKERS` = 2,
  :data:`IDLE_TIMEOUT` = 30 min): a page is built once the browser has loaded it (a plain
  GET makes no explorer and no process); past ``max_sessions`` open sessions a page shows
  "busy". At most ``max_workers`` worker processes (about 200 MB each) run at once: a
  session's first computation ends the least recently used *idle* worker of another session
  when needed, and says "busy" when every one is computing. A session unused for
  ``idle_timeout`` (no input, no running computation) ends with its worker, and its page
  says so; Bokeh drops a session 15 s after its browser has gone.
- **Map files by name** only from ``data_dir`` (``--data-dir``; names relative to it,
  symbolic links resolved, nothing outside it); without it the path box is off and maps are
  uploaded. Every refused name (outside, missing, unreadable, not NetCDF) shows the same
  message, so the page tells nothing about the server's other files.

Why Panel: it is a maintained HoloViz project that serves a Python-only app through Bokeh's
Tornado server bound to one address, with text inputs, file upload/download, matplotlib and
Bokeh panes (hover tools) and per-session periodic callbacks; no JavaScript is written here.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import math
import multiprocessing
import os
import pathlib
import queue
import signal
import sys
import tempfile
import time
import warnings
import weakref
from argparse import Namespace

import numpy as np

from . import analytic, curves, plotting, presets, units
from .drive import Drive
from .dynamics import laws
from .parameters import Design, Operation, ParameterError, RangeWarning

__all__ = ["Explorer", "design_toml", "serve"]

#: How often the page polls the worker for progress and results, ms.
POLL_MS = 200


# ----------------------------------------------------------------------------- pure helpers


def _shown(value: float, spec) -> str:
    """A field value as a person types it: display unit, 6 significant digits."""
    if not spec.unit:
        return f"{value:.6g}"
    return f"{value * units.factor(spec.unit, spec.display):.6g} {spec.display}"


def _exact(value: float, spec) -> str:
    """A field value in its display unit at full precision (for files)."""
    if not spec.unit:
        return f"{value:.15g}"
    return f"{value * units.factor(spec.unit, spec.display):.15g} {spec.display}"


def design_toml(design, deviation: float | None = None, speed: float | None = None) -> str:
    """The design (and an operating point) as a TOML file that ``mvds analyze --config`` reads.

    Parameters
    ----------
    design : Design
        Scalar design (SI).
    deviation : float, optional
        Well deviation, rad, written to ``[operation]`` in deg.
    speed : float, optional
        Shell speed, rad/s, written to ``[operation]`` in rpm.

    Returns
    -------
    str
        TOML text: a ``[design]`` table of every field in its display unit at full precision,
        and an ``[operation]`` table when a deviation or speed is given.
    """
    from . import __version__

    lines = [f"# mvds {__version__} design file, written by `mvds explore`.",
             "# Read it with: mvds analyze --config THIS_FILE", "[design]"]
    for spec in Design.SPECS:
        text = _exact(getattr(design, spec.name), spec)
        value = text if not spec.unit else f'"{text}"'
        lines.append(f"{spec.name} = {value:<28} # {spec.symbol}: {spec.description}")
    op = []
    if deviation is not None:
        op.append(f'deviation = "{math.degrees(deviation):.15g} deg"')
    if speed is not None:
        op.append(f'speed = "{speed * 30 / math.pi:.15g} rpm"')
    if op:
        lines += ["", "[operation]", *op]
    return "\n".join(lines) + "\n"


def parse_design(texts: dict[str, str]):
    """Parse the design inputs exactly as the CLI does.

    Parameters
    ----------
    texts : dict
        Field name -> text typed by the user (``"45 mm"``).

    Returns
    -------
    design : Design or None
        The design, or None when a value is refused.
    error : str or None
        The :class:`ParameterError` message (the CLI's one-line error without its prefix).
    range_warnings : list of str
        The :class:`RangeWarning` messages (values outside Table 1).
    """
    from .parameters import parse_static_ratio, resolve_static_ratio

    texts = dict(texts)
    ratio = _blank(texts.pop("valve_static_friction_ratio", None))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RangeWarning)
        try:
            if ratio is not None:  # mu_s = ratio x mu_p: the mu_s box is not read
                texts.pop("valve_static_friction", None)
                texts = resolve_static_ratio(
                    texts, parse_static_ratio(ratio, "valve_static_friction_ratio"),
                    "the design")
            design = Design.from_mapping(texts)
        except ParameterError as exc:
            return None, str(exc), []
    return design, None, [str(w.message) for w in caught if issubclass(w.category, RangeWarning)]


def _blank(text):
    text = (text or "").strip()
    return text or None


def parse_run(texts: dict[str, str], speed_file: str | None = None,
              drillstring: str | None = None):
    """Parse the simulation / search inputs with the CLI's own parsers.

    Parameters
    ----------
    texts : dict
        ``deviation``, ``speed`` and the CLI's vibration / model options by their argparse
        names (``torsional_amplitude`` ..., ``friction``, ``contact``, ``duration``); blank
        text means "not given", as an absent option.
    speed_file : str, optional
        Path of a speed CSV (``time_s,rpm``).
    drillstring : str, optional
        Path of a drill-string TOML (``examples/drillstring.toml``): with the
        ``surface_speed`` text, the string's speed at the platform is the shell speed
        (``profile`` is then its :class:`mvds.drillstring.term.DrillStringSpeed`).

    Returns
    -------
    dict
        ``deviation`` (rad or None), ``speed`` (rad/s or None) and the parameter objects
        ``torsional``, ``axial``, ``profile``, ``friction``, ``contact``, ``solver``.

    Raises
    ------
    ParameterError, mvds.errors.CLIError, mvds.units.UnitError
        With the CLI's message.
    """
    from .options import vibration as _vibration

    op = {}
    for name in ("deviation", "speed"):
        raw = _blank(texts.get(name))
        if raw is not None:
            key, si = Operation.parse_value(name, raw)
            Operation(**{key: si})  # range check, as the CLI does
            op[name] = si
    ns = Namespace(**{k: _blank(texts.get(k)) for k in (
        "torsional_amplitude", "torsional_frequency", "torsional_phase", "axial_amplitude",
        "axial_frequency", "axial_phase", "axial_mass", "duration", "surface_speed")})
    ns.friction = texts.get("friction", "coulomb")
    ns.contact = texts.get("contact", "compliant")
    ns.speed_file = speed_file
    ns.drillstring, ns.string_duration = drillstring, None
    if drillstring is not None and "speed" in op:
        raise ParameterError("the drill string defines the shell speed by itself: clear the "
                             "shell speed (set the string's surface speed instead)")
    tors, axial, profile, friction, contact, solver = _vibration(ns)
    return {"deviation": op.get("deviation"), "speed": op.get("speed"), "torsional": tors,
            "axial": axial, "profile": profile, "friction": friction, "contact": contact,
            "solver": solver}


# --------------------------------------------------------------------------- network settings

#: Default caps of one server (``mvds explore --max-sessions/--max-workers/--idle-timeout``).
MAX_SESSIONS = 8
MAX_WORKERS = 2
IDLE_TIMEOUT = 1800.0  # s

#: The one message for every refused map path (no probing of the server's files).
MAP_PATH_REFUSED = ("map path {text!r}: not a NetCDF map in the server's data folder "
                    "(names are relative to the folder given by --data-dir)")
MAP_PATH_OFF = ("map path: opening files by path is off (the server was started without "
                "--data-dir); upload the file instead")


class _Settings:
    """The server's caps and data folder (set by :func:`serve`; the defaults elsewhere)."""

    def __init__(self):
        self.max_sessions = MAX_SESSIONS
        self.max_workers = MAX_WORKERS
        self.idle_timeout = IDLE_TIMEOUT
        self.data_dir: pathlib.Path | None = None


_SETTINGS = _Settings()


def _refused(name: str, value, allowed: str) -> ParameterError:
    """One-line refusal: ``--opt VALUE: allowed`` for an option, ``name = VALUE is not
    allowed: allowed`` for a Python argument."""
    if name.startswith("--"):
        return ParameterError(f"{name} {value}: {allowed}")
    return ParameterError(f"{name} = {value!r} is not allowed: {allowed}")


def is_loopback(host: str) -> bool:
    """True for an address of this machine only: 127.0.0.0/8, ::1 or ``localhost``.

    Parameters
    ----------
    host : str
        Address or name to bind.

    Returns
    -------
    bool
    """
    import ipaddress

    host = host.strip().lower()
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def check_options(host="127.0.0.1", port=5006, public=False, max_sessions=MAX_SESSIONS,
                  max_workers=MAX_WORKERS, idle_timeout=IDLE_TIMEOUT, data_dir=None,
                  cli=False) -> dict:
    """Check the server options of :func:`serve` (``mvds explore``) before anything starts.

    Parameters
    ----------
    host : str
        Address to bind; one that is not a loopback address (:func:`is_loopback`) needs
        ``public``.
    port : int
        TCP port, 1-65535.
    public : bool
        Allow a ``host`` other machines can reach.
    max_sessions : int
        Most browser sessions at once, 1-1000.
    max_workers : int
        Most worker processes at once (one per computing session), 1-64.
    idle_timeout : float or str
        Seconds (or a time, ``"30 min"``) without use after which a session ends, >= 1 s.
    data_dir : str or path-like, optional
        The folder the map tab may open files from by name; an existing folder.
    cli : bool
        Name the parameters as the command-line options (``--host``) in messages.

    Returns
    -------
    dict
        The checked values (``host`` stripped, ``idle_timeout`` in s, ``data_dir`` resolved
        or None), keyed as the parameters.

    Raises
    ------
    ParameterError, mvds.units.UnitError
        One line naming the parameter, the value and what is allowed.
    """
    def name(n):
        return "--" + n.replace("_", "-") if cli else n

    host = (host or "").strip()
    if not host:
        raise _refused(name("host"), host, "empty; give an address to bind, e.g. 127.0.0.1")
    if not is_loopback(host) and not public:
        raise _refused(name("host"), host, "not a loopback address (127.0.0.0/8, ::1, "
                       f"localhost): other machines could use the explorer; add "
                       f"{name('public')} to serve it on the network")
    for key, value, top in (("port", port, 65535), ("max_sessions", max_sessions, 1000),
                            ("max_workers", max_workers, 64)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= top:
            whole = "" if isinstance(value, int) and not isinstance(value, bool) \
                else "a whole number "
            raise _refused(name(key), value, f"must be {whole}1-{top}")
    seconds = isinstance(idle_timeout, (int, float)) and not isinstance(idle_timeout, bool)
    idle = units.parse(f"{idle_timeout!r} s" if seconds else idle_timeout, "s",
                       name("idle_timeout"))
    if not idle >= 1.0:
        raise _refused(name("idle_timeout"), idle_timeout, "must be at least 1 s")
    folder = None
    if data_dir is not None:
        folder = pathlib.Path(data_dir).expanduser()
        if not folder.is_dir():
            raise _refused(name("data_dir"), str(data_dir), "not an existing folder")
        folder = folder.resolve()
    return {"host": host, "port": port, "public": bool(public), "max_sessions": max_sessions,
            "max_workers": max_workers, "idle_timeout": idle, "data_dir": folder}


def reachable_addresses(host: str) -> list[str]:
    """The addresses a server bound to ``host`` answers on, as far as this machine knows
    without asking the network (its interfaces' addresses, those of its host name and of the
    interface of its default route; link-local ones left out; the loopback address).

    Parameters
    ----------
    host : str
        The bound address; ``0.0.0.0`` (every IPv4 interface) and ``::`` (every IPv6 one)
        are expanded, any other is returned as given.

    Returns
    -------
    list of str
        The addresses, the loopback one last.
    """
    import ipaddress
    import socket

    if host not in ("0.0.0.0", "::"):
        return [host]
    family, loop, probe = ((socket.AF_INET, "127.0.0.1", "192.0.2.1") if host == "0.0.0.0"
                           else (socket.AF_INET6, "::1", "2001:db8::1"))
    found = []
    with contextlib.suppress(ImportError, OSError):  # psutil comes with dask.distributed
        import psutil

        found += [a.address for addrs in psutil.net_if_addrs().values() for a in addrs
                  if a.family == family]
    with contextlib.suppress(OSError, UnicodeError):
        found += [i[4][0] for i in socket.getaddrinfo(socket.gethostname(), None, family)]
    with contextlib.suppress(OSError), socket.socket(family, socket.SOCK_DGRAM) as s:
        s.connect((probe, 9))  # UDP: no packet is sent; the kernel picks the interface
        found.append(s.getsockname()[0])
    def usable(a):
        try:
            return not is_loopback(a) and not ipaddress.ip_address(a).is_link_local
        except ValueError:
            return False

    return [*filter(usable, dict.fromkeys(a.split("%")[0] for a in found)), loop]


def _netloc(host: str, port: int) -> str:
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def allowed_hosts(host: str, port: int, addresses: list[str]) -> list[str]:
    """The ``Host`` header values (and websocket origins) a server on ``host`` accepts.

    Parameters
    ----------
    host : str
        The bound address.
    port : int
        The port.
    addresses : list of str
        :func:`reachable_addresses` of ``host``.

    Returns
    -------
    list of str
        ``name:port`` (``[v6]:port``) in lower case: the addresses, ``localhost`` when the
        server answers on a loopback address, and this machine's host name for ``0.0.0.0``
        and ``::``; also without ``:80`` on port 80.
    """
    import socket

    names = [a.lower() for a in addresses]
    if host.lower() not in names:
        names.append(host.lower())
    if host.lower() == "localhost":  # bound to both loopback addresses
        names += ["127.0.0.1", "::1"]
    if any(is_loopback(a) for a in names):
        names.append("localhost")
    if host in ("0.0.0.0", "::"):
        with contextlib.suppress(OSError):
            names.append(socket.gethostname().lower())
    names = [n for n in dict.fromkeys(names) if n not in ("0.0.0.0", "::")]
    out = [_netloc(n, port) for n in names]
    if port == 80:
        out += [f"[{n}]" if ":" in n else n for n in names]
    return out


def open_map_path(text: str, data_dir) -> pathlib.Path:
    """The file a map path typed on the page names, if the server may open it.

    Parameters
    ----------
    text : str
        The typed path, relative to ``data_dir`` (an absolute path must lie inside it).
    data_dir : path-like or None
        The server's data folder (``--data-dir``); None: opening by path is off.

    Returns
    -------
    pathlib.Path
        The resolved path of an existing file inside ``data_dir`` (symbolic links resolved:
        a link out of the folder is refused).

    Raises
    ------
    ParameterError
        :data:`MAP_PATH_OFF` without a data folder; otherwise the one message
        :data:`MAP_PATH_REFUSED` for every refusal (empty, outside the folder, missing, not
        a file), so that the page tells nothing about the server's other files.
    """
    text = (text or "").strip()
    if data_dir is None:
        raise ParameterError(MAP_PATH_OFF)
    refused = ParameterError(MAP_PATH_REFUSED.format(text=text))
    if not text or "\x00" in text:
        raise refused
    base = pathlib.Path(data_dir).resolve()
    try:
        path = (base / text).resolve()
        inside = path.is_relative_to(base) and path != base and path.is_file()
    except (OSError, ValueError, RuntimeError):
        inside = False
    if not inside:
        raise refused
    return path


# ---------------------------------------------------------------------------- worker process


def _worker_main(requests, responses, parent_pid):  # pragma: no cover - worker process
    """Serve jobs from ``requests`` until ``None`` (or the server is gone); answer on
    ``responses``."""
    import dataclasses
    import os

    from .search import critical_deviation
    from .simulation import simulate

    def orphaned():
        return os.getppid() != parent_pid

    while not orphaned():
        try:
            msg = requests.get(timeout=1.0)
        except queue.Empty:
            continue
        if msg is None:
            return
        job_id, kind, kw = msg
        try:
            if kind == "simulate":
                solver = dataclasses.replace(kw.pop("solver"), laps=3.0)
                out = simulate(solver=solver, **kw)
            elif kind == "critical":
                def report(n, width, job_id=job_id):
                    if orphaned():
                        raise SystemExit(0)
                    responses.put(("progress", job_id, (n, float(width))))

                out = critical_deviation(progress=report, **kw)
            else:
                raise ValueError(f"unknown job {kind!r}")
            responses.put(("done", job_id, out))
        except Exception as exc:
            responses.put(("error", job_id, str(exc) or type(exc).__name__))


class WorkersBusy(Exception):
    """Every worker process the server allows (``--max-workers``) is computing."""


#: The workers with a process (or one that had one): the cap of ``--max-workers``.
_WORKERS: weakref.WeakSet = weakref.WeakSet()


def _make_room(worker) -> None:
    """Before ``worker`` starts a process: end the least recently used idle worker process
    of another session if the server is at its cap, or raise :class:`WorkersBusy`."""
    alive = [w for w in list(_WORKERS) if w is not worker and w.alive()]
    cap = _SETTINGS.max_workers
    if len(alive) < cap:
        return
    idle = sorted((w for w in alive if not w.pending), key=lambda w: w.last_used)
    if len(alive) - len(idle) >= cap:
        raise WorkersBusy(f"all {cap} worker process{'es' if cap > 1 else ''} of this "
                          f"server {'are' if cap > 1 else 'is'} computing for other sessions "
                          f"(--max-workers {cap}); try again when one has finished")
    for w in idle[:len(alive) - cap + 1]:
        w.stop()


class _Worker:
    """One worker process (spawned at the first job, not before) with a request and a
    response queue."""

    def __init__(self):
        self._ids = itertools.count(1)
        self.proc = None
        self.pending: set[int] = set()  # submitted, not answered yet
        self.last_used = time.monotonic()

    def alive(self) -> bool:
        return self.proc is not None and self.proc.is_alive()

    def _start(self):
        _make_room(self)
        ctx = multiprocessing.get_context("spawn")
        self.requests, self.responses = ctx.Queue(), ctx.Queue()
        self.proc = ctx.Process(target=_worker_main,
                                args=(self.requests, self.responses, os.getpid()),
                                daemon=True, name="mvds-explore-worker")
        self.proc.start()
        _WORKERS.add(self)

    def submit(self, kind: str, **kw) -> int:
        """Queue a job, starting the process first if there is none.

        Raises :class:`WorkersBusy` when the server is at its worker cap."""
        if not self.alive():
            self.stop()
            self._start()
        job_id = next(self._ids)
        self.requests.put((job_id, kind, kw))
        self.pending.add(job_id)
        self.last_used = time.monotonic()
        return job_id

    def poll(self) -> list:
        out = []
        if self.proc is None:
            return out
        while True:
            try:
                out.append(self.responses.get_nowait())
            except (queue.Empty, OSError, ValueError):
                break
        for tag, job, _data in out:
            if tag in ("done", "error"):
                self.pending.discard(job)
                self.last_used = time.monotonic()
        if not out and not self.proc.is_alive():
            out.append(("dead", None, f"the worker process ended (exit code "
                                      f"{self.proc.exitcode})"))
            self.proc = None
            self.pending.clear()
        return out

    def stop(self):
        """End the worker process now (cancel); the next job starts a fresh one."""
        if self.proc is not None:
            self.proc.terminate()
            self.proc.join(5)
            if self.proc.is_alive():
                self.proc.kill()
                self.proc.join(5)
            for q in (self.requests, self.responses):
                q.close()
                q.cancel_join_thread()
        self.proc = None
        self.pending.clear()


# ---------------------------------------------------------------------------------- the page


def _fmt(value, digits, unit):
    if value is None or not math.isfinite(value):
        return "none (no real solution)"
    return f"{value:.{digits}f} {unit}"


def _readout_html(design) -> str:
    """Table of the closed-form results with stable element ids (``mvds-out-NAME``)."""
    res = analytic.analyze(design)
    J = analytic.moment_of_inertia(design)
    rows = [
        ("alpha_l", "extreme deviation angle α_l", "Eq. (6)", res.alpha_l, 4, "deg", True),
        ("alpha_c", "critical deviation angle α_c", "Eq. (11)", res.alpha_c, 4, "deg", True),
        ("theta_c", "critical deflection angle θ_C at α_c", "Eq. (5)", res.theta_c, 3, "deg",
         True),
        ("omega_c", "critical angular velocity ω_c", "Eq. (16)", res.omega_c, 4, "rad/s",
         False),
        ("n_c", "critical speed n_c", "Eq. (17)", res.n_c, 2, "r/min", False),
        ("mass", "block mass m = (π/2) ρ l r_E²", "Eqs. (3), (15)", analytic.block_mass(design), 4,
         "kg", False),
        ("inertia", "moment of inertia J", "Eq. (15)", J, 6, "kg·m²", False),
    ]
    cells = []
    for key, label, eq, si, digits, unit, angle in rows:
        shown = math.degrees(si) if angle and math.isfinite(si) else si
        cells.append(f'<tr><td>{label}</td><td id="mvds-out-{key}" data-si="{si!r}" '
                     f'style="text-align:right;font-family:monospace">'
                     f"{_fmt(shown, digits, unit)}</td><td>{eq}</td></tr>")
    notes = "".join(f"<li>{n}</li>" for n in res.notes)
    return ('<table class="mvds-readout" style="border-collapse:collapse;font-size:14px">'
            + "".join(cells) + "</table>" + (f"<ul>{notes}</ul>" if notes else ""))


def _new_figure(w=6.0, h=3.8):
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def fig2_figure(design, deviation=None):
    """Fig. 2 (Eq. 5) for ``design`` with (alpha_c, theta_C) and the operating point marked.

    Parameters
    ----------
    design : Design
    deviation : float, optional
        Operating deviation, rad.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ac = analytic.alpha_c(design)
    top = max(10.0, 1.3 * math.degrees(ac) if math.isfinite(ac) else 10.0,
              1.2 * math.degrees(deviation) if deviation else 0.0)
    fig = _new_figure()
    ax = plotting.plot_fig2(curves.fig2_data(design, max_deviation_deg=top), ax=fig.subplots())
    if math.isfinite(ac):
        ax.plot(math.degrees(ac), math.degrees(analytic.THETA_STAR), "ko", ms=7,
                label=r"this design: $\alpha_c$, $\theta_C$")
    if deviation is not None:
        th = analytic.theta_c(design, deviation)
        if math.isfinite(th):
            ax.plot(math.degrees(deviation), math.degrees(th), "g^", ms=8,
                    label="operating deviation")
    ax.legend(fontsize=8)
    return fig


def fig4_figure(design, deviation=None, speed=None):
    """Fig. 4 (Eqs. 11, 21) for ``design`` with (omega_c, alpha_c) and the operating point.

    Parameters
    ----------
    design : Design
    deviation : float, optional
        Operating deviation, rad.
    speed : float, optional
        Operating shell speed, rad/s.

    Returns
    -------
    matplotlib.figure.Figure
    """
    top = max(12.56, 1.2 * speed if speed else 0.0)
    fig = _new_figure()
    ax = plotting.plot_fig4(curves.fig4_data(design, max_speed=top), ax=fig.subplots())
    oc, ac = analytic.omega_c(design), analytic.alpha_c(design)
    if math.isfinite(oc) and math.isfinite(ac):
        ax.plot(oc, math.degrees(ac), "ko", ms=7, label=r"this design: $\omega_c$, $\alpha_c$")
    if deviation is not None and speed is not None:
        ax.plot(speed, math.degrees(deviation), "g^", ms=8, label="operating point")
        lo, hi = ax.get_ylim()
        ax.set_ylim(min(lo, 0.95 * math.degrees(deviation)),
                    max(hi, 1.05 * math.degrees(deviation)))
    ax.legend(fontsize=7, loc="lower right")
    return fig


def fig5_figure(design):
    """Fig. 5 (Eq. 11 over Table 1) with the design's position on each curve marked.

    Parameters
    ----------
    design : Design

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _new_figure()
    ax = plotting.plot_fig5(curves.fig5_data(design), ax=fig.subplots())
    ac = analytic.alpha_c(design)
    if math.isfinite(ac):
        for line, name in zip(ax.get_lines(), plotting._FIG5_LABELS, strict=False):
            lo, hi = presets.TABLE1_RANGES[name]
            pos = (getattr(design, name) - lo) / (hi - lo)
            ax.plot(pos, math.degrees(ac), "o", color=line.get_color(), ms=7)
        ax.plot([], [], "ko", label="this design")
    ax.legend(ncol=2, fontsize=8)
    return fig


def png_bytes(fig) -> io.BytesIO:
    """A matplotlib figure as PNG bytes (a file-like, rewound).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    io.BytesIO
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=130)
    buf.seek(0)
    return buf


def map_figure(ds, var: str = "critical_deviation"):
    """A saved map (``mvds map`` NetCDF) as a Bokeh figure with hover values.

    Parameters
    ----------
    ds : xarray.Dataset
        A map dataset (1 or 2 dimensions); variables in rad are shown in deg.
    var : str
        Variable to show.

    Returns
    -------
    bokeh.plotting.figure
    """
    from bokeh.models import ColorBar, ColumnDataSource, HoverTool, LinearColorMapper
    from bokeh.plotting import figure

    if var not in ds.data_vars:
        raise ParameterError(f"map variable {var!r} is not in the file; it has: "
                             + ", ".join(map(str, ds.data_vars)))
    da = ds[var]
    rad = da.attrs.get("units") == "rad"
    z = np.degrees(da.values) if rad else np.asarray(da.values, dtype=float)
    zunit = "deg" if rad else da.attrs.get("units", "")
    label = f"{da.attrs.get('long_name', var)} ({zunit})"

    def axis(name):
        s, u = plotting._map_scale(ds, name)
        return ds[name].values * s, f"{ds[name].attrs.get('long_name', name)} ({u})"

    if da.ndim == 1:
        x, xl = axis(da.dims[0])
        src = ColumnDataSource({"x": x, "z": z})
        p = figure(width=760, height=420, x_axis_label=xl, y_axis_label=label,
                   title=f"{ds.attrs.get('map', 'map')}: {var}")
        p.line("x", "z", source=src, line_width=2)
        p.scatter("x", "z", source=src, size=6)
        p.add_tools(HoverTool(tooltips=[(xl, "@x{0.0000}"), (label, "@z{0.0000}")]))
        return p
    if da.ndim != 2:
        raise ParameterError(f"map variable {var!r} has {da.ndim} dimensions "
                             f"{tuple(da.dims)}; the explorer shows 1-D and 2-D maps")
    (x, xl), (y, yl) = axis(da.dims[0]), axis(da.dims[1])
    X, Y = np.meshgrid(x, y, indexing="ij")

    def step(v):
        d = np.diff(np.unique(v))
        return float(d.min()) if d.size else 1.0

    src = ColumnDataSource({"x": X.ravel(), "y": Y.ravel(), "z": z.ravel()})
    finite = z[np.isfinite(z)]
    mapper = LinearColorMapper(palette="RdYlBu11", low=float(finite.min()) if finite.size
                               else 0.0, high=float(finite.max()) if finite.size else 1.0,
                               nan_color="lightgrey")
    p = figure(width=760, height=480, x_axis_label=xl, y_axis_label=yl,
               title=f"{ds.attrs.get('map', 'map')}: {var}")
    p.rect("x", "y", width=step(x), height=step(y), source=src, line_color=None,
           fill_color={"field": "z", "transform": mapper})
    p.add_layout(ColorBar(color_mapper=mapper, title=label), "right")
    p.add_tools(HoverTool(tooltips=[(xl, "@x{0.000}"), (yl, "@y{0.000}"),
                                    (label, "@z{0.0000}")]))
    return p


_RUN_FIELDS = (
    ("deviation", "well deviation α", "7.04 deg"),
    ("speed", "shell speed ω", "120 rpm"),
    ("torsional_amplitude", "torsional amplitude A (Eq. 33)", ""),
    ("torsional_frequency", "torsional frequency B (Eq. 33), rad/s or Hz", ""),
    ("torsional_phase", "torsional phase C (Eq. 33)", ""),
    ("axial_amplitude", "axial amplitude E (Eq. 35)", ""),
    ("axial_frequency", "axial frequency F (Eq. 35), rad/s or Hz", ""),
    ("axial_phase", "axial phase G (Eq. 35)", ""),
    ("duration", "simulated time (blank: 300 s; search: 20 s under vibration)", ""),
    ("surface_speed", "surface speed of the drill string (with a string file)", ""),
)


def _compiling_note() -> str:
    from ._jit import COMPILE_SECONDS

    return (f" (compiling the simulation engine, once per installation, about "
            f"{COMPILE_SECONDS} s)")


class Explorer:
    """The explorer page of one browser session (Panel objects and the worker process).

    Parameters
    ----------
    design : Design, optional
        Starting design (default: the paper's Table 2 platform).
    data_dir : path-like, optional
        The folder the map tab opens files from by name (default: the server's
        ``--data-dir``; without one, opening by path is off and uploads still work).
    """

    def __init__(self, design: Design | None = None, data_dir=None):
        import panel as pn

        self.pn = pn
        self.worker = _Worker()
        self.data_dir = _SETTINGS.data_dir if data_dir is None else pathlib.Path(data_dir)
        self.last_active = time.monotonic()
        #: the engine is not in numba's cache yet: the first simulation compiles it
        from ._notice import engine_cold

        self.cold = engine_cold()
        self.design = Design() if design is None else design
        self.jobs: dict[int, str] = {}  # job id -> "simulate" | "critical"
        self.t0: dict[str, float] = {}
        self._tmp = tempfile.TemporaryDirectory(prefix="mvds-explore-")
        self._figs: dict[str, object] = {}
        self._fig_inputs: dict[str, object] = {}
        self._build()
        self.update_design()

    # -- layout --------------------------------------------------------------------------
    def _input(self, key, label, value, placeholder="", description=None):
        return self.pn.widgets.TextInput(label=label, value=value, placeholder=placeholder,
                                         description=description, width=310,
                                         css_classes=[f"mvds-in-{key}"])

    def _button(self, label, key, kind="primary"):
        return self.pn.widgets.Button(label=label, color=kind, width=120,
                                      css_classes=[f"mvds-{key}"])

    def _html(self, key, text=""):
        return self.pn.pane.HTML(text, css_classes=[f"mvds-{key}"], sizing_mode="stretch_width")

    def _fig_pane(self, key):
        pane = self.pn.pane.Matplotlib(None, dpi=80, tight=False, format="png", width=470,
                                       css_classes=[f"mvds-fig-{key}"])
        dl = self.pn.widgets.FileDownload(
            callback=lambda k=key: png_bytes(self._figs[k]), filename=f"{key}.png",
            label=f"{key}.png", color="light", width=160,
            css_classes=[f"mvds-png-{key}"])
        return pane, self.pn.Column(pane, dl)

    def _build(self):
        pn = self.pn
        self.fields = {}
        for spec in Design.SPECS:
            rng = presets.TABLE1_RANGES.get(spec.name)
            unit = spec.display or "dimensionless"
            table1 = ""
            if rng:
                f = units.factor(spec.unit, spec.display) if spec.unit else 1.0
                table1 = f", Table 1: {rng[0] * f:g}-{rng[1] * f:g}"
            w = self._input(spec.name, f"{spec.name} ({spec.symbol}) [{unit}{table1}]",
                            _shown(getattr(self.design, spec.name), spec),
                            description=spec.description)
            w.param.watch(lambda _e: self.update_design(), "value")
            self.fields[spec.name] = w
        ratio = self._input("valve_static_friction_ratio",
                            "valve_static_friction_ratio (mu_s/mu_d) [blank: mu_s as typed; a "
                            "value sets mu_s = ratio x mu_p]", "",
                            description="mu_s given as a ratio of mu_p (>= 1); the mu_s box "
                                        "above is then not used")
        ratio.param.watch(lambda _e: self.update_design(), "value")
        self.fields["valve_static_friction_ratio"] = ratio
        self.design_status = self._html("design-status")
        self.readout = self._html("readout")
        self.fig2, c2 = self._fig_pane("fig02_theta_c")
        self.fig4, c4 = self._fig_pane("fig04_alpha_crit_vs_speed")
        self.fig5, c5 = self._fig_pane("fig05_sensitivity")
        self.export = pn.widgets.FileDownload(callback=self._toml, filename="design.toml",
                                              label="Export design (TOML)",
                                              color="success", width=220,
                                              css_classes=["mvds-export-toml"])
        inputs = list(self.fields.values())
        design_tab = pn.Row(
            pn.Column(pn.pane.Markdown("**Design** (typed like the CLI: `45 mm`, `1 MPa`; "
                                       "Enter to apply)"), *inputs, width=330),
            pn.Column(self.design_status, self.readout, self.export,
                      pn.Row(c2, c4), pn.Row(c5), sizing_mode="stretch_width"))

        # simulate / critical inputs (shared operating point)
        self.run_inputs = {k: self._input(k, label, v, placeholder="(none)")
                           for k, label, v in _RUN_FIELDS}
        for k in ("deviation", "speed"):
            self.run_inputs[k].param.watch(lambda _e: self.update_design(), "value")
        self.friction = pn.widgets.Select(label="friction law", options=list(laws.names()),
                                          width=260, css_classes=["mvds-in-friction"])
        self.contact = pn.widgets.Select(label="axial contact", options=["compliant", "rigid"],
                                         width=260, css_classes=["mvds-in-contact"])
        self.speed_file = pn.widgets.FileInput(accept=".csv", width=260,
                                               css_classes=["mvds-in-speed-file"])
        self.string_file = pn.widgets.FileInput(accept=".toml", width=260,
                                                css_classes=["mvds-in-string-file"])
        self.sim_run = self._button("Simulate", "sim-run")
        self.sim_cancel = self._button("Cancel", "sim-cancel", "warning")
        self.sim_cancel.disabled = True
        self.sim_progress = pn.indicators.Progress(active=False, value=0, width=260,
                                                   css_classes=["mvds-sim-progress"])
        self.sim_status = self._html("sim-status", "ready")
        self.sim_result = self._html("sim-result")
        self.sim_fig, csim = self._fig_pane("simulation_time_phase")
        self.sim_fig.width = 860
        self.sim_run.on_click(lambda _e: self.run_simulation())
        self.sim_cancel.on_click(lambda _e: self.cancel("simulate"))
        r = self.run_inputs
        run_col = pn.Column(
            pn.pane.Markdown("**Operating point** (blank: not given, as an absent CLI option)"),
            r["deviation"], r["speed"],
            pn.pane.Markdown("speed file (CSV `time_s,rpm`: the whole shell speed)"),
            self.speed_file, r["torsional_amplitude"], r["torsional_frequency"],
            r["torsional_phase"], r["axial_amplitude"], r["axial_frequency"], r["axial_phase"],
            self.friction, self.contact, r["duration"],
            pn.pane.Markdown("drill string (TOML as `examples/drillstring.toml`: its speed at "
                             "the platform is the whole shell speed; clear ω)"),
            self.string_file, r["surface_speed"], width=330)
        sim_tab = pn.Row(run_col, pn.Column(
            pn.Row(self.sim_run, self.sim_cancel, self.sim_progress), self.sim_status,
            self.sim_result, csim, sizing_mode="stretch_width"))

        self.crit_tolerance = self._input("tolerance", "bracket width (tolerance)",
                                          "0.005 deg")
        self.crit_run = self._button("Search", "crit-run")
        self.crit_cancel = self._button("Cancel", "crit-cancel", "warning")
        self.crit_cancel.disabled = True
        self.crit_progress = pn.indicators.Progress(active=False, value=0, max=100, width=300,
                                                    css_classes=["mvds-crit-progress"])
        self.crit_status = self._html("crit-status", "ready")
        self.crit_result = self._html("crit-result")
        self.crit_run.on_click(lambda _e: self.run_critical())
        self.crit_cancel.on_click(lambda _e: self.cancel("critical"))
        crit_tab = pn.Column(
            pn.pane.Markdown("Critical deviation angle by simulation (Sec. 3.2, the paper's "
                             "bidirectional approximation) at the **Simulate** tab's speed, "
                             "vibration and model; its deviation is not used."),
            self.crit_tolerance, pn.Row(self.crit_run, self.crit_cancel, self.crit_progress),
            self.crit_status, self.crit_result)

        self.map_file = pn.widgets.FileInput(accept=".nc", width=300,
                                             css_classes=["mvds-in-map-file"])
        self.map_path = self._input(
            "map-path", "or a file in the server's data folder (--data-dir)", "",
            placeholder="fig11/fig11_torsional.nc" if self.data_dir is not None
            else "(off: no --data-dir)")
        self.map_open = self._button("Open", "map-open")
        self.map_var = pn.widgets.Select(label="variable", options=["critical_deviation"],
                                         width=260, css_classes=["mvds-in-map-var"])
        self.map_status = self._html("map-status", "open a NetCDF written by `mvds map`")
        self.map_pane = pn.pane.Bokeh(None, css_classes=["mvds-map"])
        self.map_ds = None
        self.map_file.param.watch(lambda _e: self.open_map(upload=True), "value")
        self.map_open.on_click(lambda _e: self.open_map(upload=False))
        self.map_var.param.watch(lambda _e: self.show_map(), "value")
        map_tab = pn.Column(pn.Row(self.map_file, self.map_path, self.map_open),
                            self.map_var, self.map_status, self.map_pane)

        self.tabs = pn.Tabs(("Design", design_tab), ("Simulate", sim_tab),
                            ("Critical angle", crit_tab), ("Map", map_tab),
                            css_classes=["mvds-tabs"], dynamic=False)
        self.page = pn.Column(
            pn.pane.Markdown("## mvds explore: the mechanical stable platform "
                             "(Chai et al. 2024)", margin=(0, 10)),
            self.tabs, sizing_mode="stretch_width")
        for w in (*self.fields.values(), *self.run_inputs.values(), self.friction,
                  self.contact, self.speed_file, self.string_file, self.crit_tolerance,
                  self.map_file, self.map_path, self.map_var):
            w.param.watch(lambda _e: self._touch(), "value")

    def _touch(self):
        """The person used the page now (the idle timeout counts from here)."""
        self.last_active = time.monotonic()

    # -- design ----------------------------------------------------------------------------
    def _operating_point(self):
        """(deviation rad, speed rad/s) from the Simulate inputs, None where blank/invalid."""
        out = []
        for k in ("deviation", "speed"):
            raw = _blank(self.run_inputs[k].value)
            try:
                name, si = Operation.parse_value(k, raw) if raw else (k, None)
                if si is not None:
                    Operation(**{name: si})
            except ParameterError:
                si = None
            out.append(si)
        return tuple(out)

    def update_design(self):
        """Re-parse every design input; refresh the readout and Figs. 2, 4, 5."""
        texts = {k: w.value for k, w in self.fields.items()}
        design, error, warns = parse_design(texts)
        if error is not None:
            self.design_status.object = (f'<div id="mvds-design-error" style="color:#b00020">'
                                         f"error: {_esc(error)}</div>"
                                         "<div>(the results below are for the last valid "
                                         "design)</div>")
            return
        self.design = design
        if (texts.get("valve_static_friction_ratio") or "").strip():
            warns = [*warns, f"mu_s = {design.valve_static_friction:.6g} from the ratio (the "
                             "mu_s box is not used)"]
        self.design_status.object = "".join(
            f'<div class="mvds-range-warning" style="color:#8a6d00">warning: {_esc(w)}</div>'
            for w in warns) or '<div id="mvds-design-ok" style="color:#1b5e20">design OK</div>'
        self.readout.object = _readout_html(design)
        dev, spd = self._operating_point()
        state = tuple(design.to_dict().values())
        figs = {"fig02_theta_c": (self.fig2, (state, dev), lambda: fig2_figure(design, dev)),
                "fig04_alpha_crit_vs_speed": (self.fig4, (state, dev, spd),
                                              lambda: fig4_figure(design, dev, spd)),
                "fig05_sensitivity": (self.fig5, state, lambda: fig5_figure(design))}
        for key, (pane, inputs, draw) in figs.items():
            if self._fig_inputs.get(key) != inputs:  # redraw only what changed
                self._fig_inputs[key] = inputs
                self._figs[key] = pane.object = draw()

    def _toml(self):
        dev, spd = self._operating_point()
        return io.StringIO(design_toml(self.design, dev, spd))

    # -- jobs ------------------------------------------------------------------------------
    def _run_spec(self):
        path = None
        if self.speed_file.value:
            path = pathlib.Path(self._tmp.name) / "speed.csv"
            path.write_bytes(self.speed_file.value)
        string = None
        if self.string_file.value:
            string = pathlib.Path(self._tmp.name) / "string.toml"
            string.write_bytes(self.string_file.value)
        texts = {k: w.value for k, w in self.run_inputs.items()}
        texts.update(friction=self.friction.value, contact=self.contact.value)
        spec = parse_run(texts, str(path) if path else None,
                         str(string) if string else None)
        if (path is not None or string is not None) and spec["speed"] is None:
            spec["speed"] = 0.0  # the file gives the whole speed (as the CLI)
        return spec

    def _start(self, kind, **kw):
        """Submit a job; None (and the reason on the tab) when the server is at its worker
        cap."""
        self._touch()
        try:
            job = self.worker.submit(kind, **kw)
        except WorkersBusy as exc:
            status = self.sim_status if kind == "simulate" else self.crit_status
            status.object = f'<span id="mvds-{_short(kind)}-busy">busy: {_esc(exc)}</span>'
            return None
        self.jobs[job] = kind
        self.t0[kind] = time.monotonic()
        if not hasattr(self, "_poller") and self.pn.state.curdoc is not None:
            # in a served session; without one (tests) the caller polls
            self._poller = self.pn.state.add_periodic_callback(self.poll, period=POLL_MS)
        return job

    def _errors(self):
        from .errors import CLIError
        from .units import UnitError

        return (ParameterError, CLIError, UnitError)

    def run_simulation(self):
        """Start a simulation in the worker with the current design and Simulate inputs."""
        if "simulate" in self.jobs.values():
            return
        try:
            s = self._run_spec()
            op = Operation(deviation=math.radians(7.04) if s["deviation"] is None
                           else s["deviation"], speed=12.56 if s["speed"] is None
                           else s["speed"])
        except self._errors() as exc:
            self.sim_status.object = f'<span id="mvds-sim-error">error: {_esc(exc)}</span>'
            return
        if self._start("simulate", design=self.design, operation=op,
                       drive=Drive.of(op.speed, s["torsional"], s["profile"], s["axial"]),
                       friction=s["friction"], contact=s["contact"],
                       solver=s["solver"]) is None:
            return
        self._sim_design = self.design
        self.sim_run.disabled, self.sim_cancel.disabled = True, False
        self.sim_progress.active, self.sim_progress.value = True, -1
        self.sim_result.object = ""
        self.sim_status.object = '<span id="mvds-sim-running">running ...</span>'

    def run_critical(self):
        """Start a critical-angle search in the worker (progress and cancel on the page)."""
        if "critical" in self.jobs.values():
            return
        try:
            s = self._run_spec()
            tol = units.parse(self.crit_tolerance.value, "rad", "tolerance")
        except self._errors() as exc:
            self.crit_status.object = f'<span id="mvds-crit-error">error: {_esc(exc)}</span>'
            return
        speed = 12.56 if s["speed"] is None else s["speed"]
        horizon = None if _blank(self.run_inputs["duration"].value) is None \
            else s["solver"].duration
        if self._start("critical", design=self.design,
                       drive=Drive.of(speed, s["torsional"], s["profile"], s["axial"]),
                       friction=s["friction"], contact=s["contact"], horizon=horizon,
                       tolerance=tol) is None:
            return
        self._crit_args = (self.design, speed, tol)
        self._crit_w0 = math.nan
        self.crit_run.disabled, self.crit_cancel.disabled = True, False
        self.crit_progress.active, self.crit_progress.value = True, 0
        self.crit_result.object = ""
        self.crit_status.object = '<span id="mvds-crit-running">bracketing ...</span>'

    def cancel(self, kind):
        """Cancel every running job: the worker process is ended (a fresh one starts with the
        next job).

        Parameters
        ----------
        kind : {"simulate", "critical"}
            The tab whose Cancel button was pressed (its status shows "cancelled").
        """
        running = set(self.jobs.values())
        self.worker.stop()
        self.jobs.clear()
        for k in running | {kind}:
            self._finish(k, f'<span id="mvds-{_short(k)}-cancelled">cancelled</span>')

    def _finish(self, kind, status):
        if kind == "simulate":
            self.sim_run.disabled, self.sim_cancel.disabled = False, True
            self.sim_progress.active, self.sim_progress.value = False, 0
            self.sim_status.object = status
        else:
            self.crit_run.disabled, self.crit_cancel.disabled = False, True
            self.crit_progress.active = False
            self.crit_status.object = status

    def poll(self):
        """Read the worker's messages; update progress and show finished results."""
        if self.jobs:
            self._touch()  # a computation that runs is use
        for kind in set(self.jobs.values()):
            if kind == "simulate":
                note = _compiling_note() if self.cold else ""
                self.sim_status.object = (f'<span id="mvds-sim-running">running ... '
                                          f"{time.monotonic() - self.t0[kind]:.1f} s"
                                          f"{note}</span>")
        for tag, job, data in self.worker.poll():
            if tag == "dead":
                for k in set(self.jobs.values()):
                    self._finish(k, f"error: {_esc(data)}")
                self.jobs.clear()
                continue
            kind = self.jobs.get(job)
            if kind is None:  # a cancelled job
                continue
            if tag == "progress":
                self._progress(*data)
                continue
            del self.jobs[job]
            self.cold = False  # the worker has the engine now
            took = time.monotonic() - self.t0[kind]
            if tag == "error":
                self._finish(kind, f'<span id="mvds-{_short(kind)}-error">error: '
                                   f"{_esc(data)}</span>")
            elif kind == "simulate":
                self._show_simulation(data)
                self._finish(kind, f'<span id="mvds-sim-done">done in {took:.1f} s</span>')
            else:
                self.crit_progress.value = 100
                self._show_critical(data)
                self._finish(kind, f'<span id="mvds-crit-done">done in {took:.1f} s</span>')

    def _progress(self, n, width):
        _design, _speed, tol = self._crit_args
        if not math.isfinite(width):
            self.crit_status.object = (f'<span id="mvds-crit-running">bracketing and scanning:'
                                       f" {n} simulations</span>")
            return
        if not math.isfinite(self._crit_w0) or width > self._crit_w0:
            self._crit_w0 = width
        w0 = self._crit_w0
        frac = 1.0 if w0 <= tol else math.log(w0 / width) / math.log(w0 / tol)
        self.crit_progress.value = int(min(99, max(1, 100 * frac)))
        self.crit_status.object = (f'<span id="mvds-crit-running">bisecting: bracket '
                                   f"{math.degrees(width):.4f} deg -> "
                                   f"{math.degrees(tol):g} deg, {n} simulations</span>")

    def _show_simulation(self, res):
        o = res.outcome
        th_c = analytic.theta_c(res.design, res.operation.deviation)
        rows = [("outcome", "sim-outcome", f"{o.kind} ({_esc(o.decided_by)})", o.kind)]
        if o.kind == "settles":
            rows += [("settled angle", "sim-settled", f"{math.degrees(o.settled_angle):.4f} deg",
                      None),
                     ("θ_C of Eq. (5) at this deviation", "sim-theta-c",
                      _fmt(math.degrees(th_c) if math.isfinite(th_c) else th_c, 4, "deg"),
                      None),
                     ("stable time", "sim-stable-time", f"{o.stable_time:.2f} s", None)]
        if math.isfinite(o.max_deflection):
            rows.append(("maximum deflection of the first swing", "sim-max-deflection",
                         f"{math.degrees(o.max_deflection):.3f} deg", None))
        rows.append(("simulated", "sim-steps", f"{o.simulated_time:.3g} s, {o.n_steps} steps, "
                                               f"{o.n_events} events", None))
        html = "".join(
            f'<tr><td>{label}</td><td id="mvds-{key}"'
            + (f' data-kind="{kind}"' if kind else "") + f"><b>{text}</b></td></tr>"
            for label, key, text, kind in rows)
        self.sim_result.object = f'<table class="mvds-sim-table">{html}</table>'
        fig = _new_figure(11.0, 4.0)
        plotting.plot_time_phase(res, axes=fig.subplots(1, 2))
        self._figs["simulation_time_phase"] = fig
        self.sim_fig.object = fig

    def _show_critical(self, res):
        d = res.to_dict()
        design, speed, _tol = self._crit_args
        a0 = analytic.alpha_crit(design, speed)
        a1 = analytic.alpha_crit(design, speed, stiction=True)
        mono = "yes" if res.monotonic else ("NO: transitions at " + ", ".join(
            f"{a:.4f}-{b:.4f} deg" for a, b in d["transitions_deg"]))
        self.crit_result.object = (
            '<table class="mvds-crit-table">'
            f'<tr><td>critical deviation angle</td><td id="mvds-crit-value"><b>'
            f"{d['critical_deviation_deg']:.4f} deg</b></td></tr>"
            f"<tr><td>rotates at / does not at</td><td>{d['lower_deg']:.4f} / "
            f"{d['upper_deg']:.4f} deg</td></tr>"
            f"<tr><td>simulations, horizon</td><td>{res.simulations}, {res.horizon:g} s"
            f"</td></tr><tr><td>monotonic in the deviation</td><td>{mono}</td></tr>"
            f"<tr><td>analytic α_crit (Eqs. 11/21, no damping)</td><td>"
            f"{_fmt(math.degrees(a0) if math.isfinite(a0) else a0, 4, 'deg')}, with stiction "
            f"{_fmt(math.degrees(a1) if math.isfinite(a1) else a1, 4, 'deg')}</td></tr>"
            "</table>")

    # -- maps ------------------------------------------------------------------------------
    def open_map(self, upload: bool):
        """Open a map NetCDF (written by ``mvds map``) and show it.

        Parameters
        ----------
        upload : bool
            True: the file uploaded in the browser; False: the name typed in the path input
            (a file in the server's data folder, :func:`open_map_path`; every refusal shows
            the same message).
        """
        import xarray as xr

        try:
            if upload:
                if not self.map_file.value:
                    return
                name = self.map_file.filename or "upload"
                ds = xr.open_dataset(io.BytesIO(self.map_file.value), engine="scipy").load()
            else:
                name = (self.map_path.value or "").strip()
                path = open_map_path(name, self.data_dir)
                try:
                    with xr.open_dataset(path) as f:
                        ds = f.load()
                except Exception:  # unreadable, not NetCDF ...: the same one refusal
                    raise ParameterError(MAP_PATH_REFUSED.format(text=name)) from None
        except ParameterError as exc:
            self.map_status.object = f'<span id="mvds-map-error">error: {_esc(exc)}</span>'
            return
        except Exception as exc:  # not NetCDF, broken file ...
            self.map_status.object = (f'<span id="mvds-map-error">error: map file {name!r} is '
                                      f"not a readable NetCDF map ({_esc(exc)})</span>")
            return
        options = [v for v in ds.data_vars if 1 <= ds[v].ndim <= 2]
        if not options:
            self.map_status.object = (f'<span id="mvds-map-error">error: map file {name!r} has '
                                      "no 1-D or 2-D variable</span>")
            return
        self.map_ds, self.map_name = ds, name
        self.map_var.options = options
        self.map_var.value = "critical_deviation" if "critical_deviation" in options \
            else options[0]
        self.show_map()

    def show_map(self):
        """Draw the selected variable of the open map."""
        if self.map_ds is None:
            return
        try:
            self.map_pane.object = map_figure(self.map_ds, self.map_var.value)
        except ParameterError as exc:
            self.map_status.object = f'<span id="mvds-map-error">error: {_esc(exc)}</span>'
            return
        a = self.map_ds.attrs
        self.map_status.object = (f'<span id="mvds-map-ok">{_esc(self.map_name)}: '
                                  f"{_esc(a.get('map', 'map'))}, dims "
                                  f"{dict(self.map_ds.sizes)}, horizon "
                                  f"{a.get('horizon_s', '?')} s; hover for values</span>")

    def close(self):
        """End the worker process and remove the temporary files."""
        poller = self.__dict__.pop("_poller", None)
        if poller is not None:
            with contextlib.suppress(Exception):
                poller.stop()
        self.worker.stop()
        with contextlib.suppress(OSError):
            self._tmp.cleanup()


def _short(kind):
    return "sim" if kind == "simulate" else "crit"


def _esc(text) -> str:
    import html

    return html.escape(str(text))


# ------------------------------------------------------------------------------- sessions


#: The explorers of the open sessions (their worker processes end with the server).
_LIVE: weakref.WeakSet = weakref.WeakSet()

#: Bokeh ends a session this long after its last browser connection closed (or, for a
#: page that never connected, after it was served), checking this often; ms.
UNUSED_SESSION_MS = 15_000
CHECK_UNUSED_MS = 5_000


def _note_page(text, key):
    import panel as pn

    return pn.pane.HTML(f'<div id="mvds-{key}" style="font-size:16px;margin:2em">'
                        f"{_esc(text)}</div>", sizing_mode="stretch_width")


def open_session():
    """The explorer of a new browser session, or None when the server is at its session
    cap (``--max-sessions``).

    Returns
    -------
    Explorer or None
    """
    if len(_LIVE) >= _SETTINGS.max_sessions:
        return None
    ex = Explorer()
    _LIVE.add(ex)
    return ex


def _release(ex):
    """The session is over: end its worker, free its place under the cap."""
    ex.close()
    _LIVE.discard(ex)


def reap_idle(ex, now: float | None = None) -> bool:
    """End the session of ``ex`` when it has not been used for the idle timeout
    (``--idle-timeout``) and runs no job: its worker process ends, its place under the
    session cap is freed and the page says so.

    Parameters
    ----------
    ex : Explorer
        The explorer of an open session.
    now : float, optional
        ``time.monotonic()`` (default: now).

    Returns
    -------
    bool
        True if the session was ended.
    """
    now = time.monotonic() if now is None else now
    if ex.jobs or now - ex.last_active < _SETTINGS.idle_timeout or ex not in _LIVE:
        return False
    _release(ex)
    ex.page.objects = [_note_page(
        f"This session ended after {_SETTINGS.idle_timeout / 60:g} min without use "
        "(--idle-timeout); reload the page to start a new one.", "idle-ended")]
    return True


def _session():
    """Panel app factory. A GET returns a placeholder: the explorer (and its place under the
    session cap) is made once a browser has loaded the page and connected, so a plain GET
    makes no explorer and never a worker process (that starts at the first computation)."""
    import panel as pn

    holder = pn.Column(pn.pane.HTML('<div id="mvds-loading">loading the explorer ...</div>'),
                       sizing_mode="stretch_width")
    pn.state.onload(lambda: _attach(holder))
    return holder


def _attach(holder):
    import panel as pn

    ex = open_session()
    if ex is None:
        n = _SETTINGS.max_sessions
        holder.objects = [_note_page(f"mvds explore is busy: {n} sessions are open (the "
                                     f"server allows --max-sessions {n}); try again later.",
                                     "busy")]
        return
    holder.objects = [ex.page]
    period = int(1000 * min(60.0, max(1.0, _SETTINGS.idle_timeout / 4)))
    reaper = pn.state.add_periodic_callback(lambda: reap_idle(ex) and reaper.stop(),
                                            period=period)
    pn.state.on_session_destroyed(lambda _ctx: _release(ex))


# --------------------------------------------------------------------------------- server


def _guard_hosts(server, hosts):
    """Refuse (403) every request whose ``Host`` header is not one of ``hosts`` (DNS
    rebinding: a foreign page that resolves its own name to this server), before Bokeh
    sees it; let the websocket accept the IPv6 origins Bokeh's option cannot spell."""
    from tornado.routing import Matcher, Rule
    from tornado.web import RequestHandler

    allowed = frozenset(h.lower() for h in hosts)

    class Foreign(Matcher):
        def match(self, request):
            return None if (request.host or "").lower() in allowed else {}

    class Refuse(RequestHandler):
        def prepare(self):
            self.set_status(403)
            self.set_header("Content-Type", "text/plain; charset=utf-8")
            self.finish("mvds explore: refused: the Host header is not an address of this "
                        "server\n")

    app = server._tornado  # Bokeh's Tornado application (no public accessor)
    router = app.default_router
    rule = router.process_rule(Rule(Foreign(), Refuse))
    router.rules.insert(0, rule)
    app._websocket_origins |= {h for h in allowed if h.startswith("[")}
    if router.rules[0] is not rule:  # pragma: no cover - Tornado changed: do not serve
        raise RuntimeError("mvds explore: cannot install the Host header check")


def _make_server(opts):
    """The Bokeh server for the checked options, its URL and every URL it answers on."""
    import panel as pn

    host, port = opts["host"], opts["port"]
    addresses = reachable_addresses(host)
    hosts = allowed_hosts(host, port, addresses)
    server = pn.serve({"/": _session}, port=port, address=host,
                      websocket_origin=[h for h in hosts if not h.startswith("[")] or None,
                      show=False, start=False, title="mvds explore", verbose=False, location=False,
                      check_unused_sessions_milliseconds=CHECK_UNUSED_MS,
                      unused_session_lifetime_milliseconds=UNUSED_SESSION_MS)
    _guard_hosts(server, hosts)
    return server, [f"http://{_netloc(a, port)}/" for a in addresses]


def serve(host: str = "127.0.0.1", port: int = 5006, show: bool = True, public: bool = False,
          max_sessions: int = MAX_SESSIONS, max_workers: int = MAX_WORKERS,
          idle_timeout=IDLE_TIMEOUT, data_dir=None):  # pragma: no cover
    """Serve the explorer until interrupted (``mvds explore``).

    Parameters
    ----------
    host : str
        Address to bind (default 127.0.0.1: this machine only); another one needs
        ``public``.
    port : int
        TCP port, 1-65535.
    show : bool
        Open the page in the default web browser.
    public : bool
        Allow a ``host`` that other machines can reach (a warning names its addresses).
    max_sessions : int
        Most browser sessions at once (default 8); a page opened past it says "busy".
    max_workers : int
        Most worker processes at once (default 2); a computation past it says "busy".
    idle_timeout : float or str
        A session unused this long (s, or a time such as ``"30 min"``; default 30 min)
        ends with its worker process.
    data_dir : path-like, optional
        The folder the map tab may open files from by name (default: none, uploads only).
    """
    opts = check_options(host, port, public, max_sessions, max_workers, idle_timeout,
                         data_dir)
    _SETTINGS.max_sessions, _SETTINGS.max_workers = opts["max_sessions"], opts["max_workers"]
    _SETTINGS.idle_timeout, _SETTINGS.data_dir = opts["idle_timeout"], opts["data_dir"]
    server, urls = _make_server(opts)
    if not is_loopback(opts["host"]):
        print(f"mvds: warning: serving on the network (--public): anyone who can reach "
              f"{', '.join(urls)} can use the explorer and its worker processes (there is "
              "no login)", file=sys.stderr, flush=True)
    _run(server, urls[0], show)


def _run(server, url, show):  # pragma: no cover - the served loop
    s = _SETTINGS
    server.start()
    terminated = []

    def stop(*_args):  # SIGTERM: stop like Ctrl+C, so the worker processes are ended
        terminated.append(True)
        server.io_loop.add_callback(server.io_loop.stop)

    try:  # through the event loop, which wakes at once (a plain handler waited 2-5 s)
        server.io_loop.asyncio_loop.add_signal_handler(signal.SIGTERM, stop)
    except (AttributeError, NotImplementedError, RuntimeError):
        signal.signal(signal.SIGTERM, stop)
    print(f"mvds explore: serving the design explorer at {url} (Ctrl+C to stop; at most "
          f"{s.max_sessions} sessions and {s.max_workers} worker processes, sessions end "
          f"after {s.idle_timeout / 60:g} min unused; maps by name from "
          f"{s.data_dir if s.data_dir is not None else 'nowhere (no --data-dir)'})",
          flush=True)
    if show:
        import webbrowser

        server.io_loop.add_callback(lambda: webbrowser.open(url))
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        for ex in list(_LIVE):
            ex.close()
        for w in list(_WORKERS):
            w.stop()
        server.stop()
        if terminated:  # workers ended, files removed: skip the interpreter's slow teardown
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(0)
