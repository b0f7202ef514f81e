"""rebuild_if_dirty: a run-time change rebuilds the law once; a refused one keeps the old law."""
from types import SimpleNamespace

from orbit_gnc.ros.rebuild import rebuild_if_dirty


def test_rebuilds_once_when_dirty():
    owner = SimpleNamespace(dirty=True, law='old')
    assert rebuild_if_dirty(owner, 'law', lambda: 'new') == 'rebuilt with new parameters'
    assert owner.law == 'new' and owner.dirty is False
    assert rebuild_if_dirty(owner, 'law', lambda: 'newer') is None and owner.law == 'new'


def test_refused_rebuild_keeps_previous_law_and_logs():
    logged = []
    owner = SimpleNamespace(dirty=True, law='old')

    def bad():
        raise ValueError('controller.mpc.r=[0.0, 0.08, 0.08] is invalid: must be positive definite')

    note = rebuild_if_dirty(owner, 'law', bad, SimpleNamespace(error=logged.append))
    assert owner.law == 'old' and note.startswith('rebuild refused, kept previous: controller.mpc.r')
    assert logged == [note]
