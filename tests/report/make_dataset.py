# SPDX-License-Identifier: GPL-3.0-or-later
"""The small dataset of the report and training tests (tests/report.cmake):
samples 0-15 of the bundled default (scenarios/default.xml, materials_db/),
320 x 240 at 2 samples per pixel, rendered by the command line.

    python3 make_dataset.py SYNTHPIPE SOURCE_DIR WORK_DIR

Writes WORK_DIR/scenes/ (synthpipe sample) and WORK_DIR/render/ (synthpipe
render: PNG, EXR, id maps, JSON, COCO), replacing earlier ones.
"""
import os
import shutil
import subprocess
import sys

cli, src, work = sys.argv[1:4]
for d in ("scenes", "render"):
    shutil.rmtree(os.path.join(work, d), ignore_errors=True)
os.makedirs(work, exist_ok=True)
db = os.path.join(src, "materials_db")
subprocess.run([cli, "sample", os.path.join(src, "scenarios", "default.xml"), "--db", db,
                "--out", os.path.join(work, "scenes"), "--range", "0:16", "--quiet"], check=True)
subprocess.run([cli, "render", os.path.join(work, "scenes"), "--db", db, "--out",
                os.path.join(work, "render"), "--spp", "2", "--threads", "2", "--quiet"], check=True)
n = len([f for f in os.listdir(os.path.join(work, "render")) if f.endswith(".json")])
print("dataset: %s (%d JSON files)" % (os.path.join(work, "render"), n))
sys.exit(0 if n == 17 else 1)
