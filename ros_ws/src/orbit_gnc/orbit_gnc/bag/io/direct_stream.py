"""An unbuffered, append-only binary stream for the MCAP writer.

The mcap Writer hands over whole records (a finished chunk plus its message
indexes at once). Writing them straight to the file descriptor, with no
user-space buffer, means a chunk is in the kernel page cache as soon as it
is finished, so a SIGKILL'ed recorder loses only the chunk still being built.
"""
from __future__ import annotations

import os


class DirectStream:
    """Minimal ``write``/``tell``/``close`` file over ``os.write``.

    Parameters
    ----------
    path : str
        File to create (must not exist).
    """

    def __init__(self, path: str) -> None:
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0

    def write(self, data: bytes) -> int:
        """Write all of ``data`` (looping over short writes); return its length."""
        view = memoryview(data)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]
        self._pos += len(data)
        return len(data)

    def tell(self) -> int:
        """Bytes written so far [B]."""
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered; present for file-object compatibility."""

    def close(self) -> None:
        """Close the descriptor (idempotent)."""
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
