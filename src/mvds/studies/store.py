"""Resumable studies: the simulated searches of a study kept in the map stores (issue 23).

A study (``mvds design``, ``mvds sensitivity``, ``mvds uncertainty``) runs its simulated
searches through :func:`mvds.studies.evaluate.evaluate`, which runs each batch of designs as a
:class:`mvds.sweep.MapRun`. Given a :class:`SearchStore`, every batch runs into a chunked,
checksummed Zarr store of its own under the store's folder, named by the batch's fingerprint
(:meth:`mvds.sweep.MapRun.fingerprint`: a hash of everything that determines its results, the
base design, every point's design and drive, the friction and contact models, the horizon,
the tolerance and the mvds version).

The studies are seeded, so a run again with the same spec and options makes the same batches
in the same order. With ``--resume`` each batch finds its store and :meth:`MapRun.run`
verifies the chunks marked done (present, checksum, seal, complete) and computes only the
rest: a study killed at any point (``kill -9``) and resumed gives the results of an
uninterrupted run, bit for bit, without repeating a finished chunk. A store whose metadata a
kill cut short (created, not complete) is removed and its batch starts afresh.

The stores stay in ``DIR/searches`` after the run (a resume of a finished study recomputes
nothing); remove the folder to reclaim the space.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil

from ..errors import RunError
from ..parameters import ParameterError

__all__ = ["FOLDER", "STUDY_FILE", "SearchStore", "study_identity"]

#: The sub-folder of ``--out`` that holds a study's search stores.
FOLDER = "searches"
#: The study a folder of searches belongs to (:func:`study_identity`).
STUDY_FILE = "study.json"
#: Options that do not change a study's results (where and how it runs, how it reports).
_NOT_THE_STUDY = frozenset({"out", "resume", "workers", "scheduler", "json", "func", "chunk",
                            "progress", "max_evaluations"})


def study_identity(args) -> dict:
    """What identifies a study command's run: the command, the SHA-256 of its spec file and
    of its --config file, and its other options (not where or how it runs).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.

    Returns
    -------
    dict
        JSON-ready.
    """
    import hashlib

    out = {"command": getattr(args, "command", None)}
    for key in ("spec", "config"):
        f = getattr(args, key, None)
        if f is not None:
            try:
                out[key] = hashlib.sha256(pathlib.Path(f).read_bytes()).hexdigest()
            except OSError:
                out[key] = str(f)
    for key, value in sorted(vars(args).items()):
        if key in _NOT_THE_STUDY or key in out:
            continue
        try:
            json.dumps(value)
        except (TypeError, ValueError):
            continue
        out[key] = value
    return out


class SearchStore:
    """A folder of content-addressed map stores, one per batch of searches.

    Parameters
    ----------
    root : str or os.PathLike
        The folder (created at the first batch).
    study : dict, optional
        What identifies the study (:func:`study_identity`), written to ``study.json`` with
        the first batch.

    Attributes
    ----------
    reused : int
        Searches taken from the stores as they were (finished before a resume).
    computed : int
        Searches computed by this process.
    batches : int
        Batches run through the store.
    """

    def __init__(self, root, study: dict | None = None):
        self.root = pathlib.Path(os.fspath(root))
        self.study = study
        self.reused = 0
        self.computed = 0
        self.batches = 0

    @classmethod
    def for_output(cls, out, resume: bool, quantity: str = "critical_deviation",
                   study: dict | None = None):
        """The store of a study command's ``--out DIR`` (``DIR/searches``), checked before
        any work.

        Parameters
        ----------
        out : str or None
            ``--out``.
        resume : bool
            ``--resume``: continue the run whose searches ``DIR/searches`` holds.
        quantity : str
            The study's output quantity; only the simulated ``critical_deviation`` stores
            its searches.
        study : dict, optional
            What identifies the study (:func:`study_identity`: the command, its spec file's
            digest and its options), kept in ``DIR/searches/study.json``: ``--resume`` into
            the searches of another study is refused (its batch stores could not mix up the
            numbers, but its outputs would be overwritten).

        Returns
        -------
        SearchStore or None
            None when nothing is stored (no ``--out``, or an analytic quantity).

        Raises
        ------
        ParameterError
            ``--resume`` without ``--out`` or for an analytic quantity; ``DIR/searches``
            already there without ``--resume``, or not a folder.
        """
        if resume and out is None:
            raise ParameterError("--resume needs --out DIR: the folder of the run to continue "
                                 f"(its searches are stored in DIR/{FOLDER})")
        if quantity != "critical_deviation":
            if resume:
                raise ParameterError(f"--resume is for simulated studies (quantity "
                                     f"critical_deviation); {quantity!r} is a closed form, "
                                     "nothing is stored: run it again")
            return None
        if out is None:
            return None
        root = pathlib.Path(os.fspath(out)) / FOLDER
        if root.is_symlink() or (root.exists() and not root.is_dir()):
            raise ParameterError(f"--out: {str(root)!r} is not a folder of search stores "
                                 "(a file or a link); remove it or choose another --out")
        if not resume and root.is_dir() and any(root.iterdir()):
            raise ParameterError(f"--out {str(out)!r} holds the searches of an earlier run "
                                 f"({str(root)!r}): use --resume to continue it, or choose "
                                 "another folder")
        store = cls(root, study)
        if resume and study is not None:
            store._check_study(out)
        return store

    def _check_study(self, out) -> None:
        """Refuse ``--resume`` into the searches of another study (``study.json``)."""
        f = self.root / STUDY_FILE
        if not f.is_file():
            return  # an earlier run killed before its first batch, or an older mvds
        try:
            kept = json.loads(f.read_text())
        except (OSError, ValueError):
            return
        if not isinstance(kept, dict):
            return
        diff = sorted(k for k in set(kept) | set(self.study)
                      if kept.get(k) != self.study.get(k))
        if diff:
            raise ParameterError(f"--resume: --out {str(out)!r} holds the searches of another "
                                 f"study ({', '.join(diff)} differ); run the same command to "
                                 "continue it, or choose another --out")

    def path(self, run) -> pathlib.Path:
        """The store of one batch.

        Parameters
        ----------
        run : mvds.sweep.MapRun
            The batch.

        Returns
        -------
        pathlib.Path
            ``root / <the first 32 hex digits of the batch's fingerprint>``.
        """
        return self.root / run.fingerprint()[:32]

    def run(self, run, **kw):
        """Run the batch ``run`` into its store, reusing every finished chunk.

        Parameters
        ----------
        run : mvds.sweep.MapRun
        **kw
            Passed to :meth:`mvds.sweep.MapRun.run` (workers, scheduler, chunk, progress).

        Returns
        -------
        xarray.Dataset
            As :meth:`mvds.sweep.MapRun.run`; ``attrs["points_reused"]`` the searches taken
            from the store.
        """
        path = self.path(run)
        self._clear_unfinished(path, run)
        self.root.mkdir(parents=True, exist_ok=True)
        if self.study is not None and not (self.root / STUDY_FILE).exists():
            from ..files import save_text

            save_text(self.root / STUDY_FILE, json.dumps(self.study, indent=1, sort_keys=True))
        ds = run.run(store=path, resume=True, **kw)
        reused = int(ds.attrs.get("points_reused", 0))
        self.reused += reused
        self.computed += len(run.points) - reused
        self.batches += 1
        return ds

    @staticmethod
    def _clear_unfinished(path: pathlib.Path, run) -> None:
        """Remove a batch store whose creation a kill cut short (no settings or arrays yet):
        nothing in it is finished. Damaged chunks of a complete store are
        :meth:`mvds.sweep.MapRun.run`'s (verified and recomputed)."""
        if not os.path.lexists(path):
            return
        if path.is_symlink() or not path.is_dir():
            raise RunError(f"search store {str(path)!r} is not a folder (a file or a link); "
                           "remove it and run again")
        import zarr

        try:
            g = zarr.open_group(str(path), mode="r")
            ok = (g.attrs.get("fingerprint") == run.fingerprint()
                  and all(name in g for name in (*run.quantity.names, "done", "seal")))
        except Exception:  # metadata missing or cut short: the store was never complete
            ok = False
        if not ok:
            shutil.rmtree(path)
