# SPDX-License-Identifier: GPL-3.0-or-later
"""The scene of the EXR interoperability tests (tests/exr/): a small database
(a floor, a ball, a box; materials white and mirror; classes wall, ball, box)
written into a folder, one scenario sampled and rendered with the synthpipe
program.  Used by test_exr_interop.py (/usr/bin/python3, OpenImageIO) and by
blender_multilayer.py (inside Blender)."""

import glob
import os
import subprocess

WIDTH, HEIGHT, SPP = 120, 90, 16

FILES = {
    "database.xml": '<database format="1" name="exr-test">\n'
                    '  <class name="ball" id="3"/>\n  <class name="wall" id="7"/>\n'
                    '  <class name="box" id="9"/>\n</database>\n',
    "materials/white.xml": '<material id="white" kind="universal" tags="white">\n'
                           '  <base_color value="0.8 0.8 0.8"/><roughness value="1"/>\n'
                           '</material>\n',
    "materials/mirror.xml": '<material id="mirror" kind="universal" tags="mirror">\n'
                            '  <base_color value="1 1 1"/><metallic value="1"/>'
                            '<roughness value="0.1"/>\n</material>\n',
    "models/floor.xml": '<model id="floor" class="wall"><primitive shape="plane" size="100"/>\n'
                        '  <slot name="surface" material="white"/></model>\n',
    "models/ball.xml": '<model id="ball" class="ball"><primitive shape="sphere" size="2"/>\n'
                       '  <slot name="surface" tags="white mirror"/></model>\n',
    "models/box.xml": '<model id="box" class="box"><primitive shape="cube" size="1"/>\n'
                      '  <slot name="surface" material="white"/></model>\n',
}

# the ball (radius 1) at BALL; the floor is the plane z = 0
BALL = (0.5, -1.0, 1.0)

SCENARIO = """<?xml version="1.0"?>
<scenario format="1" name="exr">
  <sampling samples="1"/>
  <image width="%d" height="%d" spp="%d"/>
  <object name="floor"><model ids="floor"/></object>
  <object name="ball"><model ids="ball"/><material slot="*" ids="mirror"/>
    <x><fixed value="%r"/></x><y><fixed value="%r"/></y><z><fixed value="%r"/></z></object>
  <object name="box"><model ids="box"/><x><fixed value="-0.5"/></x><y><fixed value="1.4"/></y>
    <z><fixed value="0.5"/></z><yaw><fixed value="30"/></yaw></object>
  <light name="sun" type="sun"/>
  <camera><distance><fixed value="7"/></distance><elevation><fixed value="35"/></elevation>
    <azimuth><fixed value="20"/></azimuth><fov><fixed value="50"/></fov></camera>
</scenario>
""" % ((WIDTH, HEIGHT, SPP) + BALL)


def render(cli, work):
    """Write the database and scenario under work, sample and render; returns
    (exr path, scene XML path, database folder)."""
    db = os.path.join(work, "db")
    for rel, text in FILES.items():
        path = os.path.join(db, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    scenario = os.path.join(work, "exr.xml")
    with open(scenario, "w", encoding="utf-8") as f:
        f.write(SCENARIO)
    subprocess.run([cli, "sample", scenario, "--db", db, "--out", os.path.join(work, "s"),
                    "--quiet"], check=True)
    scenes = glob.glob(os.path.join(work, "s", "scene_*.xml"))
    assert len(scenes) == 1, scenes
    out = os.path.join(work, "r")
    subprocess.run([cli, "render", scenes[0], "--db", db, "--out", out, "--quiet"], check=True)
    exr = os.path.join(out, os.path.basename(scenes[0])[:-4] + ".exr")
    assert os.path.isfile(exr), os.listdir(out)
    return exr, scenes[0], db
