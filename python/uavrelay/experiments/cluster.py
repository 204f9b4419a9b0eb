"""``uavrelay scheduler`` and ``uavrelay worker``: a Dask cluster for sweeps.

Dask's own scheduler (``distributed.Scheduler``) and worker processes, each
watched by a ``distributed.Nanny``, started in this interpreter
(``sys.executable``), so that every worker imports the same ``uavrelay`` as
the command that started it (Debian's ``dask-worker`` runs /usr/bin/python3,
which does not see a virtual environment). The settings are those of a sweep
of training runs (``uavrelay.experiments.run``), docs/experiments.md
"Several machines":

- one thread per worker process (a run is CPU-bound C++ and holds a core),
  and OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = MKL_NUM_THREADS = 1 in the
  worker processes, set before they start;
- as many worker processes as the cores this process may run on;
- a memory limit per worker process, by default the machine's memory over
  the worker processes, reported to the scheduler; Dask's spilling, pausing
  and terminating at fractions of it are off (a run's memory is its replay
  memory, allocated up front by C++: Dask can neither spill nor free it, a
  pause would idle the worker, and a restart would kill the run only for it
  to grow to the same size again); ``memory_terminate`` turns the restart on;
- one run at a time per 1-thread worker (the scheduler's worker-saturation
  1.0; the other runs wait at the scheduler);
- a worker process that dies (killed, out of memory) is restarted by its
  nanny, and the scheduler gives its run to a worker, which resumes it from
  its checkpoint; a run is given up after ``allowed_failures`` such deaths;
- worker processes the scheduler closes (it stopped, or lost them) are
  stopped, their runs with them, rather than left to train on orphaned.

Both run until SIGINT or SIGTERM and then close what they started.
"""
from __future__ import annotations

import asyncio
import contextlib
import errno
import os
import signal

from .runner import error_text

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8786
DEFAULT_DEATH_TIMEOUT_S = 60.0
DEFAULT_ALLOWED_FAILURES = 3
CLOSE_TIMEOUT_S = 20.0

# Set in the worker processes before they start (so before numpy, OpenBLAS
# or LibTorch read them): one compute thread per process.
WORKER_ENVIRONMENT = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
                      "MKL_NUM_THREADS": "1"}


def _error(message):
    from .._core import Error

    return Error(message)


def parse_address(address, field="scheduler"):
    """``tcp://HOST:PORT`` (``HOST:PORT`` is read as tcp) checked and normalised.

    ValueError naming ``field`` and the value for anything else: another
    protocol, no port, a port outside 1-65535.
    """
    if not isinstance(address, str) or not address.strip():
        raise ValueError(f"{field}: expected an address like tcp://HOST:PORT, got {address!r}")
    text = address.strip()
    scheme, sep, rest = text.partition("://")
    if not sep:
        scheme, rest = "tcp", text
    if scheme != "tcp":
        raise ValueError(f"{field}: '{address}' is not a tcp:// address; expected "
                         f"tcp://HOST:PORT")
    host, port = None, None
    if rest.startswith("["):  # [IPv6]:PORT
        end = rest.find("]")
        if end > 0 and rest[end + 1:end + 2] == ":":
            host, port = rest[1:end], rest[end + 2:]
    elif rest.count(":") == 1:
        host, port = rest.split(":")
    if not host or not port or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise ValueError(f"{field}: '{address}' is not an address like tcp://HOST:PORT "
                         f"(a host, and a port in 1-65535)")
    shown = f"[{host}]" if ":" in host else host
    return f"tcp://{shown}:{int(port)}"


def total_memory():
    """The memory this machine gives the process: Dask's reading (RAM, cgroup, rlimit)."""
    from distributed.system import MEMORY_LIMIT

    return int(MEMORY_LIMIT)


def resolve_memory_limit(memory_limit, nworkers, total=None):
    """Bytes per worker process, or None for no limit.

    ``memory_limit``: None or "auto" (the machine's memory / nworkers), "0"
    or "none" (no limit), a fraction in (0, 1] of the machine's memory, or a
    size such as "4GB", "3.5GiB" or a number of bytes. ValueError naming the
    value otherwise.
    """
    from dask.utils import parse_bytes

    total = total_memory() if total is None else total
    text = "auto" if memory_limit is None else str(memory_limit).strip()
    if text.lower() == "auto":
        return total // nworkers
    if text.lower() in ("0", "none"):
        return None
    try:
        number = float(text)
    except ValueError:
        number = None
    if number is not None and 0 < number <= 1:
        return int(number * total)
    size = None
    if text[:1].isdigit():  # parse_bytes reads "" and "GB" as 1 byte and 1 GB
        try:
            size = parse_bytes(text)
        except (ValueError, TypeError):
            pass
    if size is None or size <= 0:
        raise ValueError(f"memory_limit: cannot read {memory_limit!r}; expected 'auto' (the "
                         f"machine's memory over the worker processes), 0 or 'none' (no "
                         f"limit), a fraction in (0, 1] of the memory, or a size like 4GB")
    return int(size)


def _print(line):
    print(line, flush=True)


async def _wait_for_signal(also=()):
    """Until SIGINT or SIGTERM (True), or until one of the ``also`` awaitables ends (False)."""
    loop = asyncio.get_running_loop()
    stop = asyncio.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    waiter = asyncio.ensure_future(stop.wait())
    others = [asyncio.ensure_future(a) for a in also]
    try:
        await asyncio.wait([waiter, *others], return_when=asyncio.FIRST_COMPLETED)
    finally:
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.remove_signal_handler(sig)
        for task in (waiter, *others):
            task.cancel()
    return stop.is_set()


def _listen_error(e, host, port):
    if e.errno == errno.EADDRINUSE:
        return _error(f"port: {port} on {host} is in use (another scheduler?); give another "
                      f"with --port, or 0 for any free port")
    if e.errno in (errno.EADDRNOTAVAIL, errno.EACCES):
        return _error(f"host: cannot listen on {host}:{port} ({e.strerror}); give an address "
                      f"of this machine with --host, or 0.0.0.0 for every interface")
    return _error(f"scheduler: cannot listen on {host}:{port}: {e}")


async def _scheduler(host, port, dashboard_address, allowed_failures, ready):
    from distributed import Scheduler

    # Without the dashboard, Dask's HTTP server (health and metrics routes)
    # takes a free port of the same host instead of 8787.
    dashboard = dashboard_address is not None
    scheduler = Scheduler(host=host, port=port, dashboard=dashboard,
                          dashboard_address=dashboard_address if dashboard else ":0",
                          allowed_failures=allowed_failures)
    try:
        await scheduler
    except OSError as e:
        await scheduler.close()
        raise _listen_error(e, host, port) from None
    except Exception as e:  # Dask wraps a failed listen in its start error
        await scheduler.close()
        cause = e.__cause__ or e.__context__
        if isinstance(cause, OSError):
            raise _listen_error(cause, host, port) from None
        raise
    try:
        ready(scheduler)
        await _wait_for_signal(also=[scheduler.finished()])
    finally:
        await asyncio.wait_for(scheduler.close(), CLOSE_TIMEOUT_S)


def serve_scheduler(host=DEFAULT_HOST, port=DEFAULT_PORT, dashboard_address=None,
                    allowed_failures=DEFAULT_ALLOWED_FAILURES, ready=None):
    """Run a Dask scheduler until SIGINT or SIGTERM.

    host               the interface to listen on: 127.0.0.1 (this machine
                       only, the default), an address of this machine, or
                       0.0.0.0 for every interface (machines of a sweep).
    port               8786 by default; 0 picks a free port.
    dashboard_address  e.g. ":8787" for Dask's dashboard (needs bokeh); None: none.
    allowed_failures   worker deaths a task survives before it fails (Dask's 3).
    ready              called with the started scheduler (default: print its
                       address and the command to start workers).

    Errors: ValueError for bad arguments, uavrelay.Error when the address
    cannot be listened on (a port in use, a host not of this machine).
    """
    from .._validate import check_int

    if not isinstance(host, str) or not host.strip():
        raise ValueError(f"host: expected an interface address like 127.0.0.1 or 0.0.0.0, "
                         f"got {host!r}")
    port = check_int("port", port, 0)
    if port > 65535:
        raise ValueError(f"port: must be in 0-65535, got {port}")
    allowed_failures = check_int("allowed_failures", allowed_failures, 0)
    if ready is None:
        def ready(scheduler):
            _print(f"uavrelay scheduler: listening on {scheduler.address}")
            _print(f"start workers with: uavrelay worker {scheduler.address}; run a sweep with: "
                   f"uavrelay experiment ... --scheduler {scheduler.address}; stop with Ctrl-C "
                   f"or SIGTERM")
    with _sweep_settings():
        asyncio.run(_scheduler(host, port, dashboard_address, allowed_failures, ready))
    return 0


@contextlib.contextmanager
def _sweep_settings(memory_terminate=False):
    """Dask's configuration for a sweep, and WORKER_ENVIRONMENT in os.environ
    (so that spawned worker processes inherit it whatever the shell had:
    Dask's pre-spawn defaults yield to the environment), both restored after."""
    import dask

    saved = {k: os.environ.get(k) for k in WORKER_ENVIRONMENT}
    os.environ.update(WORKER_ENVIRONMENT)
    try:
        with _dask_settings(dask, memory_terminate):
            yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _dask_settings(dask, memory_terminate):
    return dask.config.set({
        # The scheduler: when a sweep has more runs than twice the threads,
        # Dask queues them at the scheduler and sends a worker this fraction
        # of its threads, rounded up: 1 run for a 1-thread worker (Dask's 1.1
        # gives 2, the second waiting behind a run of minutes while another
        # worker may be free, and failing with it if the worker dies).
        "distributed.scheduler.worker-saturation": 1.0,
        # The workers (and their nannies):
        "distributed.worker.memory.target": False,
        "distributed.worker.memory.spill": False,
        "distributed.worker.memory.pause": False,
        "distributed.worker.memory.terminate": memory_terminate,
        "distributed.worker.multiprocessing-method": "spawn",
        "distributed.nanny.pre-spawn-environ": dict(WORKER_ENVIRONMENT),
    })


async def _workers(address, nworkers, memory_limit, death_timeout, local_directory, name,
                   host, ready):
    from distributed import Nanny

    nannies = [Nanny(address, nthreads=1, memory_limit=memory_limit or 0,
                     death_timeout=death_timeout, local_directory=local_directory,
                     name=None if name is None else f"{name}-{i}", env=dict(WORKER_ENVIRONMENT),
                     host=host, dashboard=False)
               for i in range(nworkers)]
    try:
        started = await asyncio.gather(*(asyncio.wait_for(n.start(), death_timeout + 5)
                                         for n in nannies), return_exceptions=True)
        failed = [r for r in started if isinstance(r, BaseException)]
        listen = next((c for c in map(_os_error, failed)
                       if c is not None and c.errno in (errno.EADDRNOTAVAIL, errno.EACCES)),
                      None)
        if listen is not None:
            raise _error(f"host: the workers cannot listen on {host} ({listen.strerror}); "
                         f"give an address of this machine with --host, or leave it out")
        if failed or any(n.worker_address is None for n in nannies):
            detail = error_text(failed[0]) if failed else "a worker process did not start"
            raise _error(f"scheduler: cannot reach the Dask scheduler at {address} within "
                         f"{death_timeout:g} s ({detail}); start it with `uavrelay scheduler`, "
                         f"or give its address")
        ready(nannies)
        if not await _wait_for_signal(also=[_closing(nannies)]):
            _print(f"uavrelay worker: the scheduler at {address} closed the worker processes "
                   f"(it stopped, or lost them); stopping the runs in progress")
    finally:
        # A nanny the scheduler closed waits for its worker process to end,
        # which waits for the run in its thread (C++, not interruptible): a
        # run of hours would go on orphaned, and race with its resumption by
        # the next sweep. close() stops the process, killing it if need be.
        await asyncio.wait_for(
            asyncio.gather(*(n.close(timeout=CLOSE_TIMEOUT_S / 2) for n in nannies),
                           return_exceptions=True), CLOSE_TIMEOUT_S)


def _os_error(e):
    """The OSError in the chain of causes of ``e``, or None."""
    seen = set()
    while e is not None and id(e) not in seen:
        if isinstance(e, OSError):
            return e
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return None


async def _closing(nannies):
    """Until one of the nannies leaves the running state (closed by the scheduler)."""
    from distributed.core import Status

    while all(n.status == Status.running for n in nannies):
        await asyncio.sleep(0.2)


def serve_workers(scheduler, nworkers=None, memory_limit=None, memory_terminate=None,
                  death_timeout=DEFAULT_DEATH_TIMEOUT_S, local_directory=None, name=None,
                  host=None, ready=None):
    """Run ``nworkers`` Dask worker processes for ``scheduler`` until SIGINT or SIGTERM.

    scheduler         "tcp://HOST:PORT" of a running scheduler (``uavrelay scheduler``
                      or any Dask scheduler).
    nworkers          worker processes, one thread each (default: the cores).
    memory_limit      per process: "auto" (default: the machine's memory /
                      nworkers), "0" or "none", a fraction or a size ("4GB");
                      resolve_memory_limit().
    memory_terminate  None (default): the limit is reported, never enforced;
                      a fraction in (0, 1]: the nanny restarts a worker
                      process above that fraction of the limit (Dask's
                      distributed.worker.memory.terminate), killing its run,
                      which then resumes from its checkpoint.
    death_timeout     seconds to reach the scheduler at start, and to wait
                      for it when it is gone, before the workers close.
    local_directory   Dask's scratch folder (default: Dask's, under the temp dir).
    name              worker names NAME-0, NAME-1, ... (default: their addresses).
    host              the interface the workers listen on (default: Dask's
                      choice, the one that reaches the scheduler).
    ready             called with the list of started nannies (default: print
                      the scheduler, the workers and their process ids).

    Errors: ValueError for bad arguments; uavrelay.Error when the scheduler
    cannot be reached within death_timeout.
    """
    from ..machine import nproc
    from .._validate import check_int

    address = parse_address(scheduler)
    nworkers = check_int("nworkers", nworkers, 1, allow_none=True)
    if nworkers is None:
        nworkers = nproc()
    limit = resolve_memory_limit(memory_limit, nworkers)
    if memory_terminate is not None:
        if isinstance(memory_terminate, bool) or not isinstance(memory_terminate, (int, float)) \
                or not 0 < memory_terminate <= 1:
            raise ValueError(f"memory_terminate: must be a fraction in (0, 1] of the memory "
                             f"limit, got {memory_terminate!r}")
        if limit is None:
            raise ValueError(f"memory_terminate: {memory_terminate!r} needs a memory limit, "
                             f"got memory_limit={memory_limit!r}")
    if isinstance(death_timeout, bool) or not isinstance(death_timeout, (int, float)) \
            or not death_timeout > 0:
        raise ValueError(f"death_timeout: must be a number of seconds > 0, got "
                         f"{death_timeout!r}")
    if ready is None:
        def ready(nannies):
            from dask.utils import format_bytes

            each = "no memory limit" if limit is None else \
                f"memory limit {format_bytes(limit)} each"
            _print(f"uavrelay worker: {len(nannies)} worker process"
                   f"{'es' if len(nannies) > 1 else ''} (1 thread each, {each}) connected to "
                   f"{address}")
            for n in nannies:
                _print(f"worker {n.worker_address} pid {n.pid} (nanny {n.address} pid "
                       f"{os.getpid()})")
            _print("stop with Ctrl-C or SIGTERM")
    with _sweep_settings(memory_terminate=False if memory_terminate is None
                         else memory_terminate):
        asyncio.run(_workers(address, nworkers, limit, float(death_timeout), local_directory,
                             name, host, ready))
    return 0
