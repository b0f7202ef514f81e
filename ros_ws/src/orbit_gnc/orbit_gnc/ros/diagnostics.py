"""Build diagnostic_msgs/DiagnosticArray messages from plain dicts."""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

OK = DiagnosticStatus.OK  # bytes (uint8 field), e.g. b"\x00"
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR


def _text(value) -> str:
    if isinstance(value, float):
        return f'{value:.6g}'
    return str(value)


def status(name: str, level: int, message: str, values: dict, hardware_id: str = '') -> DiagnosticStatus:
    """One DiagnosticStatus; ``values`` become KeyValue pairs (str())."""
    return DiagnosticStatus(
        level=level, name=name, message=message, hardware_id=hardware_id,
        values=[KeyValue(key=str(k), value=_text(v)) for k, v in values.items()])


def array(stamp, statuses) -> DiagnosticArray:
    msg = DiagnosticArray(status=list(statuses))
    msg.header.stamp = stamp
    return msg


def values_of(msg: DiagnosticArray, name: str) -> dict | None:
    """Key/values of the status called ``name`` in a DiagnosticArray (for tests, tools)."""
    for s in msg.status:
        if s.name == name:
            return {kv.key: kv.value for kv in s.values}
    return None
