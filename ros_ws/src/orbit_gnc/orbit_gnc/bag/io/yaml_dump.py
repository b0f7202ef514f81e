"""YAML dumping the way rosbag2 (yaml-cpp) writes it: block style, no anchors."""
from __future__ import annotations

from typing import Any

import yaml


class _NoAliasDumper(yaml.SafeDumper):
    """SafeDumper that never emits ``&id``/``*id`` for repeated objects.

    Topics sharing one QoS dict would otherwise be written as aliases, which
    some readers of metadata.yaml (and humans) do not expect.
    """

    def ignore_aliases(self, data: Any) -> bool:  # noqa: D102
        return True


def dump_yaml(data: Any) -> str:
    """Block-style YAML of ``data`` with key order kept and no aliases."""
    return yaml.dump(data, Dumper=_NoAliasDumper, default_flow_style=False, sort_keys=False,
                     allow_unicode=True)
