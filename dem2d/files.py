"""Files written whole or not at all: a temporary name in the same folder, then
a rename, so that a reader or a crash sees the old file or the new one, never
half of one."""

import os


def temporary_name(path):
    """A hidden name beside ``path``, unique to this process."""
    folder = os.path.dirname(os.path.abspath(path))
    return os.path.join(folder, f".{os.path.basename(path)}.tmp{os.getpid()}")


def remove_quietly(path):
    try:
        os.remove(path)
    except OSError:
        pass


def write_atomic(path, text):
    """Replace ``path`` by ``text``; on error the temporary file is removed
    and the OSError raised."""
    tmp = temporary_name(path)
    try:
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except OSError:
        remove_quietly(tmp)
        raise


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
