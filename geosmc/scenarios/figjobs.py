"""Figures drawn beside the run: a command that will draw figures opens ``FigureWorkers`` before it runs anything.
One forked process (the lead) imports matplotlib and warms it up while the run goes on — once, however many
figures are drawn in parallel — then forks one child per figure job from that warm state, up to ``workers`` at a
time: the figures are drawn side by side while the command writes result.csv and summary.json. Importing
matplotlib's Figure machinery costs about as much as the paper's 200 s unicycle FMU run, and drawing its two
figures as much again: done in line, they tripled `geosmc simulate unicycle --backend fmu`'s time (measured by
``make bench``: ``cli_ratios``).

A job's arrays do not go through the pipe: its pickle (protocol 5) keeps each array's memory out of band, written
once into an anonymous shared-memory file (``memfd``) that the lead maps copy-on-write, so a 200 000-sample result
reaches the drawing process without being copied again; an array shared by several jobs is written once.

Where forking is not available or not safe (not Linux, one core, other threads running, ``GEOSMC_FIGURE_WORKERS=0``)
every job runs in line, in the calling process, with the same files written; so does a job that cannot be pickled.
A job's exception is raised again by ``wait()`` in the caller. The lead and its children ignore SIGINT (the command
handles Ctrl-C) and share a process group of their own: ``close()`` kills the group when a job is unfinished (an
abort: the caller then discards its output folder, and nothing can be written into it afterwards) and reaps the
lead, which reaps its children.
"""
from __future__ import annotations

import os
import pickle
import struct
import sys

ENV = "GEOSMC_FIGURE_WORKERS"  # figures drawn at the same time (forked from one warm process); 0: draw in line
_ALIGN = 64  # byte alignment of each out-of-band array in the shared-memory file


def _default_workers() -> int:
    """``$GEOSMC_FIGURE_WORKERS``, else as many figures at a time as there are cores (at most 4; the matplotlib
    import is paid once); 0 where forking is not available or not safe."""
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
        n = 0 if cores < 2 else min(cores, 4)
    if not sys.platform.startswith("linux"):
        return 0
    if threading.active_count() > 1:  # fork only a single-threaded process: another thread may hold a lock the
        return 0                      # child would wait for forever (an import lock, a logging handler's)
    return n


def by_name(module: str, name: str, *args, **kw):
    """``module.name(*args, **kw)``, the module imported where the job runs (a job of a module the caller has not
    imported, such as a figure module that imports matplotlib)."""
    import importlib

    return getattr(importlib.import_module(module), name)(*args, **kw)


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


def _dumps(obj, buffer_callback, flat: dict) -> bytes:
    """Pickle protocol 5 with every contiguous array's memory out of band (``buffer_callback``; None: in band) and
    a strided view of a contiguous array (a column of the FMU master's record array) as the bytes of that base and
    its strides: the base goes out of band once, whatever the number of its views (``flat``: id(base) -> (base,
    its bytes), kept by the caller across jobs so the same bytes object stands for the base each time)."""
    import io

    f = io.BytesIO()
    np = sys.modules.get("numpy") if buffer_callback is not None else None

    class Pickler(pickle.Pickler):
        def reducer_override(self, a):
            if np is None or type(a) is not np.ndarray or a.flags.c_contiguous or a.flags.f_contiguous \
                    or a.dtype.hasobject:
                return NotImplemented
            base = a.base
            if not (isinstance(base, np.ndarray) and base.flags.c_contiguous):
                return NotImplemented
            offset = a.__array_interface__["data"][0] - base.__array_interface__["data"][0]
            if not 0 <= offset < base.nbytes:
                return NotImplemented
            if id(base) not in flat:
                flat[id(base)] = (base, base.reshape(-1).view(np.uint8))
            return _strided, (flat[id(base)][1], a.dtype, a.shape, offset, a.strides)

    Pickler(f, protocol=5, buffer_callback=buffer_callback).dump(obj)
    return f.getvalue()


def _strided(raw, dtype, shape, offset, strides):
    """The strided view ``_dumps`` sent: of the bytes of its base (zero copy)."""
    import numpy as np

    return np.ndarray(shape, dtype, buffer=raw, offset=offset, strides=strides)


def _picklable(exc: BaseException) -> BaseException:
    try:
        pickle.dumps(exc)
        return exc
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def _unpack(job, shm: int):
    """(fn, args, kw) of a job message: (pickle, [(offset, length), ...]) with its arrays mapped copy-on-write
    from the shared-memory file (writable, not copied until written)."""
    import mmap

    data, spans = job
    buffers = []
    if spans and os.fstat(shm).st_size == 0:  # (empty arrays only: nothing to map)
        buffers = [memoryview(bytearray(n)) for _, n in spans]
    elif spans:
        mm = mmap.mmap(shm, 0, access=mmap.ACCESS_COPY)  # the file as written so far (every span of this job)
        view = memoryview(mm)
        buffers = [view[o:o + n] for o, n in spans]
    return pickle.loads(data, buffers=buffers)


def _lead(jobs: int, results: int, shm: int, workers: int) -> None:
    """The lead's life: import and warm up what drawing needs, then fork one child per job (at most ``workers``
    at a time) and hand each child's outcome to the caller, until the job stream ends and every child is reaped."""
    import gc
    import select
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    gc.disable()  # no collection while matplotlib's modules load (they make no garbage worth one)
    try:
        from . import plots  # (matplotlib.figure)

        if not select.select([jobs], [], [], 0)[0]:  # the first drawing's one-time costs (fonts, the tick
            plots.warm_up()                          # machinery) while the run goes on; not once a job waits:
                                                     # it costs more than it saves the first figure
    except Exception:  # not fatal here: each job imports and draws again, and reports its own error
        pass
    gc.freeze()  # what is loaded stays out of every later collection: the forked children do not touch
    gc.enable()  # (copy) its pages to traverse it
    running: dict = {}  # a child's result pipe (read end) -> (its pid (None: an outcome without a child), job)
    open_stream = True
    while open_stream or running:
        ready = select.select(([jobs] if open_stream and len(running) < workers else []) + list(running), [], [])[0]
        for fd in ready:
            if fd == jobs:
                try:
                    job = _recv(jobs)
                except EOFError:
                    open_stream = False
                    continue
                _fork_job(job, shm, running, tuple(fd for fd in (jobs, results, shm) if fd >= 0))
            else:
                pid, index = running.pop(fd)
                try:
                    out = _recv(fd)  # (exception or None, value)
                except EOFError:
                    out = None
                status = os.waitpid(pid, 0)[1] if pid is not None else 0
                if out is None:
                    how = (f"signal {os.WTERMSIG(status)}" if os.WIFSIGNALED(status)
                           else f"exit status {os.waitstatus_to_exitcode(status)}")
                    out = (RuntimeError(f"figure job (process {pid}) ended without a result ({how})"), None)
                os.close(fd)
                _send(results, (index,) + tuple(out))


def _fork_job(job, shm: int, running: dict, inherited: tuple) -> None:
    """Unpack a job (index, pickle, spans) in the lead (its modules are imported once there) and run it in a
    forked child, which answers (exception or None, return value)."""
    index, job = job[0], job[1:]
    try:
        fn, args, kw = _unpack(job, shm)
    except BaseException as exc:  # handed to the caller, which raises it
        r, w = os.pipe()  # (a pipe that already holds the outcome: answered in the loop's order)
        _send(w, (_picklable(exc), None))
        os.close(w)
        running[r] = (None, index)  # (no child to reap)
        return
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the job's child
        code = 0
        try:
            os.close(r)
            for fd in list(running) + list(inherited):
                os.close(fd)
            try:
                out = (None, fn(*args, **kw))
                pickle.dumps(out[1])
            except BaseException as exc:
                out = (_picklable(exc), None)
            _send(w, out)
        except BaseException:
            code = 1
        finally:
            os._exit(code)
    os.close(w)
    running[r] = (pid, index)


class FigureWorkers:
    """``with FigureWorkers() as fw: ... fw.submit(fn, *args) ... fw.wait()`` — ``fn`` and its arguments should be
    picklable (module-level functions, results; a job that is not runs in line); up to ``workers`` jobs are drawn
    at the same time, each in a process forked from the one warm lead process."""

    def __init__(self, workers: int | None = None):
        self.workers = _default_workers() if workers is None else int(workers)
        self._procs: list = []  # [[lead pid, jobs write end, results read end, jobs pending, jobs submitted]]
        self._shm = None  # the shared-memory file of the jobs' arrays
        self._written: dict = {}  # id(array) -> (array, (offset, length)): each array written once
        self._end = 0  # bytes of the shared-memory file in use
        self._flat: dict = {}  # id(array) -> (array, its bytes): the bases of strided views (figjobs._dumps)
        self._sender = None  # the thread that writes the jobs (arrays, then the message) (started at the first job)
        self._queue = None
        self._results: dict = {}  # job index -> (exception or None, value), since the last wait()
        self._jobs = 0  # jobs submitted since the last wait()

    def __enter__(self):
        if self.workers > 0:
            self._start()
        return self

    def _start(self) -> None:
        try:
            self._shm = os.memfd_create("geosmc-figure-jobs", os.MFD_CLOEXEC)
        except (AttributeError, OSError):  # (no memfd: the arrays go through the pipe, in band)
            self._shm = None
        jr, jw = os.pipe()
        rr, rw = os.pipe()
        sys.stdout.flush()
        sys.stderr.flush()
        pid = os.fork()
        if pid == 0:  # the lead
            code = 0
            try:
                os.setpgid(0, 0)  # its own group: close() kills the lead and every job child at once
                os.close(jw)
                os.close(rr)
                _lead(jr, rw, -1 if self._shm is None else self._shm, max(self.workers, 1))
            except BaseException:
                code = 1
            finally:
                os._exit(code)
        try:
            os.setpgid(pid, pid)  # (also here: no kill can reach the group before it exists)
        except OSError:  # the lead set it already, or has ended
            pass
        os.close(jr)
        os.close(rw)
        self._procs.append([pid, jw, rr, 0, 0])

    def submit(self, fn, *args, **kw) -> None:
        """Run ``fn(*args, **kw)`` in a worker (in line without workers, or when the job cannot be pickled); its
        return value is in the list ``wait()`` returns."""
        index = self._jobs
        self._jobs += 1
        if not self._procs:
            self._in_line(index, fn, args, kw)
            return
        buffers: list = []
        try:
            data = _dumps((fn, args, kw), None if self._shm is None else buffers.append, self._flat)
        except Exception:  # (a lambda, a local class: drawn here, with the same files written)
            self._in_line(index, fn, args, kw)
            return
        spans, writes = [], []
        for b in buffers:
            raw = b.raw()
            key = id(raw.obj)
            if key not in self._written:
                off = -(-self._end // _ALIGN) * _ALIGN
                self._written[key] = (raw.obj, (off, raw.nbytes))  # (the array kept alive: its id stays its own)
                self._end = off + raw.nbytes
                writes.append((off, raw))
            spans.append(self._written[key][1])
        p = self._procs[0]
        # written by a thread: a job larger than the pipe's buffer must not hold the caller until the lead has
        # read the previous one
        if self._sender is None:
            import queue
            import threading

            self._queue = queue.Queue()
            self._sender = threading.Thread(target=self._send_loop, name="geosmc-figure-jobs", daemon=True)
            self._sender.start()
        self._queue.put((p[1], writes, pickle.dumps((index, data, spans), protocol=pickle.HIGHEST_PROTOCOL)))
        p[3] += 1
        p[4] += 1

    def _in_line(self, index, fn, args, kw) -> None:
        try:
            self._results[index] = (None, fn(*args, **kw))
        except Exception as exc:  # raised by wait(), as a worker's would be
            self._results[index] = (exc, None)

    def _send_loop(self) -> None:
        while True:
            item = self._queue.get()
            if item is None:
                return
            fd, writes, message = item
            try:
                for off, raw in writes:  # the arrays first: the message names their spans
                    view, done = raw.cast("B"), 0
                    while done < len(view):
                        done += os.pwrite(self._shm, view[done:], off + done)
                _write_all(fd, message)
            except OSError:  # the lead is gone (killed by abort): wait() reports it
                pass

    def wait(self) -> list:
        """Block until every submitted job has finished; raise the exception of the first job (in submission
        order) that raised one, else return the jobs' return values in submission order (the jobs since the last
        ``wait()``)."""
        for p in self._procs:
            while p[3]:
                try:
                    index, exc, value = _recv(p[2])
                except EOFError:
                    lost = RuntimeError(f"figure worker {p[0]} ended before finishing its jobs")
                    for i in range(self._jobs):
                        self._results.setdefault(i, (lost, None))
                    p[3] = 0
                    break
                p[3] -= 1
                self._results[index] = (exc, value)
        results, self._results, n, self._jobs = self._results, {}, self._jobs, 0
        outcomes = [results[i] for i in range(n)]
        for exc, _ in outcomes:
            if exc is not None:
                raise exc
        return [v for _, v in outcomes]

    def close(self) -> None:
        """Reap the lead: when every job has finished it ends at the end of its job stream; with a job unfinished,
        or none given (the command failed before drawing), its whole group is killed."""
        import signal

        procs, self._procs = self._procs, []
        for pid, _w, _r, pending, submitted in procs:
            if pending or not submitted:  # first: a sender blocked on a full pipe of a killed lead gets EPIPE
                for kill in (lambda: os.killpg(pid, signal.SIGKILL), lambda: os.kill(pid, signal.SIGKILL)):
                    try:
                        kill()
                        break
                    except (ProcessLookupError, PermissionError):
                        pass
        if self._sender is not None:
            self._queue.put(None)
            self._sender.join()
            self._sender = None
        for _pid, w, _r, *_ in procs:
            os.close(w)  # a finished lead's job stream ends: it reaps its children and exits
        for pid, _w, r, *_ in procs:
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
            os.close(r)
        if self._shm is not None:
            os.close(self._shm)
            self._shm = None
        self._written.clear()
        self._flat.clear()
        self._end = 0

    def abort(self) -> None:
        """Kill and reap the lead and its job children now (the caller is about to discard what they were
        writing)."""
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
