"""The figures and files of the report's cases, drawn in forked processes while it computes.

``hydrofem reproduce`` runs four cases one after the other (water and air, each 2D and with
axial flow); each case's files (its ring-down, spectrum and close-up PNGs, ``results.nc``,
``summary.json``, ``summary.md``; :func:`hydrofem.report.figures.write_results`) depend on
that case alone. :class:`CaseFiles` writes them in a process forked as soon as the case is
computed, so that matplotlib (CPU-bound: ~0.1-0.4 s a figure) and the netCDF writes run on
the second core while this process computes the next case; at most :data:`FIGURE_WORKERS`
such processes at a time. A forked process inherits the case's
:class:`~hydrofem.Results` (nothing is pickled but the list of file names it wrote). Where
fork is not available (not Linux, or NGSolve loaded: :func:`hydrofem.parallel.pool_context`)
the files are written in this process.
"""

from __future__ import annotations

import sys
import traceback
from multiprocessing.connection import wait
from pathlib import Path

__all__ = ["FIGURE_WORKERS", "CaseFiles"]

#: Processes that write the report's case files at a time (the target machine has 2 cores).
FIGURE_WORKERS = 2


#: The two halves of a case's files when it is written by two processes (:meth:`CaseFiles.finish`
#: with a slot to spare): the spectrum and close-up figures, and the ring-downs with the data
#: files (each ~half the time of the case: the spectrum ~0.5 s a figure, ring-down ~0.35 s,
#: close-up ~0.25 s, results.nc ~0.2 s).
PARTS = (("spectrum", "closeup"), ("ringdown", "data"))


def _write_case(results, directory: Path, prefix: str, part=None) -> list[str]:
    """The files of one case (figures without the Gamma table), all or those of one of
    :data:`PARTS`; their names."""
    from .figures import FIGURE_KINDS, write_data_files, write_figures, write_results

    if part is None:
        return write_results(results, directory, prefix, gamma_figure=False)
    names = write_figures(results, directory, prefix, gamma_figure=False,
                          kinds=tuple(k for k in FIGURE_KINDS if k in part))
    return names + (write_data_files(results, directory, prefix) if "data" in part else [])


def _in_order(results, prefix: str, names: list[str]) -> list[str]:
    """The names the parts of a case wrote, in the order :func:`write_results` writes them."""
    from .figures import FIGURE_KINDS, data_file_names

    order = [f"{prefix}{kind}_x0-{x0:g}.png" for x0 in results.x0 for kind in FIGURE_KINDS]
    order += data_file_names(prefix)
    rank = {name: i for i, name in enumerate(order)}
    return sorted(names, key=lambda n: rank.get(n, len(order)))


class CaseFiles:
    """Write cases' files into ``directory``, each in a forked process (see the module).

    Use as a context manager: on leaving it with an exception the processes still running are
    stopped (the caller's atomic output directory is then discarded anyway).

    Parameters
    ----------
    directory : pathlib.Path
        An existing directory (the caller makes the write atomic).
    workers : int
        At most this many processes at a time (default :data:`FIGURE_WORKERS`); 0: every case
        in this process. While the caller still computes (before :meth:`finish`) one fewer
        (at least one), so that the caller keeps a core of its own: it is the critical path.
        In :meth:`finish`, a case left alone with a slot to spare is written by two processes
        (:data:`PARTS`), so that the last case's files do not run on one core.
    """

    def __init__(self, directory, workers: int | None = None):
        self.directory = Path(directory)
        self.workers = FIGURE_WORKERS if workers is None else int(workers)
        if self.workers < 0:
            raise ValueError(f"workers must be >= 0, got {workers!r}")
        self._names: dict[str, list[str]] = {}
        self._pending: list[tuple[str, object, tuple | None]] = []  # (key, results, part)
        self._running: dict = {}  # connection -> (key, process)
        self._parts: dict[str, list] = {}  # key -> [results, parts to come, names so far]
        self._finishing = False

    def __enter__(self) -> CaseFiles:
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            for conn, (_, proc) in list(self._running.items()):
                proc.terminate()
                proc.join()
                conn.close()
            self._running.clear()

    def submit(self, key: str, results) -> None:
        """Write the files of one case (``results``), its names prefixed ``"<key>_"``."""
        if key in self._names or any(k == key for k, *_ in self._pending):
            raise ValueError(f"case {key!r} was submitted twice")
        self._pending.append((key, results, None))
        self._names[key] = []  # keeps the submission order
        self._start()

    def finish(self) -> dict[str, list[str]]:
        """Wait for every case; {key: file names} in the order submitted.

        Raises
        ------
        Exception
            The first failure of a case (its own exception, or RuntimeError with its message).
        """
        self._finishing = True
        while self._pending or self._running:
            self._start()
            if self._running:
                self._collect(wait(list(self._running)))
        return dict(self._names)

    # ----------------------------------------------------------------------------------------
    def _start(self) -> None:
        from ..parallel import pool_context

        if self._running:  # reap the processes that are done (their slots are free)
            self._collect(wait(list(self._running), timeout=0))
        context = pool_context()
        forked = self.workers > 0 and context.get_start_method() == "fork"
        if self._pending and forked:
            from .. import plotting  # noqa: F401 - imported once here, inherited by the workers
        slots = max(self.workers - (0 if self._finishing else 1), 1)
        while self._pending and len(self._running) < slots:
            key, results, part = self._pending.pop(0)
            if not forked:
                self._names[key] = _write_case(results, self.directory, f"{key}_")
                continue
            if (part is None and self._finishing and not self._pending
                    and slots - len(self._running) >= len(PARTS)):
                self._parts[key] = [results, len(PARTS), []]
                self._pending += [(key, results, p) for p in PARTS]
                continue
            receive, send = context.Pipe(duplex=False)
            proc = context.Process(target=_child,
                                   args=(send, results, self.directory, key, part),
                                   name=f"hydrofem-files-{key}", daemon=True)
            proc.start()
            send.close()
            self._running[receive] = (key, proc)

    def _collect(self, ready) -> None:
        for conn in ready:
            key, proc = self._running.pop(conn)
            try:
                status, value = conn.recv()
            except EOFError:
                status, value = "error", f"the process exited with code {proc.exitcode}"
            finally:
                conn.close()
                proc.join()
            if status != "ok":
                if isinstance(value, BaseException):
                    raise value
                raise RuntimeError(f"the files of {key} failed: {value}")
            if key not in self._parts:
                self._names[key] = value
                continue
            parts = self._parts[key]
            parts[1] -= 1
            parts[2] += value
            if parts[1] == 0:
                self._names[key] = _in_order(parts[0], f"{key}_", parts[2])


def _child(conn, results, directory: Path, key: str, part=None) -> None:
    """One case's files, in a forked process; sends ("ok", names) or ("error", exception)."""
    # xarray's netCDF writer asks whether a dask.distributed Client schedules the write (to
    # choose its lock) by importing dask.distributed: ~0.3 s of CPU, here where no Dask can
    # run. Unless the parent had it loaded, that import fails at once (the lock is then the
    # one xarray takes without a Client, as before).
    sys.modules.setdefault("distributed", None)
    try:
        conn.send(("ok", _write_case(results, directory, f"{key}_", part)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        try:
            conn.send(("error", exc))
        except Exception:  # noqa: BLE001 - an exception that does not pickle: its text
            conn.send(("error", traceback.format_exc()))
    finally:
        conn.close()
