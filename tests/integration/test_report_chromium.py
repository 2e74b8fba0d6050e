"""The report opens in headless Chromium: no console errors, no network requests, a non-blank page.

Chromium (Debian package ``chromium``) is driven over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: NUL-separated JSON on file descriptors 3 and 4), so the
test sees every request the page makes (``Network.requestWillBeSent``), every console
message and uncaught exception (``Runtime.consoleAPICalled``, ``Runtime.exceptionThrown``,
``Log.entryAdded``) and takes the screenshot (``Page.captureScreenshot``), with no
Python dependency beyond the standard library. The session fixture installs chromium
with apt-get when it is missing (as root, with a timeout) and otherwise skips with the
reason. The detector itself is checked on a page that does make a request and log an
error, so a silent browser cannot pass the test.

The verdict section is measured at 1400 px (DevTools ``Runtime.evaluate``): its tables stay
inside the page and no verdict cell wraps. The whole page is then cut into its parts (the
top: header and contents; the verdict block; every section) and each is screenshot at
1400 px into a ``report_screenshots*/screenshots`` folder under pytest's temporary
directory (the path is printed; CI keeps it as an artifact, e.g. with ``--basetemp``);
the test fails on a part reaching beyond the page, a wrapped verdict cell, a heading
showing a raw dict or JSON, or a colour bar of the report's figures without a label
with a unit. Each of these detectors is first shown to fire on a page with the fault.

The full input set is one synthesised dynamometer record of F8 (4 engagements per
condition), its identification, a saved bench run of F8 with traces, the C180 vehicle
file (launched by the report), a rated synthetic launch campaign (3 launches), a bench
programme of 30 engagements and a 4 x 4 judder map; the partial set is the bench run alone.
"""

from __future__ import annotations

import base64
import io
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from judderlab.cli import main
from judderlab.report.model import SECTION_KEYS

CHROMIUM = "/usr/bin/chromium"
INSTALL_TIMEOUT = 900  # [s] apt-get on a slow mirror; CI's budget is tight but a skip loses the test


@pytest.fixture(scope="session")
def chromium():
    """Path of a headless-capable chromium; installed with apt-get when missing (root only)."""
    found = shutil.which("chromium") or (CHROMIUM if os.path.exists(CHROMIUM) else None)
    if found:
        return found
    script = Path(__file__).resolve().parents[2] / ".ci" / "setup-chromium"
    if not script.exists():
        pytest.skip(f"chromium is not installed and {script} is missing")
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        pytest.skip("chromium is not installed and cannot be: apt-get needs root (run .ci/setup-chromium as root)")
    try:
        done = subprocess.run(["bash", str(script)], check=False, capture_output=True, text=True, timeout=INSTALL_TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.skip(f"installing chromium took longer than {INSTALL_TIMEOUT} s")
    if done.returncode != 0 or not os.path.exists(CHROMIUM):
        pytest.skip("chromium could not be installed: " + (done.stderr or done.stdout).strip()[-400:])
    return CHROMIUM


class _Pipe:
    """A DevTools-protocol client over chromium's --remote-debugging-pipe."""

    def __init__(self, chromium: str, user_dir: str):
        r_in, self._w = os.pipe()  # we write, chromium reads on fd 3
        self._r, w_out = os.pipe()  # chromium writes on fd 4, we read

        # chromium expects the pipe on fds 3 and 4; bash moves them there (dash takes only
        # one-digit fds; no preexec_fn, which is unsafe in a process with threads)
        self.proc = subprocess.Popen(
            [shutil.which("bash") or "/bin/bash", "-c", f'exec "$0" "$@" 3<&{r_in} 4>&{w_out}', chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-extensions",
             "--disable-default-apps", "--remote-debugging-pipe", f"--user-data-dir={user_dir}", "about:blank"],
            pass_fds=(r_in, w_out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(r_in)
        os.close(w_out)
        self._buf, self._id, self.events = b"", 0, []

    def send(self, method, params=None, session=None) -> int:
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        return self._id

    def wait(self, pred, deadline):
        while True:
            while b"\0" in self._buf:
                raw, self._buf = self._buf.split(b"\0", 1)
                msg = json.loads(raw)
                if "method" in msg:
                    self.events.append(msg)
                if pred(msg):
                    return msg
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("chromium did not answer in time")
            ready, _, _ = select.select([self._r], [], [], left)
            if ready:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    raise RuntimeError("chromium closed the DevTools pipe: "
                                       + self.proc.stderr.read().decode(errors="replace")[-400:])
                self._buf += chunk

    def call(self, method, params=None, session=None, deadline=None):
        i = self.send(method, params, session)
        reply = self.wait(lambda m: m.get("id") == i, deadline)
        if "error" in reply:
            raise RuntimeError(f"{method}: {reply['error']}")
        return reply.get("result", {})

    def close(self):
        try:
            self.send("Browser.close")
            self.proc.wait(timeout=20)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait(timeout=20)
        finally:
            os.close(self._w)
            os.close(self._r)


def load_page(chromium: str, path: Path, timeout: float = 90.0):
    """Open file://path; return (requested URLs, console/log/exception messages, screenshot PNG)."""
    with tempfile.TemporaryDirectory() as user_dir:
        pipe = _Pipe(chromium, user_dir)
        try:
            deadline = time.monotonic() + timeout
            target = pipe.call("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                                deadline=deadline)["sessionId"]
            for domain in ("Page", "Network", "Runtime", "Log"):
                pipe.call(f"{domain}.enable", session=session, deadline=deadline)
            pipe.call("Emulation.setDeviceMetricsOverride", {"width": 1200, "height": 3000, "deviceScaleFactor": 1,
                                                             "mobile": False}, session=session, deadline=deadline)
            pipe.call("Page.navigate", {"url": path.resolve().as_uri()}, session=session, deadline=deadline)
            pipe.wait(lambda m: m.get("method") == "Page.loadEventFired", deadline)
            time.sleep(0.5)  # late requests or console messages after load would arrive here
            shot = pipe.call("Page.captureScreenshot", {"format": "png"}, session=session, deadline=deadline)
            pipe.call("Runtime.evaluate", {"expression": "1"}, session=session, deadline=deadline)  # drain
        finally:
            pipe.close()
    urls = [e["params"]["request"]["url"] for e in pipe.events if e["method"] == "Network.requestWillBeSent"]
    messages = []
    for e in pipe.events:
        p = e["params"]
        if e["method"] == "Runtime.consoleAPICalled":
            messages.append(f"console.{p['type']}: " + " ".join(str(a.get("value", a.get("description")))
                                                               for a in p.get("args", [])))
        elif e["method"] == "Runtime.exceptionThrown":
            messages.append("exception: " + p["exceptionDetails"].get("text", ""))
        elif e["method"] == "Log.entryAdded":
            messages.append(f"log.{p['entry']['level']}: {p['entry']['text']}")
    return urls, messages, base64.b64decode(shot["data"])


def measure_page(chromium: str, path: Path, expression: str, width: int = 1400, timeout: float = 90.0):
    """Open file://path at ``width`` CSS px and return the value of a DevTools ``Runtime.evaluate``.

    The expression runs in the DevTools session, not in the page (which has no script).
    """
    with tempfile.TemporaryDirectory() as user_dir:
        pipe = _Pipe(chromium, user_dir)
        try:
            deadline = time.monotonic() + timeout
            target = pipe.call("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                                deadline=deadline)["sessionId"]
            pipe.call("Page.enable", session=session, deadline=deadline)
            pipe.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": 1200, "deviceScaleFactor": 1,
                                                             "mobile": False}, session=session, deadline=deadline)
            pipe.call("Page.navigate", {"url": path.resolve().as_uri()}, session=session, deadline=deadline)
            pipe.wait(lambda m: m.get("method") == "Page.loadEventFired", deadline)
            result = pipe.call("Runtime.evaluate", {"expression": expression, "returnByValue": True},
                               session=session, deadline=deadline)
        finally:
            pipe.close()
    if "exceptionDetails" in result:
        raise RuntimeError(f"expression failed: {result['exceptionDetails']}")
    return result["result"].get("value")


# the verdict section at 1400 px: how far its tables reach beyond <main>, how much the page
# scrolls sideways, and how many verdict cells break over more than one line
VERDICT_LAYOUT = """JSON.stringify((() => {
  const main = document.querySelector('main').getBoundingClientRect().right;
  const tables = Array.from(document.querySelectorAll('#verdict table'));
  const wrapped = Array.from(document.querySelectorAll('#verdict td.verdict')).filter(td => {
    const r = document.createRange(); r.selectNodeContents(td); return r.getClientRects().length > 1; });
  return {tables: tables.length, beyond: Math.max(...tables.map(t => t.getBoundingClientRect().right)) - main,
          sideways: document.documentElement.scrollWidth - document.documentElement.clientWidth,
          verdict_cells: document.querySelectorAll('#verdict td.verdict').length, wrapped: wrapped.length};
})())"""


def _remote(urls, page):
    # the page itself (file:) and inline images (data:) are not network requests
    return [u for u in urls if not (u.startswith("data:") or u == page.resolve().as_uri())]


def _ink_fraction(png: bytes) -> float:
    """Share of pixels that are not (near) white; matplotlib reads PNG without PIL."""
    import matplotlib.image

    rgb = matplotlib.image.imread(io.BytesIO(png), format="png")[..., :3]
    return float(np.mean(rgb.min(axis=-1) < 0.9))


@pytest.fixture(scope="module")
def report_inputs(tmp_path_factory):
    """A full input set (record, identified material, bench run with traces) and a partial one."""
    root = tmp_path_factory.mktemp("report_inputs")
    material = Path(__file__).resolve().parents[2] / "src/judderlab/friction/data/gregori2010_F8.toml"
    record = root / "F8_dyno.tdms"
    assert main(["dyno-synth", "--material", str(material), "--engagements", "4", "--seed", "2",
                 "--out", str(record)]) == 0
    identified = root / "F8_identified.toml"
    assert main(["identify", str(record), "--out", str(identified)]) == 0
    bench = root / "bench"
    assert main(["bench", str(material), "--condition", "60C", "--condition", "150C", "--out", str(bench)]) == 0
    vehicle = Path(__file__).resolve().parents[2] / "src/judderlab/vehicle/data/c180.toml"
    campaign = root / "campaign.tdms"
    assert main(["--quiet", "vehicle-synth", "--launches", "3", "--after-cooling", "1", "--out", str(campaign)]) == 0
    rate = root / "rate"
    assert main(["--quiet", "rate", str(campaign), "--out", str(rate)]) == 0
    programme = root / "programme"
    assert main(["--quiet", "programme", str(material), "--engagements", "30", "--out", str(programme)]) == 0
    judder_map = root / "map"
    assert main(["map", "--preset", "bench", "--x", "damping=0.01:0.4:4", "--y", "slope=-0.02:0.02:4",
                 "--out", str(judder_map)]) == 0
    full = [bench, identified, record, vehicle, rate, programme, judder_map]
    return {"full": full, "partial": [bench], "root": root}


def _report(inputs, out, *extra):
    assert main(["--quiet", "report", *map(str, inputs), "--out", str(out), "--json", *extra]) == 0
    return out / "report.html"


@pytest.fixture(scope="module")
def full_report(report_inputs, tmp_path_factory):
    """The full input set's report, built once (~4 s) for the three tests that load it: its
    report.html (in the ``report_screenshots*`` folder the screenshots are written beside)
    and the JSON the command printed."""
    import contextlib

    out = tmp_path_factory.mktemp("report_screenshots")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        path = _report(report_inputs["full"], out / "report")
    return path, json.loads(buf.getvalue())


# every section is present for the full input set
FULL_PRESENT = SECTION_KEYS


def test_detector_sees_requests_and_console_errors(chromium, tmp_path):
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><head><link rel="icon" href="data:,"></head><body>'
                    '<img src="http://127.0.0.1:9/x.png"><script>console.error("boom")</script></body></html>')
    urls, messages, _ = load_page(chromium, page)
    assert _remote(urls, page) == ["http://127.0.0.1:9/x.png"]
    assert any("boom" in m for m in messages), messages


def test_full_report_in_chromium(chromium, report_inputs, full_report):
    path, doc = full_report
    status = doc["sections"]
    for key in FULL_PRESENT:
        assert status[key] == "present", key
    html = path.read_text(encoding="utf-8")
    for key in FULL_PRESENT:
        assert f'<section id="{key}" class="present"' in html
    assert "<script" not in html.lower()
    # every input listed with its SHA-256 in the provenance
    import hashlib

    for p in report_inputs["full"][1:4]:  # the files; directories list the files read from them
        assert hashlib.sha256(p.read_bytes()).hexdigest() in html
    assert hashlib.sha256((report_inputs["root"] / "rate" / "launches.json").read_bytes()).hexdigest() in html
    urls, messages, shot = load_page(chromium, path)
    assert _remote(urls, path) == []
    assert messages == []
    # a blank page has no ink; the report's header bar, tables and plots cover well over 5 %
    assert _ink_fraction(shot) > 0.05


def test_verdict_fits_the_page_at_1400_px(chromium, full_report):
    path, _ = full_report
    layout = json.loads(measure_page(chromium, path, VERDICT_LAYOUT, width=1400))
    assert layout["tables"] == 2 and layout["verdict_cells"] > 2, layout
    # 1 CSS px: sub-pixel rounding of the table borders
    assert layout["beyond"] <= 1 and layout["sideways"] <= 0, layout
    assert layout["wrapped"] == 0, layout


# the whole page at 1400 px, per part (top, verdict, each section): its box, how far it
# reaches beyond <main>, wrapped verdict cells, headings that show a raw dict or JSON, and
# colour bars without a label with a unit (the report's figures carry their colour bars'
# labels in data-colorbar-labels)
PAGE_LAYOUT = r"""JSON.stringify((() => {
  const main = document.querySelector('main').getBoundingClientRect();
  const box = el => { const r = el.getBoundingClientRect();
    return {x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height}; };
  const reach = el => Math.max(0, ...Array.from(el.querySelectorAll('table, img, pre, p, h2, h3, dl'))
      .map(t => t.getBoundingClientRect().right)) - main.right;
  const wrapped = el => Array.from(el.querySelectorAll('td.verdict')).filter(td => {
    const r = document.createRange(); r.selectNodeContents(td); return r.getClientRects().length > 1; }).length;
  const rawHeading = /[{][\s]*['"]|['"][\s]*:[\s]*['"{\[]|[\[][\s]*[{]/;
  const parts = [];
  const head = document.querySelector('header'), nav = document.querySelector('nav');
  const top = box(head); const navBox = box(nav);
  parts.push({key: 'top', box: {x: 0, y: 0, width: document.documentElement.clientWidth,
              height: Math.min(navBox.y + navBox.height, 1400)}, beyond: 0, wrapped: 0, raw_headings: [],
              colorbars: []});
  for (const sec of document.querySelectorAll('main > section')) {
    const headings = Array.from(sec.querySelectorAll('h2, h3')).map(h => h.textContent)
      .filter(t => rawHeading.test(t));
    const bars = Array.from(sec.querySelectorAll('img[data-colorbars]')).map(img => ({
      alt: img.alt, count: Number(img.dataset.colorbars),
      labels: (img.dataset.colorbarLabels || '').split(' | ')}));
    parts.push({key: sec.id, box: box(sec), beyond: reach(sec), wrapped: wrapped(sec), raw_headings: headings,
                colorbars: bars});
  }
  return {parts, sideways: document.documentElement.scrollWidth - document.documentElement.clientWidth,
          height: document.documentElement.scrollHeight};
})())"""


def screenshot_parts(chromium: str, path: Path, out_dir: Path, width: int = 1400, timeout: float = 180.0):
    """Open file://path at ``width`` CSS px, measure :data:`PAGE_LAYOUT` and write one PNG per part.

    Returns the layout (dict) with each part's ``file``: ``out_dir/<nn>_<key>.png``
    (``Page.captureScreenshot`` clipped to the part's box, beyond the viewport).
    """
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as user_dir:
        pipe = _Pipe(chromium, user_dir)
        try:
            deadline = time.monotonic() + timeout
            target = pipe.call("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
            session = pipe.call("Target.attachToTarget", {"targetId": target, "flatten": True},
                                deadline=deadline)["sessionId"]
            pipe.call("Page.enable", session=session, deadline=deadline)
            pipe.call("Emulation.setDeviceMetricsOverride", {"width": width, "height": 1000, "deviceScaleFactor": 1,
                                                             "mobile": False}, session=session, deadline=deadline)
            pipe.call("Page.navigate", {"url": path.resolve().as_uri()}, session=session, deadline=deadline)
            pipe.wait(lambda m: m.get("method") == "Page.loadEventFired", deadline)
            result = pipe.call("Runtime.evaluate", {"expression": PAGE_LAYOUT, "returnByValue": True},
                               session=session, deadline=deadline)
            if "exceptionDetails" in result:
                raise RuntimeError(f"layout expression failed: {result['exceptionDetails']}")
            layout = json.loads(result["result"]["value"])
            for k, part in enumerate(layout["parts"]):
                b = part["box"]
                # a very long section is cut at 6000 px: the screenshot shows its start
                clip = {"x": 0, "y": b["y"], "width": width, "height": max(1, min(b["height"], 6000)), "scale": 1}
                shot = pipe.call("Page.captureScreenshot", {"format": "png", "clip": clip,
                                                            "captureBeyondViewport": True},
                                 session=session, deadline=deadline)
                file = out_dir / f"{k:02d}_{part['key']}.png"
                file.write_bytes(base64.b64decode(shot["data"]))
                part["file"] = str(file)
        finally:
            pipe.close()
    return layout


def test_every_part_of_the_page_at_1400_px(chromium, full_report, capsys):
    """Screenshots of the top, the verdict block and each section at 1400 px (kept as CI artifacts),
    failing on overflow, wrapped verdict cells, raw dict/JSON in headings and unlabelled colour bars."""
    path, _ = full_report
    shots = path.parent.parent / "screenshots"
    layout = screenshot_parts(chromium, path, shots)
    with capsys.disabled():
        print(f"\nreport screenshots (1400 px): {shots}")
    keys = [p["key"] for p in layout["parts"]]
    assert keys == ["top", *SECTION_KEYS], keys
    assert layout["sideways"] <= 0, layout["sideways"]
    problems = []
    for part in layout["parts"]:
        png = Path(part["file"]).read_bytes()
        assert png.startswith(b"\x89PNG") and _ink_fraction(png) > 0.01, part["key"]
        if part["beyond"] > 1:  # 1 CSS px: sub-pixel rounding of borders
            problems.append(f"{part['key']}: reaches {part['beyond']:.0f} px beyond the page")
        if part["wrapped"]:
            problems.append(f"{part['key']}: {part['wrapped']} verdict cells wrap")
        problems += [f"{part['key']}: raw dict/JSON in heading {h!r}" for h in part["raw_headings"]]
        for bar in part["colorbars"]:
            labelled = [lab for lab in bar["labels"] if lab.strip() and "[" in lab and "]" in lab]
            if len(labelled) != bar["count"]:
                problems.append(f"{part['key']}: figure {bar['alt']!r} has {bar['count']} colour bars, "
                                f"labelled with a unit: {bar['labels']}")
    assert problems == [], problems
    # the stability section's judder maps are drawn by the report, so their colour bars are checked
    stability = next(p for p in layout["parts"] if p["key"] == "stability")
    assert len(stability["colorbars"]) >= 2, stability["colorbars"]


def test_layout_checks_catch_each_fault(chromium, tmp_path):
    """The detectors of the screenshot test, each shown on a page that has the fault."""
    from judderlab.report.html import esc, page
    from judderlab.report.model import Section

    wide = '<table><tr><td class="verdict">' + "x" * 600 + "</td></tr></table>"
    narrow = ('<table style="width:60px"><tr><td class="verdict" style="white-space:normal">low judder '
              "sensitivity</td></tr></table>")
    raw = "<h3>" + esc("{'path': 'c180.toml', 'sha256': '10a6'}") + "</h3>"
    bar = '<img alt="map" data-colorbars="1" data-colorbar-labels="" src="data:,">'
    sections = [Section.present(k, k, body) for k, body in
                (("verdict", narrow), ("summary", wide), ("vehicle", raw), ("stability", bar))]
    bad = tmp_path / "bad.html"
    bad.write_text(page("t", "s", sections), encoding="utf-8")
    layout = screenshot_parts(chromium, bad, tmp_path / "shots")
    parts = {p["key"]: p for p in layout["parts"]}
    assert parts["verdict"]["wrapped"] == 1
    assert parts["summary"]["beyond"] > 1
    assert parts["vehicle"]["raw_headings"] == ["{'path': 'c180.toml', 'sha256': '10a6'}"]
    assert parts["stability"]["colorbars"][0]["labels"] == [""]


def test_partial_report_says_what_it_was_not_given(chromium, report_inputs, tmp_path, capsys):
    path = _report(report_inputs["partial"], tmp_path / "partial", "--no-bench")
    doc = json.loads(capsys.readouterr().out)
    assert doc["sections"]["summary"] == "present"
    for key in ("friction", "vehicle", "measured", "programme"):
        assert doc["sections"][key] == "absent", key
        assert doc["absent"][key].startswith("not computed: "), doc["absent"][key]
    html = path.read_text(encoding="utf-8")
    from judderlab.report.html import esc

    for key, note in doc["absent"].items():
        assert f'<section id="{key}" class="absent"' in html
        assert f'<p class="note">{esc(note)}</p>' in html
    urls, messages, shot = load_page(chromium, path)
    assert _remote(urls, path) == [] and messages == []
    assert _ink_fraction(shot) > 0.05


def test_setup_script_is_a_no_op_when_chromium_is_there(chromium):
    script = Path(__file__).resolve().parents[2] / ".ci" / "setup-chromium"
    done = subprocess.run(["bash", str(script)], check=False, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
