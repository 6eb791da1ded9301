"""A tofslam view protocol client (docs/view_protocol.md) for the tests and the bench: applies
snapshots and deltas to a dict key -> (r, g, b, flags), keeps the last JSON message of each type.
Uses Debian's python3-websockets (asyncio client)."""
import asyncio
import json
import struct
import time

import websockets

HEADER = struct.Struct('<BBHId')  # type, version, reserved, map_seq, wall_s
PROTOCOL = 1


class ViewState:
    def __init__(self):
        self.voxels = {}
        self.resolution_m = None
        self.snapshots = 0
        self.deltas = 0
        self.images = 0
        self.last = {}          # type -> last JSON message
        self.counts = {}        # type -> messages received
        self.bytes_after_snapshot = 0
        self.delta_lag_s = []   # receive wall time - the delta's insertion wall time
        self.pose_lag_s = []
        self.map_seq = None
        self.ended = False

    def apply(self, message):
        now = time.time()
        if isinstance(message, str):
            m = json.loads(message)
            t = m['type']
            self.last[t] = m
            self.counts[t] = self.counts.get(t, 0) + 1
            if self.snapshots:
                self.bytes_after_snapshot += len(message)
            if t == 'pose':
                self.pose_lag_s.append(now - m['wall_s'])
            if t == 'end':
                self.ended = True
            return
        kind, version, _, seq, wall_s = HEADER.unpack_from(message, 0)
        assert version == PROTOCOL, version
        if kind == 1:
            self.resolution_m, n = struct.unpack_from('<fI', message, 16)
            assert len(message) == 24 + 10 * n, (len(message), n)
            self.voxels = {}
            for i in range(n):
                kx, ky, kz, r, g, b, f = struct.unpack_from('<HHHBBBB', message, 24 + 10 * i)
                self.voxels[(kx, ky, kz)] = (r, g, b, f)
            self.snapshots += 1
            self.bytes_after_snapshot = 0
            self.map_seq = seq
        elif kind == 2:
            nset, nfree = struct.unpack_from('<II', message, 16)
            assert len(message) == 24 + 10 * nset + 6 * nfree
            o = 24
            for _ in range(nset):
                kx, ky, kz, r, g, b, f = struct.unpack_from('<HHHBBBB', message, o)
                self.voxels[(kx, ky, kz)] = (r, g, b, f)
                o += 10
            for _ in range(nfree):
                key = struct.unpack_from('<HHH', message, o)
                assert key in self.voxels, ('freed a voxel the client does not hold', key)
                del self.voxels[key]
                o += 6
            assert self.map_seq is not None and seq == self.map_seq + 1, (seq, self.map_seq)
            self.map_seq = seq
            self.deltas += 1
            self.bytes_after_snapshot += len(message)
            self.delta_lag_s.append(now - wall_s)
        elif kind == 3:
            self.images += 1
            if self.snapshots:
                self.bytes_after_snapshot += len(message)
        else:
            raise AssertionError('unknown binary type %d' % kind)


async def collect(url, until_end=True, timeout_s=60.0, state=None, extra_headers=None):
    """Connects and applies messages until the 'end' message (or the timeout / close)."""
    state = state or ViewState()
    deadline = time.time() + timeout_s
    async with websockets.connect(url, max_size=None, extra_headers=extra_headers) as ws:
        while time.time() < deadline:
            try:
                message = await asyncio.wait_for(ws.recv(), timeout=max(0.05, deadline - time.time()))
            except (asyncio.TimeoutError, websockets.ConnectionClosed):
                break
            state.apply(message)
            if until_end and state.ended:
                break
    return state
