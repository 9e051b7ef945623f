# SPDX-License-Identifier: GPL-3.0-or-later
"""Helpers shared by the Blender tests (tests/blender/run.py puts this folder
on sys.path): the source tree, the synthpipe program, work folders, an empty
file."""
import os
import shutil
import tempfile

import bpy

ROOT = os.environ.get("SYNTHPIPE_SOURCE_DIR") or os.path.dirname(os.path.dirname(
    os.path.dirname(os.path.abspath(__file__))))


def find_cli():
    """The synthpipe program: $SYNTHPIPE_CLI, on PATH, or build/synthpipe; None."""
    for c in (os.environ.get("SYNTHPIPE_CLI"), shutil.which("synthpipe"),
              os.path.join(ROOT, "build", "synthpipe")):
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


CLI = find_cli()


def work_dir(name):
    """(folder, remove_after): under $SYNTHPIPE_TEST_WORK (kept), else a
    temporary folder (the caller removes it)."""
    base = os.environ.get("SYNTHPIPE_TEST_WORK")
    if base:
        d = os.path.join(base, name)
        shutil.rmtree(d, ignore_errors=True)
        os.makedirs(d)
        return d, False
    return tempfile.mkdtemp(prefix="synthpipe-%s-" % name), True


def reset():
    """An empty Blender file."""
    bpy.ops.wm.read_homefile(use_empty=True)
