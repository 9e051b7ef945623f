# SPDX-License-Identifier: GPL-3.0-or-later
"""Finding the ``synthpipe`` program (explicit path, Scene.synthpipe.cli_path,
$SYNTHPIPE_CLI, PATH) and running ``synthpipe check`` on a database."""

import os
import shutil
import subprocess

import bpy

from .export_errors import ExportError


def find_cli(explicit=None, scene=None):
    """The synthpipe program: explicit path, Scene.synthpipe.cli_path, $SYNTHPIPE_CLI, PATH."""
    cands = [explicit]
    if scene is not None and scene.synthpipe.cli_path:
        cands.append(bpy.path.abspath(scene.synthpipe.cli_path))
    cands += [os.environ.get("SYNTHPIPE_CLI"), shutil.which("synthpipe")]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
        if c and c is explicit:
            raise ExportError("the synthpipe program '%s' does not exist or is not executable"
                              % c)
    return None


def run_check(cli, db_dir, shown_dir=None):
    """(status, output) of `synthpipe check --db db_dir`, db_dir shown as shown_dir."""
    try:
        r = subprocess.run([cli, "check", "--db", db_dir], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return 1, "cannot run %s: %s" % (cli, exc)
    text = r.stdout.decode("utf-8", "replace")
    if shown_dir:
        text = text.replace(db_dir, shown_dir)
    return r.returncode, text
