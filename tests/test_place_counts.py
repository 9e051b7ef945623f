#!/usr/bin/env python3
"""ctest place_counts: instance counts follow their distributions.

    test_place_counts.py SYNTHPIPE SOURCE_DIR WORKDIR

Samples tests/fixtures/scenarios/place/counts.xml (4096 scenes, the
counter-based random sequence) with the bundled database and checks, with
scipy's chi-square test as the oracle, that `ball.count` follows its tabular
distribution (weights 1 2 3 4 3 2 over 0..5) and `cup.count` the rounded
uniform over [-0.5, 3.5] (0..3 equally likely); that every scene has exactly
that many <object>s of each, with consecutive-per-slot instance ids, and
that the cups (annotated="false" in the scenario) are marked as such.
"""
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

from scipy import stats

cli, src, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
out = os.path.join(work, "out")
subprocess.run([cli, "sample", os.path.join(src, "tests/fixtures/scenarios/place/counts.xml"),
                "--db", os.path.join(src, "materials_db"), "--out", out], check=True)

balls = [0] * 6
cups = [0] * 4
n = 0
for name in sorted(os.listdir(out)):
    if not name.startswith("scene_"):
        continue
    n += 1
    root = ET.parse(os.path.join(out, name)).getroot()
    params = {p.get("name"): p for p in root.iter("param")}
    nb = int(float(params["ball.count"].get("value")))
    nc = int(float(params["cup.count"].get("value")))
    balls[nb] += 1
    cups[nc] += 1
    objs = root.findall("object")
    ball_ids = [int(o.get("instance")) for o in objs if o.get("name") == "ball"]
    cup_objs = [o for o in objs if o.get("name") == "cup"]
    assert ball_ids == list(range(1, nb + 1)), (name, ball_ids, nb)
    # the cups' slots follow the 5 reserved for the balls: ids 6..9
    assert [int(o.get("instance")) for o in cup_objs] == list(range(6, 6 + nc)), name
    assert all(o.get("annotated") == "false" for o in cup_objs), name
    assert all(o.get("annotated") is None for o in objs if o.get("name") == "ball"), name
    # nothing stands on anything, nothing is placed or framed
    assert all(o.get("support") is None for o in objs), name
    assert root.find("placement") is None and root.find("framing") is None, name
assert n == 4096, n

w = [1, 2, 3, 4, 3, 2]
exp_b = [n * x / sum(w) for x in w]
exp_c = [n / 4] * 4
pb = stats.chisquare(balls, exp_b).pvalue
pc = stats.chisquare(cups, exp_c).pvalue
print("ball.count", balls, "expected", [round(x, 1) for x in exp_b], "p = %.4f" % pb)
print("cup.count ", cups, "expected", exp_c, "p = %.4f" % pc)
if pb < 1e-3 or pc < 1e-3:
    sys.exit("place_counts: a count does not follow its distribution (p < 0.001)")
print("place_counts: ok")
