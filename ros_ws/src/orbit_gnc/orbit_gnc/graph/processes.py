"""Start node processes and stop them all, leaving no orphans.

Each node runs in its own session (so a terminal Ctrl-C reaches only the
launcher, which then stops the nodes in a chosen order: the recorder last),
and with PR_SET_PDEATHSIG=SIGTERM, so that even a launcher killed with
SIGKILL takes its nodes with it. Stopping is SIGTERM, then SIGKILL after a
grace period.
"""
from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:  # runs in the child between fork and exec
    try:
        ctypes.CDLL('libc.so.6', use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def executable(name: str) -> str:
    """Path of a node's console script: next to this Python first (the venv), else PATH."""
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else name


@dataclass
class NodeProcess:
    name: str
    argv: list
    proc: subprocess.Popen | None = None
    log_path: Path | None = None


@dataclass
class ProcessGroup:
    """The processes of one run."""

    env: dict
    log_dir: Path
    nodes: list = field(default_factory=list)

    def start(self, name: str, argv: list) -> NodeProcess:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log_path = self.log_dir / f"{name.replace('/', '.')}.log"
        log = open(log_path, 'wb')
        proc = subprocess.Popen(argv, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True,
                                preexec_fn=_die_with_parent)
        log.close()
        node = NodeProcess(name, argv, proc, log_path)
        self.nodes.append(node)
        return node

    def restart(self, node: NodeProcess) -> NodeProcess:
        """Start ``node`` again with the same command line (its log is appended to)."""
        log = open(node.log_path, 'ab')
        log.write(b'\n--- respawned ---\n')
        log.flush()
        node.proc = subprocess.Popen(node.argv, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL, start_new_session=True,
                                     preexec_fn=_die_with_parent)
        log.close()
        return node

    def get(self, name: str) -> NodeProcess:
        return next(n for n in self.nodes if n.name == name)

    def wait_any_exit(self, names, timeout_s: float | None = None, poll_s: float = 0.05):
        """Wait until one of ``names`` exits (or any other node dies); return its NodeProcess."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while deadline is None or time.monotonic() < deadline:
            for n in self.nodes:
                if n.proc.poll() is not None and (n.name in names or n.proc.returncode != 0):
                    return n
            time.sleep(poll_s)
        return None

    def stop(self, order=None, grace_s: float = 5.0) -> dict:
        """Stop nodes in ``order`` (names; the rest after), escalating; return exit codes."""
        order = list(order or [])
        ordered = [self.get(n) for n in order if any(x.name == n for x in self.nodes)]
        ordered += [n for n in self.nodes if n not in ordered]
        for n in ordered:
            self._stop_one(n, grace_s)
        return {n.name: n.proc.returncode for n in self.nodes}

    @staticmethod
    def _stop_one(n: NodeProcess, grace_s: float) -> None:
        # SIGTERM, not SIGINT: a node still importing (no handler yet) then ends silently by the
        # default action instead of printing a KeyboardInterrupt traceback; once started, its
        # handler (orbit_gnc.ros.spin.StopRequest) treats both alike.
        for sig in (signal.SIGTERM, signal.SIGKILL):
            if n.proc.poll() is not None:
                return
            try:
                os.kill(n.proc.pid, sig)
            except ProcessLookupError:
                return
            try:
                n.proc.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                continue

    def tail(self, name: str, lines: int = 20) -> str:
        path = self.get(name).log_path
        text = path.read_text(errors='replace') if path and path.exists() else ''
        return '\n'.join(text.splitlines()[-lines:])
