"""The figures and files of the report's cases, drawn in forked processes while it computes.

``hydrofem reproduce`` runs four cases one after the other (water and air, each 2D and with
axial flow); each case's files (its ring-down, spectrum and close-up PNGs, ``results.nc``,
``summary.json``, ``summary.md``; :func:`hydrofem.report.figures.write_results`) depend on
that case alone (and on its axial run, drawn into its figures). :class:`CaseFiles` writes
them while this process computes the next case, so that matplotlib (CPU-bound: ~0.1-0.4 s a
figure) and the netCDF writes run on the second core.

How: a file server process is forked when :class:`CaseFiles` is entered (before any case is
computed); it imports matplotlib and xarray's netCDF writer and draws a first figure at once,
on the core this process does not use yet. Each submitted case is pickled to it once (through
a file: a few MB, ~2 ms) and cut into units (:data:`UNITS`: per x0, and the data files),
which the server writes one after the other as they come, without waiting for this process
(one unit at a time while this process computes: it keeps a core of its own, it is the
critical path). What a unit computes or parses stays in the server for the next: the spectra
of a case's views, the mathtext of the tick labels. In :meth:`CaseFiles.finish` the units
left are shared out, the longest first, between the server and helpers forked from it
(:data:`FIGURE_WORKERS` processes in all). Where fork is not available (not Linux, or NGSolve
loaded: :func:`hydrofem.utils.parallel.pool_context`) or ``workers=0``, the files are written in
this process.
"""

from __future__ import annotations

import gc
import os
import pickle
import shutil
import sys
import tempfile
import traceback
from pathlib import Path

__all__ = ["ALL_PARTS", "FIGURE_WORKERS", "UNITS", "CaseFiles"]

#: Processes that write the report's case files at a time (the target machine has 2 cores).
FIGURE_WORKERS = 2


#: The units a case's files are written in: per x0 its spectrum, its close-up and its
#: ring-down figure, and the data files. Their rough cost in s on the target machine (a paper
#: case, measured in a warm server; x :data:`OVERLAY_COST` with an overlay) shares out the
#: units left in :meth:`CaseFiles.finish`, the longest first.
UNITS = {"spectrum": 0.15, "closeup": 0.11, "ringdown": 0.1, "data": 0.05}
#: Cost factor of a figure unit with an overlay (twice the FEM curves).
OVERLAY_COST = 1.3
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
        if unit not in part:
            continue
        if unit == "data":
            out.append(((unit,), None, None, cost))
        else:
            factor = 1.0 if overlay is None else OVERLAY_COST
            out += [((unit,), overlay, (x0,), cost * factor) for x0 in results.x0]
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
        Processes that write in :meth:`finish` (default :data:`FIGURE_WORKERS`: the server
        and a helper); 0: every case in this process. While the caller still computes, one
        (the server), so that the caller keeps a core of its own: it is the critical path.
        Each case is written in units (:data:`UNITS`: per x0, and its data files); those
        left for :meth:`finish` are shared out between the processes, the longest first, so
        that the last case's files do not run on one core.
    """

    def __init__(self, directory, workers: int | None = None):
        self.directory = Path(directory)
        self.workers = FIGURE_WORKERS if workers is None else int(workers)
        if self.workers < 0:
            raise ValueError(f"workers must be >= 0, got {workers!r}")
        self._names: dict[str, list[str]] = {}  # key -> names so far (submission order)
        self._results: dict[str, object] = {}  # key -> its results (for the order of names)
        self._taken: dict[str, set] = {}  # key -> the parts submitted
        self._sent: dict[int, tuple] = {}  # id(results) -> (its number at the server, it)
        self._units = 0  # units submitted to the server and not yet reported
        self._server = None  # (process, connection to it, connection from it)
        self._spool = None  # the directory of the pickled results on their way to the server
        #: (key, pid, processes writing units at the time, in finish) per unit written
        self.writers: list[tuple[str, int, int, bool]] = []

    def __enter__(self) -> CaseFiles:
        from ..utils.parallel import pool_context

        context = pool_context()
        if self.workers > 0 and context.get_start_method() == "fork":
            _preload()
            to_server, jobs = context.Pipe(duplex=False)
            replies, from_server = context.Pipe(duplex=False)
            proc = context.Process(target=_serve, args=(to_server, from_server, self.directory),
                                   name="hydrofem-files", daemon=True)
            # the server's garbage collections skip what it inherits (the imported modules:
            # half or more of its collection time; their memory pages stay shared); this
            # process collects as before
            gc.freeze()
            try:
                proc.start()
            finally:
                gc.unfreeze()
            to_server.close()
            from_server.close()
            self._server = (proc, jobs, replies)
            self._spool = Path(tempfile.mkdtemp(prefix="hydrofem-cases-"))
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._server is None:
            return
        proc, jobs, replies = self._server
        self._server = None
        if exc_type is not None or not proc.is_alive():
            proc.terminate()  # its helpers are stopped with it (see _serve)
        else:
            try:
                _send(jobs, ("stop",))
            except RuntimeError:  # it stopped meanwhile: nothing left to stop
                proc.terminate()
        proc.join()
        jobs.close()
        replies.close()
        shutil.rmtree(self._spool, ignore_errors=True)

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
        if id(results) not in self._sent:  # kept with its number: the id stays valid
            ref = len(self._sent)
            self._sent[id(results)] = (ref, results)
            # through a file: the pipe would block this process while the server draws
            path = self._spool / f"{ref}.pickle"
            with open(path, "wb") as file:
                pickle.dump(results, file, protocol=pickle.HIGHEST_PROTOCOL)
            _send(jobs, ("results", ref, str(path)))
        return self._sent[id(results)][0]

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
    try:
        conn.send_bytes(pickle.dumps(message, protocol=pickle.HIGHEST_PROTOCOL))
    except OSError as exc:  # BrokenPipeError: the server is gone
        raise RuntimeError(f"the case-file server stopped unexpectedly ({exc})") from None


# --------------------------------------------------------------------------------------------
# the server (a forked process) and its helpers
# --------------------------------------------------------------------------------------------
def _serve(jobs, replies, directory: Path) -> None:
    """Receive results and units from ``jobs`` and write the units here, one after the other
    (what they compute and parse stays for the next: the spectra of a case's views, the
    mathtext of the tick labels); on ("finish", n) the units left are shared out, the longest
    first, between this process and n - 1 helpers forked from it. Every unit's report goes to
    ``replies``; returns on "stop" (or when the caller is gone)."""
    import signal

    helpers: list[int] = []
    signal.signal(signal.SIGTERM, lambda *_: _stop(helpers, exit_code=1))
    try:
        # xarray's netCDF writer asks whether a dask.distributed Client schedules the write
        # (to choose its lock) by importing dask.distributed: ~0.3 s of CPU, here where no
        # Dask can run. Unless the parent had it loaded, that import fails at once (the lock is
        # then the one xarray takes without a Client, as before).
        sys.modules.setdefault("distributed", None)
        _warm_up()
        results: dict[int, object] = {}
        pending: list[tuple] = []
        while True:
            if pending and not jobs.poll():
                replies.send(_run_unit(directory, pending.pop(0), concurrent=1,
                                       finishing=False))
                continue
            try:
                message = pickle.loads(jobs.recv_bytes())
            except EOFError:
                return  # the caller is gone
            if message[0] == "results":
                with open(message[2], "rb") as file:
                    results[message[1]] = pickle.load(file)
                os.unlink(message[2])
            elif message[0] == "unit":
                _, key, ref, part, overlay, positions, cost = message
                pending.append((key, results[ref], part,
                                None if overlay is None else results[overlay], positions, cost))
            elif message[0] == "finish":
                _share_out(directory, pending, max(int(message[1]), 1), replies, helpers)
                pending = []
            elif message[0] == "stop":
                return
    except BaseException:  # noqa: BLE001 - reported to the caller, which raises it
        _stop(helpers)
        replies.send(("fatal", None, traceback.format_exc(), None))


def _share_out(directory: Path, pending: list, processes: int, replies, helpers: list) -> None:
    """Write ``pending`` with ``processes`` processes (this one and helpers forked from it):
    the longest unit first to the least loaded; the helpers' reports relayed to ``replies``."""
    shares: list[list] = [[] for _ in range(min(processes, len(pending)) or 1)]
    loads = [0.0] * len(shares)
    for unit in sorted(pending, key=lambda u: -u[-1]):
        i = loads.index(min(loads))
        shares[i].append(unit)
        loads[i] += unit[-1]
    concurrent = len(shares)
    pipes = []
    for share in shares[1:]:
        receive, send = os.pipe()
        pid = os.fork()  # the server is daemonic: no multiprocessing.Process here
        if pid == 0:
            code = 1
            try:
                os.close(receive)
                with os.fdopen(send, "wb") as out:
                    for unit in share:
                        pickle.dump(_run_unit(directory, unit, concurrent, True), out)
                code = 0
            finally:
                os._exit(code)
        os.close(send)
        helpers.append(pid)
        pipes.append((pid, receive))
    for unit in shares[0]:
        replies.send(_run_unit(directory, unit, concurrent, True))
    for pid, receive in pipes:
        with os.fdopen(receive, "rb") as reports:
            while True:
                try:
                    message = pickle.load(reports)
                except EOFError:
                    break
                replies.send(message)
            status = os.waitpid(pid, 0)[1]
            helpers.remove(pid)
        if status != 0:
            replies.send(("error", "a helper", f"the process exited with status {status}",
                          None))


def _run_unit(directory: Path, unit: tuple, concurrent: int, finishing: bool) -> tuple:
    """One unit's files: ("ok", key, names, stats) or ("error", key, exception, stats), with
    stats (pid, processes writing at the time, finishing)."""
    key, results, part, overlay, positions, _ = unit
    stats = (os.getpid(), concurrent, finishing)
    try:
        return ("ok", key, _write_case(results, directory, f"{key}_", part, overlay, positions),
                stats)
    except Exception as exc:  # noqa: BLE001 - reported to the caller, which raises it
        try:
            pickle.dumps(exc)
        except Exception:  # noqa: BLE001 - an exception that does not pickle: its text
            return ("error", key, traceback.format_exc(), stats)
        return ("error", key, exc, stats)


def _preload() -> None:
    """Load, before the server is forked, what this process needs anyway and the server would
    load again: xarray, and what it probes on its first variable (dask) and its first index
    (pint, ~0.07 s); ~0.35 s in all (0.65 s with dask); the server inherits them."""
    import numpy as np
    import xarray as xr

    xr.Dataset({"a": ("x", np.zeros(1))}, coords={"x": [0.0]})


def _warm_up() -> None:
    """Pay once, here, what the first figure and netCDF file of a process pays: the imports of
    matplotlib, xarray, h5py (the netCDF writer of :func:`hydrofem.utils.io.save_dataset`) and of
    what xarray probes on its first variable, the fonts, the mathtext parser and a PNG
    encoder."""
    import io
    import tempfile

    import numpy as np
    import xarray as xr

    from ..utils.io import save_dataset
    from . import plotting

    fig = plotting.plot_closeup(np.array([1e6, 2e6]), {
        plotting.floor_gap_label(1e-6): (np.array([1e-21, 2e-21]), "C0", "markers")},
        title="$x_0$ = 0.5")
    fig.savefig(io.BytesIO(), dpi=plotting.DPI, format="png",
                pil_kwargs={"compress_level": plotting.PNG_COMPRESSION})
    with tempfile.TemporaryDirectory(prefix="hydrofem-warm-") as tmp:
        save_dataset(xr.Dataset({"a": ("x", np.zeros(2))}, coords={"x": [0.0, 1.0]},
                                attrs={"b": "c"}), Path(tmp) / "warm.nc")


def _stop(helpers: list, exit_code: int | None = None) -> None:
    """Stop the helpers still running (and this process, with ``exit_code``)."""
    import signal

    for pid in list(helpers):
        try:
            os.kill(pid, signal.SIGTERM)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass
    if exit_code is not None:
        os._exit(exit_code)
