"""Results on disk: written atomically, so a crash never leaves a half-written file; one command at a time
writes into a folder."""
import contextlib
import fcntl
import json
import math
import os
import tempfile
from pathlib import Path


def write_atomic(path, text):
    """Write ``text`` (str or bytes) to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    try:
        with os.fdopen(fd, "wb" if isinstance(text, bytes) else "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def _finite(obj, where="result"):
    if isinstance(obj, float) and not math.isfinite(obj):
        raise ValueError(f"{where} is {obj}: refusing to write a non-finite result")
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite(v, f"{where}.{k}")
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            _finite(v, f"{where}[{i}]")


def write_json(path, data):
    """Atomic JSON; NaN or infinity anywhere is an error, not a silent 'NaN' in the file."""
    _finite(data)
    write_atomic(path, json.dumps(data, indent=2, sort_keys=True) + "\n")


def read_json(path):
    with open(path) as f:
        return json.load(f)


class FolderBusy(RuntimeError):
    """Another command is writing into the folder."""


_HELD = {}  # lock path -> depth: a command's inner steps (diagnose -> compare) share its locks


@contextlib.contextmanager
def exclusive(folders, command):
    """Hold ``<folder>/.extrudem.lock`` of each folder (an flock: the kernel releases it when the holder dies,
    even by SIGKILL) while ``command`` writes there; a second command on one of them raises FolderBusy naming
    the lock and its holder, before it writes anything. Re-entrant within a process."""
    with contextlib.ExitStack() as stack:
        for folder in dict.fromkeys(Path(f).resolve() for f in folders):
            stack.enter_context(_lock(folder, command))
        yield


@contextlib.contextmanager
def _lock(folder, command):
    path = folder / ".extrudem.lock"
    if path in _HELD:
        _HELD[path] += 1
        try:
            yield
        finally:
            _HELD[path] -= 1
        return
    folder.mkdir(parents=True, exist_ok=True)
    f = open(path, "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        f.seek(0)
        holder = f.read().strip() or "another process"
        f.close()
        raise FolderBusy(f"{folder} is in use by {holder} (lock {path}); wait for it to finish, or choose another "
                         f"folder") from None
    _HELD[path] = 1
    try:
        f.seek(0)
        f.truncate()
        f.write(f"'{command}' (pid {os.getpid()})\n")
        f.flush()
        yield
    finally:
        del _HELD[path]
        f.close()
