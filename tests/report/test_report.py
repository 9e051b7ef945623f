# SPDX-License-Identifier: GPL-3.0-or-later
"""Tests of `synthpipe report` (docs/report.md; tests/report.cmake).

    SYNTHPIPE_CLI=build/synthpipe SYNTHPIPE_SOURCE_DIR=. SP_REPORT_DATA=DIR \\
    SP_REPORT_WORK=DIR CHROMIUM=/usr/bin/chromium /usr/bin/python3 -m unittest test_report

The datasets are those of make_dataset.py in SP_REPORT_DATA: 16 frames of
the default as a `synthpipe run` dataset (run/, from default16.xml) and as a
`synthpipe render` folder (render/, the same samples).  The page is opened in headless Chromium (Debian's `chromium`):
once with --dump-dom on a copy carrying a measuring script (the element
rectangles, image sizes and page height; the page itself has no script),
then with --screenshot at the page's full height, and the plots'
rectangles of the screenshot are checked for what matplotlib drew there.
"""
import base64
import html.parser
import json
import os
import re
import subprocess
import sys
import unittest

import numpy as np

CLI = os.environ["SYNTHPIPE_CLI"]
SRC = os.environ["SYNTHPIPE_SOURCE_DIR"]
DATA = os.environ["SP_REPORT_DATA"]
WORK = os.environ["SP_REPORT_WORK"]
CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")
DEFAULT = os.path.join(SRC, "scenarios", "default.xml")
DB = os.path.join(SRC, "materials_db")
WIDTH = 1400

# the bar colour of the dataset's values and the line of the scenario's
# distribution (report.py)
BLUE = np.array([0x4C, 0x72, 0xB0])
RED = np.array([0xDD, 0x55, 0x55])

MEASURE = """<script>
window.addEventListener('load', function () {
  var out = {height: document.documentElement.scrollHeight, elements: {}};
  document.querySelectorAll('[id]').forEach(function (e) {
    var r = e.getBoundingClientRect();
    out.elements[e.id] = {x: r.left + window.scrollX, y: r.top + window.scrollY,
                          w: r.width, h: r.height, tag: e.tagName,
                          natural: e.tagName == 'IMG' ? [e.naturalWidth, e.naturalHeight] : null};
  });
  var p = document.createElement('pre');
  p.id = 'measured';
  p.textContent = JSON.stringify(out);
  document.body.appendChild(p);
});
</script>"""


class Ids(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.ids, self.srcs, self.links = {}, [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids[a["id"]] = tag
        if tag == "img":
            self.srcs.append(a.get("src", ""))
        for k in ("href", "src"):
            if k in a and tag != "img":
                self.links.append(a[k])


def run_report(dataset, out, *extra):
    return subprocess.run([CLI, "report", dataset, "--out", out, "--quiet"] + list(extra),
                          capture_output=True, text=True)


def frame_jsons(dataset):
    """The per-frame JSON documents below the folder, read here on their own."""
    out = []
    for d, _, files in sorted(os.walk(dataset)):
        for n in sorted(files):
            if n.endswith(".json") and not n.endswith("_coco.json") and n not in (
                    "coco_instances.json", "dataset.json"):
                with open(os.path.join(d, n)) as fh:
                    out.append(json.load(fh))
    return out


def param_names(dataset):
    names = []
    for meta in frame_jsons(dataset):
        for k in meta["parameters"]:
            if k not in names:
                names.append(k)
    return names


def slug(name):
    return re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-")


def chromium(*args):
    profile = os.path.join(WORK, "chromium-profile")
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--no-first-run", "--user-data-dir=" + profile, "--force-device-scale-factor=1"]
    return subprocess.run(cmd + list(args), capture_output=True, text=True, timeout=300)


class RunReportTest(unittest.TestCase):
    """The report of the `synthpipe run` dataset."""
    DATASET = os.path.join(DATA, "run")
    SCENARIO = os.path.join(DATA, "default16.xml")
    NAME = "run"

    @classmethod
    def setUpClass(cls):
        os.makedirs(WORK, exist_ok=True)
        cls.page = os.path.join(WORK, cls.NAME + ".html")
        r = run_report(cls.DATASET, cls.page, "--scenario", cls.SCENARIO, "--db", DB)
        if r.returncode != 0:
            raise AssertionError("synthpipe report failed (%d): %s" % (r.returncode, r.stderr))
        with open(cls.page, encoding="utf-8") as fh:
            cls.text = fh.read()
        cls.parsed = Ids()
        cls.parsed.feed(cls.text)

    def test_page_has_every_section(self):
        ids = self.parsed.ids
        for i in ("summary", "contact-sheet", "hist-classes", "hist-materials", "box-sizes",
                  "coords"):
            self.assertEqual(ids.get(i), "img" if i != "summary" else "section", i)
        # occlusion: plots when the objects carry the fields, else the words
        obj = frame_jsons(self.DATASET)[0]["objects"][0]
        has_occ = any(re.search("occlu|visib|trunc", k, re.I) for k in obj)
        if has_occ:
            self.assertIn("occlusion-plots", ids)
        else:
            self.assertIn("occlusion-missing", ids)
            self.assertIn("not in this dataset", self.text)
        names = param_names(self.DATASET)
        # every parameter of the scenario, each with its plot
        self.assertEqual(len(names), len(frame_jsons(self.DATASET)[0]["parameters"]))
        self.assertGreater(len(names), 10)
        self.assertIn("<td>16</td>", self.text)   # frames
        for n in names:
            self.assertEqual(ids.get("param-" + slug(n)), "img", n)
        # the module and the scenario were there: the distributions are drawn
        self.assertNotIn("distribution-missing", ids)
        self.assertNotIn("scenario-mismatch", ids)

    def test_page_is_self_contained(self):
        self.assertTrue(self.parsed.srcs)
        for s in self.parsed.srcs:
            self.assertTrue(s.startswith("data:image/png;base64,"), s[:40])
            png = base64.b64decode(s.split(",", 1)[1], validate=True)
            self.assertEqual(png[:8], b"\x89PNG\r\n\x1a\n")
        self.assertEqual(self.parsed.links, [])
        # ':' is not in base64's alphabet: no URL scheme hides in the data URIs
        m = re.search(r"(?i)\b(https?|ftp|file):", self.text)
        self.assertIsNone(m, m and self.text[max(0, m.start() - 80):m.end() + 80])

    def test_same_inputs_same_page(self):
        again = os.path.join(WORK, self.NAME + "-again.html")
        r = run_report(self.DATASET, again, "--scenario", self.SCENARIO, "--db", DB)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(again, encoding="utf-8") as fh:
            self.assertEqual(fh.read(), self.text)

    def test_without_the_scenario(self):
        out = os.path.join(WORK, self.NAME + "-noscenario.html")
        r = run_report(self.DATASET, out)
        self.assertEqual(r.returncode, 0, r.stderr)
        p = Ids()
        with open(out, encoding="utf-8") as fh:
            p.feed(fh.read())
        self.assertIn("distribution-missing", p.ids)
        self.assertIn("param-camera-elevation", p.ids)

    def test_bad_input(self):
        empty = os.path.join(WORK, "empty")
        os.makedirs(empty, exist_ok=True)
        r = subprocess.run([CLI, "report", empty], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no frames", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(empty, "report.html")))
        r = subprocess.run([CLI, "report", self.DATASET, "--scenario", self.SCENARIO],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("--db", r.stderr)
        r = subprocess.run([CLI, "report", "--help"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0)
        self.assertIn("usage: synthpipe report", r.stdout)
        r = subprocess.run([CLI, "report", self.DATASET, "--out",
                            os.path.join(WORK, "no", "such", "r.html")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn("No such file", r.stderr)

    def test_another_scenario_is_flagged(self):
        # the run came from default16.xml: the 64-sample default has another hash
        out = os.path.join(WORK, self.NAME + "-mismatch.html")
        r = run_report(self.DATASET, out, "--scenario", DEFAULT, "--db", DB)
        self.assertEqual(r.returncode, 0, r.stderr)
        p = Ids()
        with open(out, encoding="utf-8") as fh:
            p.feed(fh.read())
        self.assertIn("scenario-mismatch", p.ids)

    def test_chromium_shows_the_plots(self):
        measured = os.path.join(WORK, "measure.html")
        with open(measured, "w", encoding="utf-8") as fh:
            fh.write(self.text.replace("</body>", MEASURE + "</body>"))
        r = chromium("--window-size=%d,1000" % WIDTH, "--virtual-time-budget=20000",
                     "--dump-dom", "file://" + measured)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        m = re.search(r'<pre id="measured">(.*?)</pre>', r.stdout, re.S)
        self.assertIsNotNone(m, "the measuring script did not run: %s" % r.stdout[-500:])
        info = json.loads(html.unescape(m.group(1)))
        els = info["elements"]
        imgs = [k for k, v in els.items() if v["tag"] == "IMG"]
        self.assertGreaterEqual(len(imgs), 5 + 11)
        for k in imgs:  # every data URI decoded by the browser
            self.assertGreater(min(els[k]["natural"]), 50, k)
            self.assertGreater(els[k]["w"] * els[k]["h"], 0, k)
        height = int(info["height"]) + 10
        shot = os.path.join(WORK, "screenshot.png")
        if os.path.exists(shot):
            os.unlink(shot)
        r = chromium("--window-size=%d,%d" % (WIDTH, height), "--screenshot=" + shot,
                     "file://" + self.page)
        self.assertEqual(r.returncode, 0, r.stderr[-2000:])
        import OpenImageIO as oiio
        inp = oiio.ImageInput.open(shot)
        px = inp.read_image(oiio.UINT8)[:, :, :3].astype(int)
        inp.close()
        self.assertEqual(px.shape[1], WIDTH)
        self.assertGreaterEqual(px.shape[0], height - 10)

        def region(k):
            e = els[k]
            x0, y0 = int(e["x"]) + 1, int(e["y"]) + 1
            return px[y0:int(e["y"] + e["h"]) - 1, x0:int(e["x"] + e["w"]) - 1]

        def share(a, color, tol=12):
            return float(np.mean(np.all(np.abs(a - color) <= tol, axis=2)))

        # outside the plots the page is white; inside them matplotlib drew
        self.assertGreater(share(px[:, -5:], np.array([255, 255, 255]), 0), 0.99)
        for k in imgs:
            a = region(k)
            ink = float(np.mean(np.any(a < 200, axis=2)))
            self.assertGreater(ink, 0.01, "%s: %.4f of its pixels drawn" % (k, ink))
        # the contact sheet: pictures, mostly not white
        self.assertGreater(float(np.mean(np.any(region("contact-sheet") < 240, axis=2))), 0.5)
        # bars of the dataset's values
        for k in ["hist-classes", "hist-materials", "box-sizes"] + [
                "param-" + slug(n) for n in param_names(self.DATASET)]:
            self.assertGreater(share(region(k), BLUE), 0.02, k)
        # the scenario's distribution drawn over the values of each parameter
        for n in param_names(self.DATASET):
            self.assertGreater(share(region("param-" + slug(n)), RED), 0.0005, n)
        # the coordinate pairs: points
        self.assertGreater(share(region("coords"), np.array([0x1F, 0x77, 0xB4]), 20), 0.001)



class RenderReportTest(RunReportTest):
    """The same page of a `synthpipe render` folder (the same 16 samples)."""
    DATASET = os.path.join(DATA, "render")
    SCENARIO = DEFAULT
    NAME = "render"

    # the render folder carries no scenario hash; Chromium once is enough
    test_another_scenario_is_flagged = None
    test_chromium_shows_the_plots = None


if __name__ == "__main__":
    unittest.main()
