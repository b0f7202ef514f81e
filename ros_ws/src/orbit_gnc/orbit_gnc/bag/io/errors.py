"""Errors raised by the bag tools.

A :class:`BagError` carries a one-line, user-facing message; the command line
prints it and exits non-zero instead of showing a traceback.
"""
from __future__ import annotations


class BagError(Exception):
    """A bag cannot be read, written or interpreted (one-line message)."""
