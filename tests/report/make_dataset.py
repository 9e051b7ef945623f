# SPDX-License-Identifier: GPL-3.0-or-later
"""The small datasets of the report and training tests (tests/report.cmake):
the first 16 samples of the bundled default (scenarios/default.xml,
materials_db/), 320 x 240 at 2 samples per pixel, in both layouts.

    python3 make_dataset.py SYNTHPIPE SOURCE_DIR WORK_DIR

Writes, replacing earlier ones:
  WORK_DIR/scenes/, WORK_DIR/render/   synthpipe sample --range 0:16, then
                                       synthpipe render (docs/format-outputs.md)
  WORK_DIR/default16.xml               the default with samples="16"
  WORK_DIR/run/                        synthpipe run of it (docs/format-dataset.md)
"""
import os
import shutil
import subprocess
import sys

cli, src, work = sys.argv[1:4]
for d in ("scenes", "render", "run"):
    shutil.rmtree(os.path.join(work, d), ignore_errors=True)
os.makedirs(work, exist_ok=True)
db = os.path.join(src, "materials_db")
subprocess.run([cli, "sample", os.path.join(src, "scenarios", "default.xml"), "--db", db,
                "--out", os.path.join(work, "scenes"), "--range", "0:16", "--quiet"], check=True)
subprocess.run([cli, "render", os.path.join(work, "scenes"), "--db", db, "--out",
                os.path.join(work, "render"), "--spp", "2", "--threads", "2", "--quiet"], check=True)
n = len([f for f in os.listdir(os.path.join(work, "render")) if f.endswith(".json")])
print("dataset: %s (%d JSON files)" % (os.path.join(work, "render"), n))
with open(os.path.join(src, "scenarios", "default.xml"), encoding="utf-8") as fh:
    text = fh.read()
small = text.replace('samples="64"', 'samples="16"')
if small == text:
    sys.exit("make_dataset: scenarios/default.xml has no samples=\"64\" to change")
with open(os.path.join(work, "default16.xml"), "w", encoding="utf-8") as fh:
    fh.write(small)
subprocess.run([cli, "run", os.path.join(work, "default16.xml"), "--db", db, "--out",
                os.path.join(work, "run"), "--spp", "2", "--threads", "2", "--quiet"], check=True)
print("dataset: %s" % os.path.join(work, "run"))
sys.exit(0 if n == 17 else 1)
