"""The browser view's server end to end, as an operator's client sees it (real binaries in child
processes, Debian's python3-websockets as the client):
 - a client following a slam_live replay from its start ends with exactly the voxels of the final
   map.ot (read back by map_view), and a second client that stops reading for a while does too;
 - wrong or missing token: refused (401) with no data; map_view refuses a public bind without one;
 - malformed requests (unknown paths, traversal, huge headers, bad WebSocket frames, a flood of
   connections) get an error and the server keeps serving.
Usage: view_server_test.py BIN_DIR (the build's bin/); run by ctest."""
import asyncio
import json
import os
import socket
import subprocess
import sys
import shutil
import tempfile
import time
import unittest
import urllib.error
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import view_client  # noqa: E402
import websockets  # noqa: E402

WEB = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'apps', 'view', 'web')
BIN = None
RUN = None  # a short simulated corridor run, made once


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def wait_listening(port, proc, timeout_s=20.0):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        if proc.poll() is not None:
            raise AssertionError('server exited with %s' % proc.returncode)
        try:
            with socket.create_connection(('127.0.0.1', port), timeout=0.2):
                return
        except OSError:
            time.sleep(0.05)
    raise AssertionError('server did not listen on %d' % port)


def http_get(port, path, headers=None, timeout=5):
    req = urllib.request.Request('http://127.0.0.1:%d%s' % (port, path), headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.read()


SCRATCH = []  # temporary folders, removed by tearDownModule


def tearDownModule():
    for d in SCRATCH:
        shutil.rmtree(d, ignore_errors=True)


def make_run():
    global RUN
    if RUN is None:
        SCRATCH.append(tempfile.mkdtemp(prefix='view-run-'))
        out = SCRATCH[-1] + '/corridor'
        subprocess.run([BIN + '/tofslam_simulate', '--scenario', 'corridor_loop', '--seed', '4',
                        '--duration', '6', '--out', out], check=True, capture_output=True)
        RUN = out
    return RUN


class MapViewServer:
    """map_view on a map.ot, stopped with SIGTERM."""

    def __init__(self, map_path, extra=()):
        self.port = free_port()
        self.proc = subprocess.Popen([BIN + '/map_view', map_path, '--serve', str(self.port)] + list(extra),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        wait_listening(self.port, self.proc)

    def close(self):
        self.proc.terminate()
        self.proc.wait(timeout=10)
        self.proc.stderr.close()


class ViewServerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        run = make_run()
        cls.out = tempfile.mkdtemp(prefix='view-live-')
        SCRATCH.append(cls.out)
        port = free_port()
        # Replay at 2x with the view on; the server lingers so late readers get the final state.
        proc = subprocess.Popen([BIN + '/slam_live', '--source', 'replay:' + run, '--rate', '2',
                                 '--out', cls.out, '--serve', '127.0.0.1:%d' % port,
                                 '--serve-linger', '6', '--no-status'],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wait_listening(port, proc)
        url = 'ws://127.0.0.1:%d/ws' % port

        async def follow():
            return await view_client.collect(url, timeout_s=60)

        async def slow():
            # Reads the first messages, then nothing for 2 s, then reads to the end.
            state = view_client.ViewState()
            async with websockets.connect(url, max_size=None, max_queue=1, read_limit=2 ** 12) as ws:
                for _ in range(3):
                    state.apply(await ws.recv())
                await asyncio.sleep(2.0)
                while not state.ended:
                    state.apply(await asyncio.wait_for(ws.recv(), 30))
            return state

        async def both():
            return await asyncio.gather(follow(), slow())

        cls.live, cls.slow = asyncio.run(both())
        proc.wait(timeout=60)
        cls.live_exit = proc.returncode

    def final_map(self):
        server = MapViewServer(self.out + '/map.ot')
        try:
            return asyncio.run(view_client.collect('ws://127.0.0.1:%d/ws' % server.port, timeout_s=20))
        finally:
            server.close()

    def test_stream_ends_with_the_final_map(self):
        self.assertEqual(self.live_exit, 0)
        self.assertTrue(self.live.ended)
        # The empty map at the start, then one whole map per rebuild after a loop correction
        # (live_stats.json map_rebuilds; the last solve at the end makes at least one), and one
        # more each time this client fell behind on a loaded machine (view_resnapshots counts
        # those of both clients).
        with open(self.out + '/live_stats.json') as f:
            stats = json.load(f)
        rebuilds = stats['map_rebuilds']
        self.assertGreaterEqual(rebuilds, 1)
        self.assertGreaterEqual(self.live.snapshots, 1 + rebuilds)
        self.assertLessEqual(self.live.snapshots, 1 + rebuilds + stats['view_resnapshots'])
        self.assertGreater(self.live.deltas, 5)
        # Poses stream during the run (how many depends on how many frames a loaded machine keeps).
        self.assertGreater(self.live.counts.get('pose', 0), 5)
        self.assertIn('trajectory', self.live.counts)
        self.assertIn('status', self.live.counts)
        self.assertGreater(self.live.images, 0)
        final = self.final_map()
        self.assertGreater(len(final.voxels), 500)
        self.assertEqual(self.live.voxels, final.voxels)
        self.assertEqual(self.live.last['end']['voxels'], len(final.voxels))

    def test_client_that_stopped_reading_ends_with_the_final_map(self):
        self.assertTrue(self.slow.ended)
        self.assertEqual(self.slow.voxels, self.final_map().voxels)

    def test_token_required_and_checked(self):
        server = MapViewServer(self.out + '/map.ot', ['--token', 's3cret'])
        try:
            for headers, path in [({}, '/'), ({}, '/view.js'), ({}, '/?token=wrong'),
                                  ({'Authorization': 'Bearer wrong'}, '/'),
                                  ({'Cookie': 'tofslam_token=s3creT'}, '/')]:
                status, body = http_get(server.port, path, headers)
                self.assertEqual(status, 401, (headers, path))
                self.assertNotIn(b'three', body)
            for url in ['ws://127.0.0.1:%d/ws' % server.port, 'ws://127.0.0.1:%d/ws?token=x' % server.port]:
                with self.assertRaises(websockets.InvalidStatusCode) as cm:
                    asyncio.run(view_client.collect(url, timeout_s=5))
                self.assertEqual(cm.exception.status_code, 401)
            status, body = http_get(server.port, '/?token=s3cret')
            self.assertEqual(status, 200)
            self.assertIn(b'three.min.js', body)
            state = asyncio.run(view_client.collect('ws://127.0.0.1:%d/ws?token=s3cret' % server.port,
                                                    timeout_s=10))
            self.assertGreater(len(state.voxels), 500)
            state = asyncio.run(view_client.collect(
                'ws://127.0.0.1:%d/ws' % server.port, timeout_s=10,
                extra_headers={'Cookie': 'tofslam_token=s3cret'}))
            self.assertGreater(len(state.voxels), 500)
        finally:
            server.close()
        # The token from the environment.
        env = dict(os.environ, TOFSLAM_VIEW_TOKEN='from-env')
        port = free_port()
        proc = subprocess.Popen([BIN + '/map_view', self.out + '/map.ot', '--serve', str(port)], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            wait_listening(port, proc)
            self.assertEqual(http_get(port, '/')[0], 401)
            self.assertEqual(http_get(port, '/?token=from-env')[0], 200)
        finally:
            proc.terminate()
            proc.wait(timeout=10)
        # Any other address than loopback without a token: refused at start.
        p = subprocess.run([BIN + '/map_view', self.out + '/map.ot', '--serve', '0.0.0.0:%d' % free_port()],
                           capture_output=True, text=True, timeout=20, env={'PATH': os.environ.get('PATH', '')})
        self.assertNotEqual(p.returncode, 0)
        self.assertIn('token', p.stderr)

    def test_malformed_requests_get_errors_and_the_server_keeps_serving(self):
        server = MapViewServer(self.out + '/map.ot')
        port = server.port
        try:
            served = []
            for f in ('index.html', 'view.js', 'view.css'):
                with open(os.path.join(WEB, f), 'rb') as fh:
                    served.append(fh.read())
            for path in ['/nope', '/../../../etc/passwd', '/%2e%2e/%2e%2e/etc/passwd', '/..%2f..%2fetc%2fpasswd',
                         '//etc/passwd', '/index.html/../../etc/passwd', '/view.js%00.html', '/../view.js',
                         '/web/view.js', '/%2fetc%2fpasswd']:
                status, body = http_get(port, path)
                self.assertNotIn(b'root:', body, path)
                # Either an error or one of the listed files (civetweb decodes %00 and cleans
                # "/../x" to "/x" before the lookup): never anything else.
                self.assertTrue(status in (400, 404) or (status == 200 and body in served)
                                or (status == 200 and b'THREE' in body[:3000]), (path, status))
            # Raw requests: a huge header, a bad request line, a POST.
            for raw in [b'GET / HTTP/1.1\r\nHost: x\r\nX-Big: ' + b'a' * 100000 + b'\r\n\r\n',
                        b'\x00\xff garbage\r\n\r\n',
                        b'POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\n\r\nabc']:
                with socket.create_connection(('127.0.0.1', port), timeout=5) as s:
                    try:
                        s.sendall(raw)
                        reply = s.recv(4096)
                    except (ConnectionResetError, BrokenPipeError):
                        reply = b''
                    self.assertFalse(reply.startswith(b'HTTP/1.1 200'), raw[:30])
            # A WebSocket that sends bad frames (reserved opcode, unmasked, oversized length).
            key = b'dGhlIHNhbXBsZSBub25jZQ=='
            for frame in [b'\x8f\x80\x00\x00\x00\x00', b'\x82\x05hello', b'\x82\xff' + b'\xff' * 8]:
                with socket.create_connection(('127.0.0.1', port), timeout=5) as s:
                    s.sendall(b'GET /ws HTTP/1.1\r\nHost: x\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n'
                              b'Sec-WebSocket-Key: ' + key + b'\r\nSec-WebSocket-Version: 13\r\n\r\n')
                    self.assertTrue(s.recv(4096).startswith(b'HTTP/1.1 101'))
                    try:
                        s.sendall(frame)
                    except (ConnectionResetError, BrokenPipeError):
                        pass
            # A flood: many idle TCP connections and more WebSocket clients than allowed.
            idle = [socket.create_connection(('127.0.0.1', port), timeout=5) for _ in range(60)]

            async def many():
                conns = []
                refused = 0
                for _ in range(24):
                    try:
                        conns.append(await websockets.connect('ws://127.0.0.1:%d/ws' % port, max_size=None,
                                                              open_timeout=20))
                    except (websockets.InvalidHandshake, OSError, asyncio.TimeoutError):
                        refused += 1
                for c in conns:
                    await c.close()
                return len(conns), refused
            for s in idle:
                s.close()
            accepted, refused = asyncio.run(many())
            self.assertGreaterEqual(accepted, 8)
            self.assertLessEqual(accepted, 16)
            # Still serving, with the full map.
            time.sleep(0.5)
            status, _ = http_get(port, '/', timeout=15)
            self.assertEqual(status, 200)
            state = asyncio.run(view_client.collect('ws://127.0.0.1:%d/ws' % port, timeout_s=15))
            self.assertGreater(len(state.voxels), 500)
            self.assertIsNone(server.proc.poll())
        finally:
            server.close()


if __name__ == '__main__':
    BIN = sys.argv.pop(1)
    unittest.main(verbosity=2)
