#!/usr/bin/env python3
"""The WebGL page's input, in a real browser (CTest's webgl_interaction; docs/webgl.md).

Drives headless chromium (WebGL2 on SwiftShader) over the DevTools protocol on a pipe
(--remote-debugging-pipe: fd 3 in, fd 4 out, NUL-separated JSON; no websocket, no package),
sending real mouse, wheel and key events to a page prt-render --html wrote, and reads the
canvas back (gl.readPixels: the page keeps its drawing buffer) to check what each did:

  right drag of 120 px  -> the environment at 60 degrees, the canvas bit for bit that of the page
                           opened at #rotate=60 (the same JS rotation, the same GPU)
  -> x 6                -> 90 degrees, == #rotate=90
  left drag             -> the camera orbits: the canvas changes, the angle does not
  wheel                 -> zooms in: more pixels covered (background off)
  B, +                  -> background off (corners black), exposure +0.5 EV
  M                     -> the next mode: the canvas changes, == #mode=1
  R                     -> back to the first frame, bit for bit

Usage: interaction.py BIN_DIR SOURCE_DIR (BIN_DIR holding prt and prt-render). Exits 77 (CTest:
skipped) without chromium or prt-render.
"""
import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77


def main():
    bin_dir, source = sys.argv[1], sys.argv[2]
    chromium = os.environ.get("PRT_CHROMIUM") or next(
        (c for c in ("chromium", "chromium-browser", "google-chrome") if shutil.which(c)), None)
    if not chromium:
        print("SKIPPED: no chromium on PATH (apt-get install chromium; make test installs it)")
        return SKIP
    if not os.path.exists(os.path.join(bin_dir, "prt-render")):
        print("SKIPPED: no prt-render in %s (OSMesa's libosmesa6-dev was missing at configure time)" % bin_dir)
        return SKIP
    tmp = tempfile.mkdtemp(prefix="prt-webgl-interaction-")
    try:
        return run(bin_dir, source, chromium, tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print("ok:", what)


def run(bin_dir, source, chromium, tmp):
    prt, render = os.path.join(bin_dir, "prt"), os.path.join(bin_dir, "prt-render")
    mesh = os.path.join(source, "tests", "data", "meshes", "teapot_1k.obj")
    env = os.path.join(source, "data", "env", "studio.exr")
    for kind, extra in (("unshadowed", []), ("shadowed", ["--samples", "64"])):
        subprocess.run([prt, "bake", "--mesh", mesh, "--env", env, "--type", kind, "-o", os.path.join(tmp, kind)] + extra,
                       check=True, capture_output=True)
    page = os.path.join(tmp, "page.html")
    subprocess.run([render, "--mesh", mesh, "--light", os.path.join(tmp, "shadowed", "light.txt"),
                    "--mode", "shadowed=" + os.path.join(tmp, "shadowed", "transport.prtt"),
                    "--mode", "unshadowed=" + os.path.join(tmp, "unshadowed", "transport.prtt"),
                    "--background", "--width", "256", "--height", "256", "--html", page], check=True, capture_output=True)

    b = Browser(chromium, os.path.join(tmp, "profile"))
    try:
        url = "file://" + page

        def canvas():
            # The canvas's RGBA bytes as base64, and how many pixels are not black.
            v = b.eval("""(() => {
              const c = document.getElementById('prt-canvas'), gl = c.getContext('webgl2');
              const px = new Uint8Array(c.width * c.height * 4);
              gl.readPixels(0, 0, c.width, c.height, gl.RGBA, gl.UNSIGNED_BYTE, px);
              let covered = 0, s = '';
              for (let i = 0; i < px.length; i += 4) if (px[i] || px[i + 1] || px[i + 2]) ++covered;
              for (let i = 0; i < px.length; i += 8192) s += String.fromCharCode.apply(null, px.subarray(i, i + 8192));
              return JSON.stringify({covered, pixels: btoa(s), corner: [px[0], px[1], px[2]]});
            })()""")
            return json.loads(v)

        def label(name):
            return b.eval("document.getElementById('%s').textContent" % name)

        def opened(fragment):
            b.open(url + "#" + fragment)
            return canvas()

        b.open(url)
        first = canvas()
        check(first["covered"] == 256 * 256, "the first frame is drawn, the background behind the teapot")

        b.drag(100, 128, 120, 0, button="right")
        check(label("prt-angle-value") == "60\u00b0", "right drag of 120 px turns the environment to 60 degrees")
        turned = canvas()
        check(turned["pixels"] != first["pixels"], "... and the picture changes")
        for _ in range(6):
            b.key("ArrowRight", "ArrowRight", 39)
        check(label("prt-angle-value") == "90\u00b0", "-> six times turns it on to 90 degrees")
        at90 = canvas()
        b.drag(100, 128, 60, 20, button="left")
        orbited = canvas()
        check(label("prt-angle-value") == "90\u00b0" and orbited["pixels"] != at90["pixels"],
              "left drag orbits the camera, the environment stays")
        b.key("b", "KeyB", 66)
        before_zoom = canvas()
        check(before_zoom["corner"] == [0, 0, 0] and before_zoom["covered"] < 256 * 256 // 2,
              "B turns the background off (covered %d)" % before_zoom["covered"])
        for _ in range(3):
            b.wheel(128, 128, -100)
        zoomed = canvas()
        check(zoomed["covered"] > before_zoom["covered"] * 1.3,
              "the wheel zooms in (covered %d -> %d)" % (before_zoom["covered"], zoomed["covered"]))
        b.key("+", "Equal", 187)
        check(label("prt-exposure-value") == "+0.50 EV", "+ raises the exposure by 0.5 EV")
        b.key("m", "KeyM", 77)
        check(b.eval("document.getElementById('prt-mode').value") == "1", "M selects the next transport")
        b.key("r", "KeyR", 82)
        check(b.eval("document.getElementById('prt-mode').value") == "1", "R keeps the transport")
        reset_unshadowed = canvas()
        b.key("m", "KeyM", 77)
        reset = canvas()
        check(reset["pixels"] == first["pixels"], "R, then M back to the first mode: the first frame, bit for bit")
        errors = b.errors()

        # The same states opened from the URL: the input's state is the URL's, bit for bit.
        check(opened("rotate=60")["pixels"] == turned["pixels"], "the right drag's frame == #rotate=60")
        check(opened("mode=unshadowed")["pixels"] == reset_unshadowed["pixels"], "M's frame after R == #mode=unshadowed")
        check(opened("rotate=90")["pixels"] == at90["pixels"], "the arrows' frame == #rotate=90")
        errors += b.errors()
        check(not errors, "no console error or exception: %s" % errors)
    finally:
        b.close()
    return 0


class Browser:
    def __init__(self, chromium, profile):
        r_in, self._w = os.pipe()
        self._r, w_out = os.pipe()

        def fds():
            os.dup2(r_in, 3)
            os.dup2(w_out, 4)

        # --no-sandbox: chromium refuses to run as root without it (CI containers); the page is ours.
        self.proc = subprocess.Popen(
            [chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
             "--disable-dev-shm-usage", "--hide-scrollbars", "--user-data-dir=" + profile, "--remote-debugging-pipe",
             "--window-size=256,400"],
            preexec_fn=fds, pass_fds=(3, 4), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(r_in)
        os.close(w_out)
        self._buf, self._id, self._events = b"", 0, []
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
        self.call("Runtime.enable", session=True)
        self.call("Page.enable", session=True)
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": 256, "height": 400, "deviceScaleFactor": 1, "mobile": False}, session=True)

    def _recv(self, deadline):
        while b"\0" not in self._buf:
            if time.time() > deadline:
                raise TimeoutError("chromium did not answer within 60 s")
            chunk = os.read(self._r, 1 << 16)
            if not chunk:
                raise RuntimeError("chromium closed the pipe")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method, params=None, session=False):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.time() + 60
        while True:
            r = self._recv(deadline)
            if r.get("id") == self._id:
                if "error" in r:
                    raise RuntimeError("%s: %s" % (method, r["error"]))
                return r.get("result", {})
            self._events.append(r)

    def eval(self, expr):
        r = self.call("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True}, session=True)
        if "exceptionDetails" in r:
            raise RuntimeError("page: %s" % r["exceptionDetails"])
        return r["result"].get("value")

    def open(self, url):
        # Through about:blank: a new fragment alone would not load the page afresh.
        self.call("Page.navigate", {"url": "about:blank"}, session=True)
        self.call("Page.navigate", {"url": url}, session=True)
        deadline = time.time() + 60
        while True:
            state = self.eval("document.readyState === 'complete' && location.href === %s ? document.documentElement.dataset.prtState || '' : ''"
                              % json.dumps(url))
            if state in ("drawn", "error"):
                break
            if time.time() > deadline:
                raise TimeoutError("the page did not draw within 60 s")
            time.sleep(0.05)
        if state != "drawn":
            raise AssertionError("the page failed: " + self.eval("document.getElementById('prt-status').textContent"))
        self.frame()

    def frame(self):
        # Input is drawn at the next animation frame: wait for two.
        self.eval("new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def drag(self, x, y, dx, dy, button):
        buttons = 1 if button == "left" else 2
        self.call("Input.dispatchMouseEvent", dict(type="mousePressed", x=x, y=y, button=button, buttons=buttons, clickCount=1), session=True)
        for i in range(1, 11):
            self.call("Input.dispatchMouseEvent", dict(type="mouseMoved", x=x + dx * i / 10, y=y + dy * i / 10, button=button,
                                                       buttons=buttons), session=True)
        self.call("Input.dispatchMouseEvent", dict(type="mouseReleased", x=x + dx, y=y + dy, button=button, buttons=0, clickCount=1),
                  session=True)
        self.frame()

    def wheel(self, x, y, delta):
        self.call("Input.dispatchMouseEvent", dict(type="mouseWheel", x=x, y=y, deltaX=0, deltaY=delta), session=True)
        self.frame()

    def key(self, key, code, vk):
        for t in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", dict(type=t, key=key, code=code, windowsVirtualKeyCode=vk,
                                                     text=key if len(key) == 1 and t == "keyDown" else ""), session=True)
        self.frame()

    def errors(self):
        out = []
        for e in self._events:
            m = e.get("method")
            if m == "Runtime.exceptionThrown":
                out.append(e["params"]["exceptionDetails"].get("text", "exception"))
            elif m == "Runtime.consoleAPICalled" and e["params"]["type"] in ("error", "warning", "assert"):
                out.append(" ".join(str(a.get("value")) for a in e["params"]["args"]))
        self._events = []
        return out

    def close(self):
        try:
            self.call("Browser.close")
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


if __name__ == "__main__":
    sys.exit(main())
