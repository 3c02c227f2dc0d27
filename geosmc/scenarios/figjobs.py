"""Figures drawn beside the run: a command that will draw figures opens ``FigureWorkers`` before it runs anything;
the workers (forked processes) import matplotlib while the run goes on, then draw the figures while the command
writes result.csv and summary.json. Importing matplotlib's Figure machinery costs about as much as the paper's
200 s unicycle FMU run, and drawing its two figures as much again: done in line, they tripled
`geosmc simulate unicycle --backend fmu`'s time (measured by ``make bench``: ``cli_ratios``).

Where forking is not available or not safe (not Linux, one core, other threads running, ``GEOSMC_FIGURE_WORKERS=0``)
every job runs in line, in the calling process, with the same files written. A job's exception is raised again by ``wait()`` in the caller.
Workers ignore SIGINT (the command handles Ctrl-C); ``close()`` kills a worker that has not finished (an abort: the
caller then discards its output folder, and nothing can be written into it afterwards) and reaps it.
"""
from __future__ import annotations

import os
import pickle
import struct
import sys

ENV = "GEOSMC_FIGURE_WORKERS"  # number of worker processes; 0: draw in line


def _default_workers() -> int:
    """``$GEOSMC_FIGURE_WORKERS``, else one worker on two cores and two on more; 0 where forking is not available
    or not safe."""
    import threading

    env = os.environ.get(ENV)
    if env is not None:
        try:
            n = int(env)
        except ValueError:
            n = -1
        if n < 0:
            raise ValueError(f"{ENV}: must be an integer >= 0, got {env!r}")
    else:
        cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
        # on two cores one worker: a second one importing matplotlib at the same time slows the run itself more
        # than drawing the second figure in parallel saves
        n = 0 if cores < 2 else 1 if cores == 2 else 2
    if not sys.platform.startswith("linux"):
        return 0
    if threading.active_count() > 1:  # fork only a single-threaded process: another thread may hold a lock the
        return 0                      # child would wait for forever (an import lock, a logging handler's)
    return n


def _send(fd: int, obj) -> None:
    _write_all(fd, pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(struct.pack("<Q", len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def _recv(fd: int):
    """The next object from fd; EOFError at the end of the stream."""
    def exactly(n):
        parts, got = [], 0
        while got < n:
            b = os.read(fd, min(n - got, 1 << 20))
            if not b:
                raise EOFError
            parts.append(b)
            got += len(b)
        return b"".join(parts)

    (n,) = struct.unpack("<Q", exactly(8))
    return pickle.loads(exactly(n))


def _worker(jobs: int, results: int) -> None:
    """A worker's life: import what drawing needs, then run jobs until the stream ends."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    try:
        from . import plots  # (matplotlib.figure)

        plots.warm_up()  # the first drawing's one-time costs (fonts, the mathtext parser) while the run goes on
    except Exception:  # not fatal here: each job imports and draws again, and reports its own error
        pass
    while True:
        try:
            fn, args, kw = _recv(jobs)
        except EOFError:
            return
        try:
            fn(*args, **kw)
            out = None
        except BaseException as exc:  # handed to the caller, which raises it
            try:
                pickle.dumps(exc)
                out = exc
            except Exception:
                out = RuntimeError(f"{type(exc).__name__}: {exc}")
        _send(results, out)


class FigureWorkers:
    """``with FigureWorkers() as fw: ... fw.submit(fn, *args) ... fw.wait()`` — ``fn`` and its arguments must be
    picklable (module-level functions, results); job i goes to worker i mod n."""

    def __init__(self, workers: int | None = None):
        self.workers = _default_workers() if workers is None else int(workers)
        self._procs: list = []  # [pid, jobs write end, results read end, jobs pending, jobs submitted]
        self._next = 0
        self._sender = None  # the thread that writes the jobs into the workers' pipes (started at the first job)
        self._queue = None

    def __enter__(self):
        for _ in range(self.workers):
            self._start()
        return self

    def _start(self) -> None:
        jr, jw = os.pipe()
        rr, rw = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the worker
            code = 0
            try:
                os.close(jw)
                os.close(rr)
                for _p, w, r, *_ in self._procs:  # the other workers' pipes are not this one's
                    os.close(w)
                    os.close(r)
                _worker(jr, rw)
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        os.close(jr)
        os.close(rw)
        self._procs.append([pid, jw, rr, 0, 0])

    def submit(self, fn, *args, **kw) -> None:
        if not self._procs:
            fn(*args, **kw)
            return
        p = self._procs[self._next % len(self._procs)]
        self._next += 1
        # pickled here, written by a thread: a job larger than the pipe's buffer must not hold the caller until
        # the worker has finished its previous job
        data = pickle.dumps((fn, args, kw), protocol=pickle.HIGHEST_PROTOCOL)
        if self._sender is None:
            import queue
            import threading

            self._queue = queue.Queue()
            self._sender = threading.Thread(target=self._send_loop, name="geosmc-figure-jobs", daemon=True)
            self._sender.start()
        self._queue.put((p[1], data))
        p[3] += 1
        p[4] += 1

    def _send_loop(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            fd, data = item
            try:
                _write_all(fd, data)
            except OSError:  # the worker is gone (killed by abort): wait() reports it
                pass

    def wait(self) -> None:
        """Block until every submitted job has finished; raise the first job's exception."""
        first = None
        for p in self._procs:
            while p[3]:
                try:
                    exc = _recv(p[2])
                except EOFError:
                    exc = RuntimeError(f"figure worker {p[0]} ended before finishing its jobs")
                    p[3] = 1
                p[3] -= 1
                if exc is not None and first is None:
                    first = exc
        if first is not None:
            raise first

    def close(self) -> None:
        """Reap the workers: a finished one ends at the end of its job stream; one with a job unfinished, or that
        was given none (the command failed before drawing), is killed."""
        import signal

        procs, self._procs = self._procs, []
        kill = [pid for pid, w, r, pending, submitted in procs if pending or not submitted]
        for pid in kill:  # first: a sender blocked on a full pipe of a killed worker gets EPIPE and goes on
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if self._sender is not None:
            self._queue.put(None)
            self._sender.join()
            self._sender = None
        for _pid, w, _r, *_ in procs:
            os.close(w)  # a finished worker's job stream ends: it exits
        for pid, _w, r, *_ in procs:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
            os.close(r)

    def abort(self) -> None:
        """Kill and reap every worker now (the caller is about to discard what they were writing)."""
        for p in self._procs:
            p[3] = max(p[3], 1)
        self.close()

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self.abort()
        else:
            self.close()
        return False


class InLine(FigureWorkers):
    """Every job in the calling process (``write_scenario`` without workers)."""

    def __init__(self):
        super().__init__(workers=0)
