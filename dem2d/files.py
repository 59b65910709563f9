"""Files written whole or not at all: a temporary name in the same folder, then
a rename, so that a reader or a crash sees the old file or the new one, never
half of one.

The target is resolved first: a symbolic link is followed and the file is
written next to the real target (the link stays a link), and a target that
exists but is not a regular file (a device such as /dev/full, a folder, a
pipe) is refused.  Temporaries are named ``.NAME.tmpPID``; the ones being
written are removed when the process is interrupted (SIGINT, SIGTERM: see
``pending``), and stale ones of the same target left by a killed process are
removed before writing.
"""

import contextlib
import errno
import os
import re

from .errors import DemError

_PENDING = set()      # temporaries being written by this process
SIGNALLED = []        # exceptions of signals this process got (cli's SIGTERM handler)


def check_signal():
    """Raise again a signal's exception that Python swallowed: raised while a
    finalizer or weakref callback ran, it is only reported, never propagated."""
    if SIGNALLED:
        raise SIGNALLED[0]


def real_target(path):
    """The regular file a write to ``path`` replaces (links resolved); an
    OSError if it exists and is not a regular file."""
    real = os.path.realpath(path)
    if os.path.exists(real) and not os.path.isfile(real):
        raise OSError(errno.EEXIST, "not a regular file")
    return real


def temporary_name(path):
    """A hidden name beside the real target of ``path``, unique to this
    process; stale temporaries of the same target (their writer is gone) are
    removed first."""
    real = real_target(path)
    folder, base = os.path.split(real)
    pattern = re.compile(re.escape(f".{base}.tmp") + r"(\d+)")
    try:
        names = os.listdir(folder)
    except OSError:
        names = []
    for name in names:
        m = pattern.fullmatch(name)
        if m and int(m.group(1)) != os.getpid() and not _alive(int(m.group(1))):
            remove_quietly(os.path.join(folder, name))
    return os.path.join(folder, f".{base}.tmp{os.getpid()}")


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    return True


@contextlib.contextmanager
def pending(tmp):
    """While writing ``tmp``: removed on any error or interrupt (the error is
    raised again)."""
    track(tmp)
    try:
        yield tmp
    except BaseException:
        remove_quietly(tmp)
        raise
    finally:
        _PENDING.discard(tmp)


def track(tmp):
    """``tmp`` is being written: ``remove_pending`` removes it."""
    _PENDING.add(tmp)


def done(tmp):
    """``tmp`` was renamed into place or removed."""
    _PENDING.discard(tmp)


def remove_pending():
    """Remove every temporary being written (a signal ends the process)."""
    for tmp in list(_PENDING):
        remove_quietly(tmp)


def remove_quietly(path):
    try:
        os.remove(path)
    except OSError:
        pass


def write_atomic(path, text):
    """Replace the real target of ``path`` by ``text``; on error the temporary
    file is removed and the OSError raised."""
    real = real_target(path)
    with pending(temporary_name(real)) as tmp:
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, real)


def space_error(path, what, need):
    """The ERROR text when the folder of ``path`` has fewer than ``need`` bytes
    free, else None (checked before HDF5 writes: HDF5 handles a disk that
    fills mid-write badly, up to crashing the process)."""
    try:
        st = os.statvfs(os.path.dirname(os.path.abspath(path)))
    except OSError as exc:
        return f"Cannot write {what} file {path}: {exc.strerror}"
    free = st.f_bavail * st.f_frsize
    if free < need:
        return (f"Cannot write {what} file {path}: not enough disk space "
                f"({need / 1e6:.3g} MB needed, {free / 1e6:.3g} MB free)")
    return None


def read_text_shared(sim, path, what):
    """The text of a small input file, read on rank 0 and sent to every rank;
    ``ERROR: Cannot open WHAT PATH: reason`` on all ranks when it cannot be read."""
    text = None
    if sim.me == 0:
        try:
            with open(path) as fh:
                text = fh.read()
        except OSError as e:
            text = e
    text = sim.world.bcast(text)
    if isinstance(text, OSError):
        raise DemError(f"Cannot open {what} {path}: {text.strerror}")
    return text
