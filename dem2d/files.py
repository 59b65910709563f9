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
    """Replace ``path`` by ``text``; on error (or an interrupt) the temporary
    file is removed and the exception raised."""
    tmp = temporary_name(path)
    try:
        with open(tmp, "w") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:        # an OSError, or Ctrl-C in the middle
        remove_quietly(tmp)
        raise
