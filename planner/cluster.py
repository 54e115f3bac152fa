"""Dask clusters for work beyond one process: an embedded ``LocalCluster`` by
default, or an existing scheduler given by address.

Used by ``chamferless sweep`` (one task per parameter point) and
``chamferless simulate --scheduler`` (one task per batch of trials).  Needs the
optional extra ``sweep`` (``pip install .[sweep]``).  The local cluster binds
to the loopback interface only and starts no dashboard.
"""

from __future__ import annotations

import logging
import os
import re
from collections.abc import Iterator
from contextlib import contextmanager

from contacts.errors import InputError

_ADDRESS = re.compile(r"^(tcp|tls)://[A-Za-z0-9.\-\[\]:]+:\d{1,5}$")
CONNECT_TIMEOUT_S = 10


def probe(scheduler: str, timeout: float | None = None) -> None:
    """Connect to the scheduler and complete distributed's handshake within ``timeout`` s,
    or refuse it in one line: a peer that accepts and never answers, or answers with
    something that is not distributed's protocol, must not hang or crash the command (the
    Client's own timeout covers the TCP connect, not the handshake).  Runs on a daemon
    thread with its own event loop, so a caller's running loop and a stuck peer are both
    left behind."""
    import asyncio
    import threading

    timeout = CONNECT_TIMEOUT_S if timeout is None else timeout
    _tcp_open(scheduler, timeout)
    outcome: dict = {}

    async def _connect() -> None:
        from distributed.comm import connect

        comm = await asyncio.wait_for(connect(scheduler, timeout=timeout), timeout)
        await comm.close()

    def _run() -> None:
        try:
            asyncio.run(_connect())
            outcome["ok"] = True
        except BaseException as exc:  # noqa: BLE001  (garbage may raise MemoryError and worse)
            outcome["error"] = type(exc).__name__

    t = threading.Thread(target=_run, name="chamferless-scheduler-probe", daemon=True)
    t.start()
    t.join(timeout + 2.0)
    if not outcome.get("ok"):
        why = outcome.get("error", "no handshake")
        why = (f"no answer within {timeout:g} s" if why in ("TimeoutError", "CancelledError",
                                                            "no handshake")
               else f"the peer does not speak the Dask protocol: {why}")
        raise InputError("--scheduler", scheduler, f"cannot be reached ({why})")


def _tcp_open(scheduler: str, timeout: float) -> None:
    """Refuse a ``tcp://`` address where nothing listens at once, naming the reason
    (distributed's connect retries a refused connection until its timeout, then says only
    that it timed out)."""
    import socket
    from urllib.parse import urlsplit

    if not scheduler.startswith("tcp://"):
        return
    try:
        url = urlsplit(scheduler)
        host, port = url.hostname, url.port
    except ValueError:
        host, port = None, None
    if not host or port is None:
        return  # distributed parses it (and refuses it) itself
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except ConnectionRefusedError:
        raise InputError("--scheduler", scheduler,
                         "cannot be reached (connection refused: nothing listens there)") from None
    except TimeoutError:
        raise InputError("--scheduler", scheduler,
                         f"cannot be reached (no answer within {timeout:g} s)") from None
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise InputError("--scheduler", scheduler, f"cannot be reached ({why})") from None


# distributed's own log records stay off stderr: a worker's missed heartbeat on a loaded
# machine logs an ERROR with a traceback though the sweep goes on and finishes (measured in
# CI).  What the user must know arrives another way: each point's errors are in its row, a
# refused scheduler is one line, and a task that fails raises at its result.
QUIET = logging.CRITICAL + 1


def max_workers() -> int:
    return (os.cpu_count() or 1) * 4


def validate(scheduler: str | None, workers: int | None) -> None:
    """One-line errors for the options, before anything is started."""
    if scheduler is not None and not _ADDRESS.match(scheduler):
        raise InputError("--scheduler", scheduler, "must be an address tcp://HOST:PORT")
    if workers is not None and not 1 <= workers <= max_workers():
        raise InputError("--workers", workers, f"must be an integer in 1..{max_workers()}")


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator:
    """A ``distributed.Client``: to ``scheduler`` when given, else to a new local
    cluster of ``workers`` single-threaded worker processes (default: one per
    core).  The cluster is closed on exit, whatever happens inside."""
    validate(scheduler, workers)
    try:
        import dask  # noqa: F401
        from distributed import Client, LocalCluster
    except ImportError:
        raise InputError("--scheduler" if scheduler else "sweep", "dask",
                         "needs the optional extra: pip install .[sweep]") from None
    # The scheduler's and workers' own logs would bury the progress line (and see QUIET).
    for name in ("distributed", "distributed.scheduler", "distributed.worker", "distributed.nanny"):
        logging.getLogger(name).setLevel(QUIET)
    if scheduler is not None:
        probe(scheduler)
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise InputError("--scheduler", scheduler,
                             f"cannot be reached ({type(exc).__name__})") from None
        try:
            yield client
        finally:
            client.close()
        return
    n = workers or (os.cpu_count() or 1)
    # No dashboard; the scheduler's health-check HTTP server, which distributed starts anyway,
    # on a free local port: on its default 8787 it warns (4 lines) whenever that port is taken.
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           host="127.0.0.1", dashboard_address=None, silence_logs=QUIET,
                           scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()
