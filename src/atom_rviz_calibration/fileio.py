"""The one atomic file writer of the package (config, dataset, side files, URDFs, results, reports).

A reader (or a process restarted after a crash) sees either the complete old file or the complete
new one, never a truncated mix: the bytes go to a temporary file in the same folder, are flushed
and fsync'ed, then ``os.replace`` swaps it in (atomic on POSIX within one file system).
"""
import os
import tempfile

__all__ = ["atomic_write_bytes", "atomic_write_chunks", "atomic_write_text"]


def _default_mode():
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def atomic_write_bytes(path, data, mode=None):
    """Write ``data`` (bytes, the complete new content) to ``path`` atomically; see
    :func:`atomic_write_chunks`."""
    return atomic_write_chunks(path, (data,), mode)


def atomic_write_chunks(path, chunks, mode=None):
    """Write the concatenation of ``chunks`` to ``path`` atomically, one chunk at a time (a large
    file never needs to be one bytes object in memory).

    Parameters
    ----------
    path : str
        Destination file; its folder must exist.
    chunks : iterable of bytes-like
        Complete new content, in order.
    mode : int, optional
        Permission bits of the new file. Default: those of the existing file, else
        ``0o666 & ~umask`` (what ``open(path, "w")`` would give).

    Raises
    ------
    OSError
        On any failure; the destination is then untouched and the temporary file removed.
    """
    path = os.path.abspath(path)
    folder = os.path.dirname(path)
    if mode is None:
        try:
            mode = os.stat(path).st_mode & 0o7777
        except FileNotFoundError:
            mode = _default_mode()
    fd, tmp = tempfile.mkstemp(dir=folder, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            for chunk in chunks:
                f.write(chunk)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    _fsync_dir(folder)
    return path


def atomic_write_text(path, text):
    """Write ``text`` (UTF-8) to ``path`` atomically, creating its folder if needed; returns the path.

    Raises
    ------
    OSError
        On any failure; the destination is then untouched.
    """
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    return atomic_write_bytes(path, text.encode("utf-8"))


def _fsync_dir(folder):
    """Persist the rename itself (the directory entry); best effort where unsupported."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
