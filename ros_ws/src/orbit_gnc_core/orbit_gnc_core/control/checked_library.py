"""A solver's C library, loaded and checked once per process before compiled code calls it.

:mod:`.osqp_capi` and :mod:`.highs_capi` each mirror a public C API. A mirror that does not fit
the installed wheel must not be used silently, so each is checked first (versions, sizes, one
problem solved both ways); when the check fails, the solver's Python package is used instead and
:meth:`CheckedLibrary.unavailable` says why.
"""
from __future__ import annotations

from typing import Callable


class CheckedLibrary:
    """``load()`` returns (library, None) or (None, why); exceptions in ``errors`` count as
    failures with their text. :meth:`get` runs it once."""

    def __init__(self, load: Callable, errors: tuple):
        self._load, self._errors = load, errors
        self._done, self._lib, self._why = False, None, None

    def get(self):
        """The checked library, or None (then :meth:`unavailable` says why)."""
        if not self._done:
            try:
                self._lib, self._why = self._load()
            except self._errors as exc:
                self._lib, self._why = None, f'{type(exc).__name__}: {exc}'
            self._done = True
        return self._lib

    def unavailable(self) -> str | None:
        """Why the library is not used (None when it is, or before :meth:`get` was first asked)."""
        return self._why

    def reset(self) -> None:
        """Forget the result: the next :meth:`get` loads and checks again (tests)."""
        self._done, self._lib, self._why = False, None, None
