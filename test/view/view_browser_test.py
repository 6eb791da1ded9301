"""The page in a real browser: headless Chromium (Debian's `chromium`, WebGL through SwiftShader)
opens slam_live's view during a replay; over the DevTools protocol (python3-websockets) the test
waits until the page has the final map, then checks that the page reports the voxel count and
the pose a protocol client received, and that a screenshot is not blank.
Skips (exit 0, message) when chromium is absent. Usage: view_browser_test.py BIN_DIR [SHOT.png]"""
import asyncio
import base64
import collections
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import view_client  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
import png_decode  # noqa: E402
import websockets  # noqa: E402
from view_server_test import free_port, wait_listening  # noqa: E402

CHROMIUM_FLAGS = ['--headless', '--no-sandbox', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
                  '--disable-background-networking', '--disable-component-update', '--disable-sync',
                  '--no-first-run', '--window-size=1280,800']


def png_pixels(png):
    """RGB(A) 8-bit PNG -> (width, height, channels, rows of bytes): enough to judge blankness."""
    width, height, bpp, ch, raw = png_decode.png_raw(png)
    assert bpp == ch, 'want an 8-bit image'
    stride = width * ch
    return width, height, ch, [raw[y * stride:(y + 1) * stride] for y in range(height)]


class Cdp:
    """A minimal DevTools protocol session on one page target."""

    def __init__(self, ws):
        self.ws, self.next_id = ws, 0

    async def call(self, method, **params):
        self.next_id += 1
        await self.ws.send(json.dumps({'id': self.next_id, 'method': method, 'params': params}))
        while True:
            m = json.loads(await self.ws.recv())
            if m.get('id') == self.next_id:
                if 'error' in m:
                    raise AssertionError(m['error'])
                return m['result']

    async def evaluate(self, expression):
        r = await self.call('Runtime.evaluate', expression=expression, returnByValue=True)
        return r['result'].get('value')


def main():
    bin_dir = sys.argv[1]
    shot_path = sys.argv[2] if len(sys.argv) > 2 else None
    chromium = shutil.which('chromium') or shutil.which('chromium-browser')
    if not chromium:
        print('SKIP: chromium is not installed (scripts/setup.sh --test-deps installs it)')
        return 0
    scratch = []  # temporary folders, removed at the end
    run = os.environ.get('TOFSLAM_VIEW_RUN')
    if not run:
        scratch.append(tempfile.mkdtemp(prefix='view-run-'))
        run = scratch[-1] + '/corridor'
        subprocess.run([bin_dir + '/tofslam_simulate', '--scenario', 'corridor_loop', '--seed', '4',
                        '--duration', '6', '--out', run], check=True, capture_output=True)
    out = tempfile.mkdtemp(prefix='view-browser-')
    scratch.append(out)
    port, cdp_port = free_port(), free_port()
    while cdp_port == port:  # two free ports, not one twice
        cdp_port = free_port()
    rate = os.environ.get('TOFSLAM_VIEW_RATE', '1')
    live = subprocess.Popen([bin_dir + '/slam_live', '--source', 'replay:' + run, '--rate', rate, '--out', out,
                             '--serve', '127.0.0.1:%d' % port, '--serve-linger', '60', '--no-status'],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    profile = tempfile.mkdtemp(prefix='view-chromium-')
    scratch.append(profile)
    browser = None
    try:
        wait_listening(port, live)
        browser = subprocess.Popen([chromium] + CHROMIUM_FLAGS + ['--user-data-dir=' + profile,
                                   '--remote-debugging-port=%d' % cdp_port, 'http://127.0.0.1:%d/' % port],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                   env=dict(os.environ, TMPDIR=profile))  # its scratch files too
        return asyncio.run(check(port, cdp_port, shot_path))
    finally:
        if browser:
            browser.terminate()
            browser.wait(timeout=20)
        live.terminate()
        live.wait(timeout=30)
        for d in scratch:
            shutil.rmtree(d, ignore_errors=True)


async def page_target(cdp_port):
    deadline = time.time() + 30
    while time.time() < deadline:
        try:
            with urllib.request.urlopen('http://127.0.0.1:%d/json/list' % cdp_port, timeout=2) as r:
                for t in json.load(r):
                    if t['type'] == 'page':
                        return t['webSocketDebuggerUrl']
        except OSError:
            pass
        await asyncio.sleep(0.2)
    raise AssertionError('no DevTools page target')


def is_robot_orange(c):
    r, g, b = c
    return r > 150 and r > g + 60 and g > b


async def check(port, cdp_port, shot_path):
    t0 = time.time()
    client = asyncio.ensure_future(view_client.collect('ws://127.0.0.1:%d/ws' % port, timeout_s=120))
    async with websockets.connect(await page_target(cdp_port), max_size=None) as ws:
        cdp = Cdp(ws)
        state = await client
        assert state.ended, 'the protocol client did not see the end of the run'
        want_voxels = len(state.voxels)
        p = state.last['pose']['p']
        want_pose = '%.2f %.2f %.2f' % tuple(p)
        data = {}
        deadline = time.time() + 40
        while time.time() < deadline:
            data = await cdp.evaluate('JSON.stringify(document.body.dataset)')
            data = json.loads(data) if data else {}
            if data.get('end') == '1' and data.get('voxels') == str(want_voxels) and data.get('pose') == want_pose:
                break
            await asyncio.sleep(0.5)
        print('page:', data)
        assert data.get('voxels') == str(want_voxels), (data.get('voxels'), want_voxels)
        assert data.get('pose') == want_pose, (data.get('pose'), want_pose)
        assert want_voxels > 500
        webgl = await cdp.evaluate("!!document.createElement('canvas').getContext('webgl')")
        assert webgl, 'no WebGL in this browser'
        await asyncio.sleep(1.0)  # a few rendered frames
        shot = base64.b64decode((await cdp.call('Page.captureScreenshot', format='png'))['data'])
    if shot_path:
        with open(shot_path, 'wb') as f:
            f.write(shot)
    w, h, ch, rows = png_pixels(shot)
    # Not blank: in the 3D area (below the bars, left of the inset) the map's voxels cover part of
    # the picture in several shades: pixels far from the background (its most common colour),
    # leaving out the orange robot marker, and more than a few distinct colours. (A count of
    # colours alone depends on how many keyframes a loaded machine made.)
    colours = collections.Counter()
    for y in range(120, h - 200, 4):
        r = rows[y]
        for x in range(0, w * 2 // 3, 4):
            colours[bytes(r[x * ch:x * ch + 3])] += 1
    background = colours.most_common(1)[0][0]
    drawn = sum(n for c, n in colours.items()
                if max(abs(a - b) for a, b in zip(c, background)) > 60 and not is_robot_orange(c))
    drawn_fraction = drawn / sum(colours.values())
    print('screenshot %dx%d, %d colours in the 3D area, %.1f%% drawn, %.1f s'
          % (w, h, len(colours), 100 * drawn_fraction, time.time() - t0))
    assert len(colours) > 20, len(colours)
    assert drawn_fraction > 0.004, drawn_fraction
    print('OK: page shows %d voxels and pose %s' % (want_voxels, want_pose))
    return 0


if __name__ == '__main__':
    sys.exit(main())
