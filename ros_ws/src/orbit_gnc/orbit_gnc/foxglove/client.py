"""A minimal Foxglove WebSocket client (stdlib only): what the tests use to watch a live view.

It speaks the protocol the Foxglove app speaks to ``foxglove-sdk``'s server
(subprotocol ``foxglove.sdk.v1``): the HTTP upgrade, then JSON text frames
(``serverInfo``, ``advertise``, ``unadvertise``, ``status``; ``subscribe`` and
``unsubscribe`` from the client) and binary frames (opcode 1: message data
``u32 subscription id, u64 log time [ns], payload``; opcode 2: server time
``u64 [ns]``). Everything is read in the caller's thread (:meth:`pump`), so a
test decides how long to wait for what.
"""
from __future__ import annotations

import base64
import json
import os
import re
import socket
import struct
import time
from dataclasses import dataclass, field

SUBPROTOCOL = 'foxglove.sdk.v1'


class ProtocolError(RuntimeError):
    """The server broke the WebSocket or Foxglove protocol."""


@dataclass
class Channel:
    """An advertised channel: topic, message encoding and the schema that decodes it."""

    id: int
    topic: str
    encoding: str
    schema_name: str
    schema_encoding: str
    schema: bytes          # ros2msg text as UTF-8; protobuf: the FileDescriptorSet bytes


@dataclass
class Message:
    channel: Channel
    log_time_ns: int
    data: bytes


@dataclass
class FoxgloveClient:
    """Connect with :meth:`connect`; :meth:`pump` reads frames for a while."""

    host: str = '127.0.0.1'
    port: int = 8765
    channels: dict = field(default_factory=dict)          # id -> Channel
    messages: list = field(default_factory=list)          # Message, in arrival order
    times_ns: list = field(default_factory=list)          # server time broadcasts
    server_info: dict | None = None
    statuses: list = field(default_factory=list)
    _sock: socket.socket | None = None
    _buf: bytearray = field(default_factory=bytearray)   # received, from _pos on unread
    _pos: int = 0
    _subs: dict = field(default_factory=dict)             # subscription id -> channel id
    _next_sub: int = 1
    _retry: dict = field(default_factory=dict)            # channel id -> when to subscribe again
    refused: int = 0                                      # subscriptions the server refused (counted)

    # -- connection ------------------------------------------------------------
    def connect(self, timeout_s: float = 30.0, give_up=None) -> 'FoxgloveClient':
        """Open the connection, retrying while the server is not up yet (for ``timeout_s``,
        or until ``give_up()`` holds)."""
        end = time.monotonic() + timeout_s
        while True:
            try:
                self._sock = socket.create_connection((self.host, self.port), timeout=2.0)
                break
            except OSError:
                if time.monotonic() > end or (give_up is not None and give_up()):
                    raise
                time.sleep(0.1)
        key = base64.b64encode(os.urandom(16)).decode()
        self._sock.sendall((f'GET / HTTP/1.1\r\nHost: {self.host}:{self.port}\r\n'
                            'Upgrade: websocket\r\nConnection: Upgrade\r\n'
                            f'Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n'
                            f'Sec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n').encode())
        while b'\r\n\r\n' not in self._buf:
            chunk = self._sock.recv(4096)
            if not chunk:
                raise ProtocolError('connection closed during the WebSocket handshake')
            self._buf += chunk
        head, rest = bytes(self._buf).split(b'\r\n\r\n', 1)
        self._buf, self._pos = bytearray(rest), 0
        status = head.split(b'\r\n', 1)[0]
        if b' 101 ' not in status + b' ':
            raise ProtocolError(f'handshake refused: {status.decode(errors="replace")}')
        return self

    def close(self) -> None:
        if self._sock is not None:
            try:
                self._send(0x8, b'')
            except OSError:
                pass
            self._sock.close()
            self._sock = None

    # -- requests --------------------------------------------------------------
    def subscribe(self, channel_ids) -> None:
        """Subscribe to these channels (ids); messages then arrive in :attr:`messages`."""
        subs = []
        for cid in channel_ids:
            if cid in self._subs.values():
                continue
            self._subs[self._next_sub] = cid
            subs.append({'id': self._next_sub, 'channelId': cid})
            self._next_sub += 1
        if subs:
            self._send(0x1, json.dumps({'op': 'subscribe', 'subscriptions': subs}).encode())

    def subscribe_all(self) -> None:
        self.subscribe(sorted(self.channels))

    def by_topic(self, topic: str) -> list:
        return [m for m in self.messages if m.channel.topic == topic]

    def topics(self) -> set:
        return {c.topic for c in self.channels.values()}

    # -- reading ---------------------------------------------------------------
    def pump(self, timeout_s: float, until=None, subscribe_new: bool = False) -> bool:
        """Read frames for up to ``timeout_s`` or until ``until()`` holds; True if it held.

        ``subscribe_new``: subscribe to every channel as soon as it is advertised.
        """
        end = time.monotonic() + timeout_s
        while True:
            if until is not None and until():
                return True
            due = [cid for cid, t in self._retry.items() if t <= time.monotonic()]
            if due:
                for cid in due:
                    del self._retry[cid]
                self.subscribe([cid for cid in due if cid in self.channels])
            left = end - time.monotonic()
            if left <= 0:
                return until() if until is not None else False
            frame = self._frame(min(left, 0.2))
            if frame is None:
                continue
            opcode, payload = frame
            if opcode == 0x1:
                self._on_text(json.loads(payload), subscribe_new)
            elif opcode == 0x2:
                self._on_binary(payload)
            elif opcode == 0x8:
                raise ProtocolError('server closed the connection')

    def _on_text(self, msg: dict, subscribe_new: bool) -> None:
        op = msg.get('op')
        if op == 'serverInfo':
            self.server_info = msg
        elif op == 'advertise':
            new = []
            for c in msg['channels']:
                enc = c.get('schemaEncoding', '')
                raw = c.get('schema', '')
                schema = base64.b64decode(raw) if enc in ('protobuf', 'flatbuffer') else raw.encode()
                self.channels[c['id']] = Channel(c['id'], c['topic'], c['encoding'],
                                                 c.get('schemaName', ''), enc, schema)
                new.append(c['id'])
            if subscribe_new:
                self.subscribe(new)
        elif op == 'unadvertise':
            for cid in msg.get('channelIds', []):
                self.channels.pop(cid, None)
        elif op == 'status':
            self.statuses.append(msg)
            # foxglove-sdk 0.30 can refuse a subscription sent the instant a channel is
            # advertised ('Unknown channel ID: N': the channel is advertised before it is
            # registered); subscribe to it again a moment later, as a user would.
            found = re.search(r'[Uu]nknown channel ID: (\d+)', msg.get('message', ''))
            if found:
                self.refused += 1
                cid = int(found.group(1))
                for sub_id in [k for k, v in self._subs.items() if v == cid]:
                    del self._subs[sub_id]
                self._retry[cid] = time.monotonic() + 0.05

    def _on_binary(self, payload: bytes) -> None:
        if not payload:
            raise ProtocolError('empty binary frame')
        if payload[0] == 1:
            sub_id, log_time = struct.unpack_from('<IQ', payload, 1)
            cid = self._subs.get(sub_id)
            if cid is not None and cid in self.channels:
                self.messages.append(Message(self.channels[cid], log_time, payload[13:]))
        elif payload[0] == 2:
            self.times_ns.append(struct.unpack_from('<Q', payload, 1)[0])

    # -- WebSocket framing -------------------------------------------------------
    def _send(self, opcode: int, payload: bytes) -> None:
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 1 << 16:
            head += bytes([0x80 | 126]) + struct.pack('>H', n)
        else:
            head += bytes([0x80 | 127]) + struct.pack('>Q', n)
        masked = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self._sock.sendall(head + mask + masked)

    def _need(self, n: int, deadline: float) -> bool:
        """At least ``n`` unread bytes (reading until ``deadline``)?"""
        while len(self._buf) - self._pos < n:
            if self._pos > (1 << 20) or self._pos > len(self._buf) // 2:
                del self._buf[:self._pos]   # drop what was read (rarely: reads stay O(n))
                self._pos = 0
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self._sock.settimeout(left)
            try:
                chunk = self._sock.recv(1 << 16)
            except socket.timeout:
                return False
            if not chunk:
                raise ProtocolError('connection closed by the server')
            self._buf += chunk
        return True

    def _frame(self, timeout_s: float):
        """One complete message (fragments joined): (opcode, payload), or None on timeout."""
        deadline = time.monotonic() + timeout_s
        opcode, parts = None, []
        while True:
            if not self._need(2, deadline):
                if opcode is None:
                    return None
                deadline = time.monotonic() + 5.0   # a started message: wait for its end
                continue
            b0, b1 = self._buf[self._pos], self._buf[self._pos + 1]
            n, off = b1 & 0x7F, 2
            if n == 126:
                if not self._need(4, deadline + 5.0):
                    raise ProtocolError('truncated frame header')
                n, off = struct.unpack_from('>H', self._buf, self._pos + 2)[0], 4
            elif n == 127:
                if not self._need(10, deadline + 5.0):
                    raise ProtocolError('truncated frame header')
                n, off = struct.unpack_from('>Q', self._buf, self._pos + 2)[0], 10
            if b1 & 0x80:
                raise ProtocolError('the server masked a frame')
            if not self._need(off + n, time.monotonic() + 10.0):
                raise ProtocolError('truncated frame')
            start = self._pos + off
            payload = bytes(self._buf[start:start + n])
            self._pos = start + n
            op = b0 & 0x0F
            if op == 0x9:              # ping: answer, keep reading
                self._send(0xA, payload)
                continue
            if op == 0xA:
                continue
            if op != 0x0:
                opcode = op
            parts.append(payload)
            if b0 & 0x80:
                return opcode, b''.join(parts)
