"""The figures and files of the report's cases, drawn in forked processes while it computes.

``hydrofem reproduce`` runs four cases one after the other (water and air, each 2D and with
axial flow); each case's files (its ring-down, spectrum and close-up PNGs, ``results.nc``,
``summary.json``, ``summary.md``; :func:`hydrofem.report.figures.write_results`) depend on
that case alone (and on its axial run, drawn into its figures). :class:`CaseFiles` writes
them while this process computes the next case, so that matplotlib (CPU-bound: ~0.1-0.4 s a
figure) and the netCDF writes run on the second core.

How: a file server process is forked when :class:`CaseFiles` is entered (before any case is
computed); it imports matplotlib and xarray's netCDF writer at once, on the core this process
does not use yet. Each submitted case is pickled to it once (a few MB, ~2 ms) and cut into
units (:data:`UNITS`: per x0, and the data files); the server writes each unit in a process
forked from itself, which inherits those imports, and starts the next unit as soon as one is
done, without waiting for this process. At most one unit at a time while this process
computes (it keeps a core of its own: it is the critical path), :data:`FIGURE_WORKERS` in
:meth:`CaseFiles.finish`, the longest first. Where fork is not available (not Linux, or
NGSolve loaded: :func:`hydrofem.parallel.pool_context`) or ``workers=0``, the files are
written in this process.
"""

from __future__ import annotations

import os
import pickle
import sys
import traceback
from multiprocessing.connection import wait
from pathlib import Path

__all__ = ["ALL_PARTS", "FIGURE_WORKERS", "UNITS", "CaseFiles"]

#: Processes that write the report's case files at a time (the target machine has 2 cores).
FIGURE_WORKERS = 2


#: The units a case's files are written in, one process each: per x0 its spectrum and
#: close-up figures (they share the spectra of that x0), per x0 its ring-downs, and the data
#: files. Their rough cost in s on the target machine (a paper case; ~1.6x with an overlay)
#: orders the units left in :meth:`CaseFiles.finish`, the longest first.
UNITS = {("spectrum", "closeup"): 0.4, ("ringdown",): 0.15, ("data",): 0.25}
#: Every file of a case: its figures of every x0 (:data:`~hydrofem.report.figures.FIGURE_KINDS`)
#: and its data files (``"data"``: results.nc and the summaries).
ALL_PARTS = ("ringdown", "spectrum", "closeup", "data")


def _write_case(results, directory: Path, prefix: str, part=ALL_PARTS, overlay=None,
                positions=None) -> list[str]:
    """The files of one case (figures without the Gamma table) named in ``part`` (a subset of
    :data:`ALL_PARTS`), its figures at ``positions`` (default every x0) with ``overlay``
    drawn in (:func:`~hydrofem.report.figures.write_figures`); their names."""
    from .figures import FIGURE_KINDS, write_data_files, write_figures

    kinds = tuple(k for k in FIGURE_KINDS if k in part)
    names = write_figures(results, directory, prefix, gamma_figure=False, kinds=kinds,
                          overlay=overlay, positions=positions) if kinds else []
    return names + (write_data_files(results, directory, prefix) if "data" in part else [])


def _in_order(results, prefix: str, names: list[str]) -> list[str]:
    """The names the parts of a case wrote, in the order :func:`write_results` writes them."""
    from .figures import FIGURE_KINDS, data_file_names

    order = [f"{prefix}{kind}_x0-{x0:g}.png" for x0 in results.x0 for kind in FIGURE_KINDS]
    order += data_file_names(prefix)
    rank = {name: i for i, name in enumerate(order)}
    return sorted(names, key=lambda n: rank.get(n, len(order)))


def _units(results, part: tuple[str, ...], overlay) -> list[tuple[tuple, object, tuple, float]]:
    """(part, overlay, positions, cost) of every unit (:data:`UNITS`) of ``part``."""
    out = []
    for unit, cost in UNITS.items():
        sub = tuple(p for p in part if p in unit)
        if not sub:
            continue
        if unit == ("data",):
            out.append((sub, None, None, cost))
        else:
            factor = 1.0 if overlay is None else 1.6
            out += [(sub, overlay, (x0,), cost * factor) for x0 in results.x0]
    return out


def _validated_part(part) -> tuple[str, ...]:
    part = ALL_PARTS if part is None else tuple(part)
    unknown = sorted(set(part) - set(ALL_PARTS))
    if unknown or not part:
        raise ValueError(f"part must be a non-empty subset of {ALL_PARTS}, got {list(part)}")
    return tuple(p for p in ALL_PARTS if p in part)


class CaseFiles:
    """Write cases' files into ``directory`` in forked processes (see the module).

    Use as a context manager: on leaving it with an exception the server and the processes
    still running are stopped (the caller's atomic output directory is then discarded anyway).

    Parameters
    ----------
    directory : pathlib.Path
        An existing directory (the caller makes the write atomic).
    workers : int
        At most this many processes at a time (default :data:`FIGURE_WORKERS`); 0: every case
        in this process. While the caller still computes (before :meth:`finish`) one fewer
        (at least one), so that the caller keeps a core of its own: it is the critical path.
        Each case is written in units (:data:`UNITS`: per x0, and its data files), one
        process each; those left for :meth:`finish` go the longest first, so that the last
        case's files do not run on one core.
    """

    def __init__(self, directory, workers: int | None = None):
        self.directory = Path(directory)
        self.workers = FIGURE_WORKERS if workers is None else int(workers)
        if self.workers < 0:
            raise ValueError(f"workers must be >= 0, got {workers!r}")
        self._names: dict[str, list[str]] = {}  # key -> names so far (submission order)
        self._results: dict[str, object] = {}  # key -> its results (for the order of names)
        self._taken: dict[str, set] = {}  # key -> the parts submitted
        self._sent: dict[int, int] = {}  # id(results) -> its number at the server
        self._kept: list = []  # the results sent (their ids stay valid)
        self._units = 0  # units submitted to the server and not yet reported
        self._server = None  # (process, connection to it, connection from it)
        #: (key, pid, units running at the server when it started, finishing) per unit
        self.writers: list[tuple[str, int, int, bool]] = []

    def __enter__(self) -> CaseFiles:
        from ..parallel import pool_context

        context = pool_context()
        if self.workers > 0 and context.get_start_method() == "fork":
            to_server, jobs = context.Pipe(duplex=False)
            replies, from_server = context.Pipe(duplex=False)
            proc = context.Process(target=_serve, args=(to_server, from_server, self.directory,
                                                        max(self.workers - 1, 1)),
                                   name="hydrofem-files", daemon=True)
            proc.start()
            to_server.close()
            from_server.close()
            self._server = (proc, jobs, replies)
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._server is None:
            return
        proc, jobs, replies = self._server
        self._server = None
        if exc_type is not None:
            proc.terminate()  # its unit processes are stopped with it (see _serve)
        else:
            _send(jobs, ("stop",))
        proc.join()
        jobs.close()
        replies.close()

    def submit(self, key: str, results, *, part=None, overlay=None) -> None:
        """Write files of one case (``results``), their names prefixed ``"<key>_"``.

        ``part``: which of them (a subset of :data:`ALL_PARTS`, default all); a case may be
        submitted again for parts it has not submitted yet (e.g. its data files as soon as it
        is computed, its figures once the ``overlay`` they compare with is). ``overlay``: the
        Results drawn dashed into its figures (:func:`~hydrofem.report.figures.write_figures`).
        """
        part = _validated_part(part)
        twice = self._taken.setdefault(key, set()) & set(part)
        if twice:
            raise ValueError(f"case {key!r}: its files {sorted(twice)} were submitted twice")
        self._taken[key] |= set(part)
        self._names.setdefault(key, [])
        self._results.setdefault(key, results)
        units = _units(results, part, overlay)
        if self._server is None:
            for sub, lay, positions, _ in units:
                self._names[key] += _write_case(results, self.directory, f"{key}_", sub, lay,
                                                positions)
            return
        jobs = self._server[1]
        refs = [self._reference(jobs, r) for r in (results, overlay)]
        for sub, lay, positions, cost in units:
            _send(jobs, ("unit", key, refs[0], sub, None if lay is None else refs[1],
                         positions, cost))
            self._units += 1
        self._collect(block=False)

    def finish(self) -> dict[str, list[str]]:
        """Wait for every case; {key: file names} in the order submitted.

        Raises
        ------
        Exception
            The first failure of a case (its own exception, or RuntimeError with its message).
        """
        if self._server is not None:
            _send(self._server[1], ("finish", self.workers))
            while self._units:
                self._collect(block=True)
        return {key: _in_order(self._results[key], f"{key}_", names)
                for key, names in self._names.items()}

    # ----------------------------------------------------------------------------------------
    def _reference(self, jobs, results):
        """The server's number of ``results`` (sent to it the first time), None for None."""
        if results is None:
            return None
        if id(results) not in self._sent:
            self._sent[id(results)] = len(self._sent)
            self._kept.append(results)
            _send(jobs, ("results", self._sent[id(results)],
                         pickle.dumps(results, protocol=pickle.HIGHEST_PROTOCOL)))
        return self._sent[id(results)]

    def _collect(self, block: bool) -> None:
        """Read the server's reports (wait for one if ``block``); raise the first failure."""
        replies = self._server[2]
        while self._units and (block or replies.poll()):
            block = False
            try:
                status, key, value, stats = replies.recv()
            except EOFError:
                raise RuntimeError("the case-file server stopped unexpectedly") from None
            if status == "fatal":
                raise RuntimeError(f"the case-file server failed: {value}")
            self._units -= 1
            if status != "ok":
                if isinstance(value, BaseException):
                    raise value
                raise RuntimeError(f"the files of {key} failed: {value}")
            self._names[key] += value
            self.writers.append((key, *stats))


def _send(conn, message) -> None:
    conn.send_bytes(pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))


# --------------------------------------------------------------------------------------------
# the server (a forked process) and its unit processes
# --------------------------------------------------------------------------------------------
def _serve(jobs, replies, directory: Path, slots: int) -> None:
    """Receive results and units from ``jobs``; write each unit in a process forked from here
    (at most ``slots`` at a time, FIFO; after "finish" the given number, the longest first);
    relay each unit's report to ``replies``; return on "stop"."""
    import multiprocessing
    import signal

    context = multiprocessing.get_context("fork")
    running: dict = {}  # connection from a unit process -> (key, pid)
    try:
        # xarray's netCDF writer asks whether a dask.distributed Client schedules the write
        # (to choose its lock) by importing dask.distributed: ~0.3 s of CPU, here where no
        # Dask can run. Unless the parent had it loaded, that import fails at once (the lock is
        # then the one xarray takes without a Client, as before).
        sys.modules.setdefault("distributed", None)
        _warm_up()
        signal.signal(signal.SIGTERM, lambda *_: _stop(running, exit_code=1))
        results: dict[int, object] = {}
        pending: list[tuple] = []
        finishing, stopping = False, False
        while not (stopping and not pending and not running):
            ready = wait([*([] if stopping else [jobs]), *running])
            for conn in ready:
                if conn is not jobs:
                    key, pid = running.pop(conn)
                    try:
                        message = conn.recv()
                    except EOFError:
                        message = None
                    conn.close()
                    status = os.waitpid(pid, 0)[1]
                    if message is None:
                        message = ("error", key, f"the process exited with status {status}",
                                   None)
                    replies.send(message)
                    continue
                try:
                    message = pickle.loads(jobs.recv_bytes())
                except EOFError:
                    stopping = True  # the caller is gone
                    pending.clear()
                    continue
                if message[0] == "results":
                    results[message[1]] = pickle.loads(message[2])
                elif message[0] == "unit":
                    _, key, ref, part, overlay, positions, cost = message
                    pending.append((key, results[ref], part,
                                    None if overlay is None else results[overlay], positions,
                                    cost))
                elif message[0] == "finish":
                    finishing, slots = True, max(int(message[1]), 1)
                elif message[0] == "stop":
                    stopping = True
            if finishing:  # what is left: the longest first (stable: in order otherwise)
                pending.sort(key=lambda unit: -unit[-1])
            while pending and len(running) < slots:
                key, res, part, overlay, positions, _ = pending.pop(0)
                receive, send = context.Pipe(duplex=False)
                stats = (len(running) + 1, finishing)
                pid = os.fork()  # the server is daemonic: no multiprocessing.Process here
                if pid == 0:
                    code = 1
                    try:
                        receive.close()
                        jobs.close()
                        replies.close()
                        _unit(send, res, directory, key, part, overlay, positions, stats)
                        code = 0
                    finally:
                        os._exit(code)
                send.close()
                running[receive] = (key, pid)
    except BaseException:  # noqa: BLE001 - reported to the caller, which raises it
        _stop(running)
        replies.send(("fatal", None, traceback.format_exc(), None))


def _warm_up() -> None:
    """Pay once, here, what every unit process would pay on its first figure and netCDF file
    (and inherits instead): the imports of matplotlib, xarray, h5netcdf and of what xarray
    probes on its first variable, the fonts, the mathtext parser and a PNG encoder."""
    import io
    import tempfile

    import numpy as np
    import xarray as xr

    from .. import plotting
    from ..io import save_dataset

    fig = plotting.plot_closeup(np.array([1e6, 2e6]), {
        plotting.floor_gap_label(1e-6): (np.array([1e-21, 2e-21]), "C0", "markers")},
        title="$x_0$ = 0.5")
    fig.savefig(io.BytesIO(), dpi=plotting.DPI, format="png",
                pil_kwargs={"compress_level": plotting.PNG_COMPRESSION})
    with tempfile.TemporaryDirectory(prefix="hydrofem-warm-") as tmp:
        save_dataset(xr.Dataset({"a": ("x", np.zeros(2))}, coords={"x": [0.0, 1.0]},
                                attrs={"b": "c"}), Path(tmp) / "warm.nc")


def _stop(running: dict, exit_code: int | None = None) -> None:
    """Stop the unit processes still running (and this process, with ``exit_code``)."""
    import signal

    for _, pid in running.values():
        try:
            os.kill(pid, signal.SIGTERM)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
    if exit_code is not None:
        os._exit(exit_code)


def _unit(conn, results, directory: Path, key: str, part, overlay, positions, stats) -> None:
    """One unit's files, in a process forked from the server; sends ("ok", key, names, stats)
    or ("error", key, exception, stats)."""
    stats = (os.getpid(), *stats)
    try:
        conn.send(("ok", key, _write_case(results, directory, f"{key}_", part, overlay,
                                          positions), stats))
    except BaseException as exc:  # noqa: BLE001 - reported to the caller, which raises it
        try:
            conn.send(("error", key, exc, stats))
        except Exception:  # noqa: BLE001 - an exception that does not pickle: its text
            conn.send(("error", key, traceback.format_exc(), stats))
    finally:
        conn.close()
