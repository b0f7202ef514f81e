"""Apply run-time parameter changes at the next step: rebuild the core law, or keep the old one.

Nodes mark themselves ``dirty`` in their parameter callback; the law (set up
once, e.g. the OSQP problem) is rebuilt before the next command, never inside
the callback, so a change takes effect on exactly the next step.
"""
from __future__ import annotations


def rebuild_if_dirty(owner, attr: str, build, logger=None) -> str | None:
    """If ``owner.dirty``, set ``owner.<attr> = build()``; return a note, or None if nothing changed.

    A refused rebuild (a value the core rejects: ValueError, or the nodes'
    one-line StartupParameterError) keeps the previous law and says so.
    """
    if not owner.dirty:
        return None
    owner.dirty = False
    try:
        setattr(owner, attr, build())
        return 'rebuilt with new parameters'
    except (ValueError, SystemExit) as exc:
        note = f'rebuild refused, kept previous: {exc}'
        if logger is not None:
            logger.error(note)
        return note
