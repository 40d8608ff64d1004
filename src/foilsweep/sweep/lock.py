"""An exclusive lock per cube, held for a whole run: a second run (or --overwrite) refuses, naming the holder.

The lock is ``.<cube name>.lock`` beside the cube (beside, so that ``--overwrite`` replacing the directory
keeps it). It is an ``flock`` on that file: the kernel drops it when the holder dies in any way, SIGKILL
included, so a killed run never blocks the next one. The file records the holder (pid, host, boot id,
process start time, command, start date): the refusal names it, and a record left by a dead run is
reported as taken over. Where ``flock`` is unavailable (some network file systems) the record alone
decides: a holder on this host is stale when its boot id differs, its pid is gone or now belongs to
another process (start time); a holder on another host is never presumed dead.
"""

from __future__ import annotations

import datetime as _dt
import errno
import json
import os
import socket
import sys
import time
from pathlib import Path

from ._errors import CubeLockedError

__all__ = ["CubeLock", "lock_path", "read_holder"]


def lock_path(cube: str | os.PathLike) -> Path:
    cube = Path(cube)
    return cube.with_name(f".{cube.name}.lock")


def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip()
    except OSError:
        return ""


def _start_time(pid: int) -> str | None:
    """The process's start time in clock ticks since boot (/proc), which tells a reused pid apart."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[1].split()[19]


def _me() -> dict:
    return {
        "pid": os.getpid(),
        "host": socket.gethostname(),
        "boot_id": _boot_id(),
        "start_time": _start_time(os.getpid()),
        "started": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "command": " ".join(sys.argv)[:300],
    }


def _alive(holder: dict) -> bool | None:
    """Whether the recorded holder still runs: True, False, or None (another host: cannot tell)."""
    if holder.get("host") != socket.gethostname():
        return None
    if holder.get("boot_id") and holder.get("boot_id") != _boot_id():
        return False
    pid = holder.get("pid")
    if not isinstance(pid, int):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # it exists, under another user
    started = holder.get("start_time")
    return started is None or _start_time(pid) in (None, started)


def describe_holder(holder: dict) -> str:
    return (
        f"pid {holder.get('pid')} on {holder.get('host')}, since {holder.get('started')}"
        f" ({holder.get('command') or 'unknown command'})"
    )


def read_holder(cube: str | os.PathLike) -> dict | None:
    """The recorded holder of a cube's lock (may be stale), or None."""
    try:
        return json.loads(lock_path(cube).read_text() or "null")
    except (OSError, ValueError):
        return None


class CubeLock:
    """``with CubeLock(cube): ...`` holds the cube's lock; raises :class:`CubeLockedError` if held.

    ``taken_over`` is the record of a dead holder found (and replaced) on acquiring, else None.
    """

    def __init__(self, cube: str | os.PathLike):
        self.cube = Path(cube)
        self.path = lock_path(self.cube)
        self.fd: int | None = None
        self.taken_over: dict | None = None

    def _refuse(self, holder: dict | None):
        who = describe_holder(holder) if holder else "another process"
        raise CubeLockedError(
            f"{self.cube} is in use by another foilsweep run ({who}); wait for it to finish or stop it "
            f"(lock file {self.path})"
        )

    def acquire(self) -> CubeLock:
        import fcntl

        self.path.parent.mkdir(parents=True, exist_ok=True)
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            flocked = True
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder_record(fd)
                os.close(fd)
                self._refuse(holder)
            except OSError as exc:
                if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL):
                    os.close(fd)
                    raise
                flocked = False  # no kernel lock here: the record decides (module docstring)
            # The file locked must still be the one at the path: a releasing holder unlinks it first.
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                break
            os.close(fd)
        previous = _read(fd)
        if previous and previous.get("pid") != os.getpid():
            alive = _alive(previous)
            # With flock, the kernel says the holder is gone; a live record then means a file system whose
            # flock does not reach other clients, so believe the record.
            if alive or (alive is None and not flocked):
                os.close(fd)
                self._refuse(previous)
            self.taken_over = previous
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(_me()).encode(), 0)
        os.fsync(fd)
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            os.unlink(self.path)  # while still holding it: see acquire's same-file check
        except FileNotFoundError:
            pass
        os.close(self.fd)  # drops the flock
        self.fd = None

    def __enter__(self) -> CubeLock:
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


#: seconds a refused run waits for the lock's holder to write its record (it does just after its flock)
RECORD_WAIT = 2.0


def _holder_record(fd: int) -> dict | None:
    """The record of the process that holds the flock on ``fd``'s file, for the refusal to name it.

    The holder writes its record just after taking the flock, so a run refused in between reads an empty
    file, or the record of a dead holder the new one is taking over. Such a record is read again until it
    names a live process or RECORD_WAIT seconds have passed (then what is there is returned).
    """
    deadline = time.monotonic() + RECORD_WAIT
    while True:
        holder = _read(fd)
        if (holder and _alive(holder) is not False) or time.monotonic() >= deadline:
            return holder
        time.sleep(0.01)


def _read(fd: int) -> dict | None:
    try:
        data = os.pread(fd, 65536, 0)
        return json.loads(data) if data.strip() else None
    except (OSError, ValueError):
        return None
