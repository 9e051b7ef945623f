# SPDX-License-Identifier: GPL-3.0-or-later
"""`synthpipe post` on frames with a <background> (issue 12, docs/compositing.md#re-processing-a-composite-synthpipe-post).

The database, photo and scene of test_composite.py (a red cube on a shadow
catcher, the bundled `city` HDRI, a photo of it through a known K), with a
background that uses every step of the composite (the photo's depth map
hiding part of the cube, its KITTI labels, its lens, colour matching).
Through the CLI:

- the raw render's EXR holds the objects over the transparent film
  (ViewLayer.Objects.R .G .B .A, read with OpenImageIO): zero where no sample
  saw the cube, equal to Combined - (1 - A) * Shadow Catcher * photo on the
  cube and its shadow (the composite's own formula, from the file), the same
  half values as the composited Objects layer of _composite.exr when no step
  changes them; the Combined layer and every earlier pass as before;
- `render` then `post` with the same scenes: every file byte-identical;
- `post` with another chain (noise + JPEG) from the first render: every file
  byte-identical to `render` with that chain (and to its labels);
- `post --composite-hook` from the plain render: byte-identical to `render
  --composite-hook`;
- refused, as `file:line`, exit 2, nothing written: a geometric <post> on a
  composite frame (as the render refuses it), the photo missing at post time,
  a photo of another size, an EXR without the Objects layer;
- with --blender: Blender 3.4 opens the composite frame's EXR as a multilayer
  image whose Combined pass is the one it always had, Objects one more pass.

usage: test_composite_post.py SYNTHPIPE WORKDIR SOURCE_DIR [--blender BLENDER] [TEST...]
"""

import json
import os
import re
import shutil
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import test_composite as tc  # noqa: E402
import numpy as np  # noqa: E402
import cv2  # noqa: E402
import OpenImageIO as oiio  # noqa: E402

BLENDER = None
NOISE_JPEG = ('  <post type="noise" iso="800" full-well="10000" read-noise="3" seed="1809316178"/>\n'
              '  <post type="jpeg" quality="77"/>\n')
LENS = ('  <post type="distortion" model="brown" k1="-0.3" k2="0.05" k3="0" k4="0" k5="0" '
        'k6="0" p1="0.002" p2="0"/>\n')


def with_post(text, post):
    """The scene with <post> elements after its objects."""
    i = text.rindex("</object>") + len("</object>\n")
    return text[:i] + post + text[i:]


def files_of(d):
    return sorted(n for n in os.listdir(d) if not n.startswith(".")) if os.path.isdir(d) else []


def read_channels(path, names, picture=False):
    """Channels of an EXR by name through OpenImageIO: (H, W, len(names)) float;
    picture: only the display window (an overscanned film has margins around it)."""
    inp = oiio.ImageInput.open(path)
    assert inp is not None, oiio.geterror()
    spec = inp.spec()
    idx = [spec.channelnames.index(n) for n in names]
    px = np.asarray(inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT), np.float64)
    inp.close()
    px = px.reshape(spec.height, spec.width, spec.nchannels)[:, :, idx]
    if picture:
        # the display window (the photo's pixels) of an overscanned film
        x0, y0 = spec.full_x - spec.x, spec.full_y - spec.y
        px = px[y0:y0 + spec.full_height, x0:x0 + spec.full_width]
    return px


def exr_info(path):
    r = subprocess.run(["oiiotool", "--info", "-v", path], check=True, capture_output=True,
                       text=True)
    return r.stdout


def setUpModule():
    global TEXT, PLAIN, RENDERED, SCENES
    tc.CLI, tc.WORK, tc.SRC = CLI, WORK, SRC
    tc.setUpModule()
    depth = np.zeros((tc.H, tc.W), np.float32)
    depth[:, :tc.W // 2] = 3.0   # a real wall in front of the cube's left part
    cv2.imwrite(os.path.join(tc.DB, "backgrounds", "post_depth.exr"), depth)
    TEXT = tc.with_background(tc.BASE, depth="backgrounds/post_depth.exr", labels="kitti",
                              labels_file="backgrounds/photo.txt",
                              distortion="-0.1 0.01 0.001 0 0", colour_match="statistics")
    SCENES = os.path.join(WORK, "post_scenes")
    # the scene, rendered as the lead frame of every comparison below
    p, RENDERED = tc.render(TEXT, "post_render", scene_dir="post_scenes/plain")
    assert p.returncode == 0, p.stderr
    PLAIN = os.path.join(SCENES, "plain", "scene_00000000.xml")


def post(scene, in_dir, name, extra=()):
    out = os.path.join(WORK, name)
    shutil.rmtree(out, ignore_errors=True)
    p = tc.run(["post", scene, "--in", in_dir, "--out", out, "--db", tc.DB, "--quiet"]
               + list(extra), check=False)
    return p, out


def write_scene(text, name):
    d = os.path.join(SCENES, name)
    os.makedirs(d, exist_ok=True)
    path = os.path.join(d, "scene_00000000.xml")
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
    return path


class CompositePost(unittest.TestCase):
    def assert_same_files(self, a, b):
        names = files_of(a)
        self.assertEqual(names, files_of(b))
        for n in ("scene_00000000.exr", "scene_00000000_composite.exr",
                  "scene_00000000_kitti.txt", "scene_00000000.json", "coco_instances.json"):
            self.assertIn(n, names)
        for n in names:
            with open(os.path.join(a, n), "rb") as fa, open(os.path.join(b, n), "rb") as fb:
                self.assertEqual(fa.read(), fb.read(), n)

    def test_a_layers_in_the_exr(self):
        exr = os.path.join(RENDERED, "scene_00000000.exr")
        info = exr_info(exr)
        for ch in ("ViewLayer.Objects.R", "ViewLayer.Objects.G", "ViewLayer.Objects.B",
                   "ViewLayer.Objects.A", "ViewLayer.Combined.R", "ViewLayer.Shadow Catcher.R"):
            self.assertIn(ch, info)
        rgb = ["ViewLayer.Combined.%s" % c for c in "RGB"]
        # the background's lens gives the film an overscan: the photo covers
        # the display window (the relation below is checked there)
        inp = oiio.ImageInput.open(exr)
        spec = inp.spec()
        inp.close()
        self.assertGreater(spec.width, spec.full_width)    # post redoes an overscanned composite
        self.assertGreater(spec.height, spec.full_height)
        obj = read_channels(exr, ["ViewLayer.Objects.%s" % c for c in "RGBA"], True)
        comb = read_channels(exr, rgb + ["ViewLayer.Combined.A"], True)
        shadow = read_channels(exr, ["ViewLayer.Shadow Catcher.%s" % c for c in "RGB"], True)
        alpha = comb[:, :, 3]
        np.testing.assert_array_equal(obj[:, :, 3], alpha)
        self.assertGreater((alpha > 0).sum(), 400)
        # no sample on the cube: nothing of it
        self.assertEqual(np.abs(obj[alpha == 0][:, :3]).max(), 0.0)
        # the beauty is the objects over the environment through the catcher:
        # Combined - (1 - A) * S * photo on the cube and its shadow
        photo = tc.exr_channels(os.path.join(tc.DB, "backgrounds", "photo.exr"), ["R", "G", "B"])
        want = comb[:, :, :3] - (1 - alpha)[:, :, None] * shadow * photo
        cube = np.repeat((alpha > 0)[:, :, None], 3, axis=2)
        m = tc.rel_mad(obj[:, :, :3], want, cube)
        print("Objects vs Combined - (1 - A) S photo on the cube: rel_mad %.5f" % m)
        self.assertLess(m, 0.03)
        # the full render's EXR (no background) has no such layer; the
        # composite frame's has every pass the full render's has
        full = exr_info(os.path.join(tc.FULL_DIR, "scene_00000000.exr"))
        self.assertNotIn("ViewLayer.Objects", full)
        chans = lambda s: set(re.findall(r"ViewLayer\.[A-Za-z0-9 ]+\.[A-Za-z]", s))  # noqa: E731
        self.assertEqual(chans(info) - chans(full),
                         {"ViewLayer.Objects.%s" % c for c in "RGBA"})
        # a background without lens, depth or colour matching composites the
        # objects as rendered: the same half values in _composite.exr
        p, out = tc.render(tc.with_background(tc.BASE), "post_plain_layers")
        self.assertEqual(p.returncode, 0, p.stderr)
        raw = read_channels(os.path.join(out, "scene_00000000.exr"),
                            ["ViewLayer.Objects.%s" % c for c in "RGBA"])
        comp = read_channels(os.path.join(out, "scene_00000000_composite.exr"),
                             ["ViewLayer.Objects.%s" % c for c in "RGBA"])
        np.testing.assert_array_equal(raw, comp)

    def test_b_same_chain(self):
        p, out = post(PLAIN, RENDERED, "post_same")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_files(RENDERED, out)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            bg = json.load(f)["background"]
        self.assertGreater(bg["hidden_pixels"], 0)       # the depth map hid part of the cube
        self.assertIn("colour_statistics", bg)
        # without a catcher (no Shadow Catcher pass: the ratio is 1)
        text = tc.strip_ground(TEXT)
        scene = write_scene(text, "no_catcher")
        p, direct = tc.render(text, "post_no_catcher_render", scene_dir="post_scenes/no_catcher")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertNotIn("Shadow Catcher", exr_info(os.path.join(direct, "scene_00000000.exr")))
        p, out = post(scene, direct, "post_no_catcher")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_files(direct, out)

    def test_c_other_chain(self):
        scene = write_scene(with_post(TEXT, NOISE_JPEG), "noisy")
        p, direct = tc.render(with_post(TEXT, NOISE_JPEG), "post_noisy_render",
                              scene_dir="post_scenes/noisy")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assertIn("scene_00000000.jpg", files_of(direct))
        p, out = post(scene, RENDERED, "post_noisy")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_files(direct, out)
        # the noise moved the picture away from the plain render's, the
        # labels stayed
        a = cv2.imread(os.path.join(RENDERED, "scene_00000000.png")).astype(int)
        b = cv2.imread(os.path.join(out, "scene_00000000.jpg")).astype(int)
        self.assertGreater(np.abs(a - b).mean(), 0.5)
        for n in ("scene_00000000_instance.png", "scene_00000000_kitti.txt"):
            with open(os.path.join(RENDERED, n), "rb") as fa, open(os.path.join(out, n), "rb") as fb:
                self.assertEqual(fa.read(), fb.read(), n)
        # back: the plain scenes from the noisy render's EXR
        p, back = post(PLAIN, direct, "post_noisy_back")
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_files(RENDERED, back)

    def test_d_hook(self):
        script = os.path.join(WORK, "post_hook.py")
        with open(script, "w", encoding="utf-8") as f:
            f.write("import sys, cv2\n"
                    "img = cv2.imread(sys.argv[1]); mask = cv2.imread(sys.argv[2], 0)\n"
                    "img[mask > 0] = img[mask > 0] // 2 + (0, 100, 0)\n"
                    "cv2.imwrite(sys.argv[3], img)\n")
        hook = ["--composite-hook", "/usr/bin/python3 " + script]
        p, direct = tc.render(TEXT, "post_hook_render", hook, scene_dir="post_scenes/plain")
        self.assertEqual(p.returncode, 0, p.stderr)
        p, out = post(PLAIN, RENDERED, "post_hook", hook)
        self.assertEqual(p.returncode, 0, p.stderr)
        self.assert_same_files(direct, out)
        with open(os.path.join(out, "scene_00000000.json"), encoding="utf-8") as f:
            self.assertTrue(json.load(f)["background"]["hook"])
        # a failing hook at post time: said, exit 2, nothing written
        p, out = post(PLAIN, RENDERED, "post_hook_fail", ["--composite-hook", "false"])
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("composite hook 'false' exited with status 1", p.stderr)
        self.assertEqual(files_of(out), [])

    def assert_refused(self, p, out, where, msg):
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn(where, p.stderr)
        self.assertIn(msg, p.stderr)
        self.assertEqual(files_of(out), [], p.stderr)

    def test_e_refused(self):
        bg_line = TEXT[:TEXT.index("<background")].count("\n") + 1
        where = "scene_00000000.xml:%d: " % bg_line
        # a geometric <post> on a composite frame, as the render refuses it
        lens = with_post(TEXT, LENS)
        scene = write_scene(lens, "lens")
        p, out = tc.render(lens, "post_lens_render", scene_dir="post_scenes/lens")
        self.assert_refused(p, out, where, "a background's lens is its distortion attribute")
        p, out = post(scene, RENDERED, "post_lens")
        self.assert_refused(p, out, where, "a background's lens is its distortion attribute")
        # the photo gone, or of another size, at post time
        photo = os.path.join(tc.DB, "backgrounds", "photo.exr")
        keep = photo + ".keep"
        os.rename(photo, keep)
        try:
            p, out = post(PLAIN, RENDERED, "post_no_photo")
            self.assert_refused(p, out, where, "backgrounds/photo.exr does not exist")
            cv2.imwrite(photo, np.zeros((tc.H, tc.W + 6, 3), np.float32))
            p, out = post(PLAIN, RENDERED, "post_big_photo")
            self.assert_refused(p, out, where, "is %dx%d pixels, the scene's image is %dx%d"
                                % (tc.W + 6, tc.H, tc.W, tc.H))
        finally:
            os.replace(keep, photo)
        # an EXR of another size than the photo (the render's, resized)
        small = os.path.join(WORK, "post_small_exr")
        shutil.rmtree(small, ignore_errors=True)
        os.makedirs(small)
        subprocess.run(["oiiotool", os.path.join(RENDERED, "scene_00000000.exr"), "--resize",
                        "%dx%d" % (tc.W // 2, tc.H // 2), "-o",
                        os.path.join(small, "scene_00000000.exr")], check=True)
        p, out = post(PLAIN, small, "post_small")
        self.assert_refused(p, out, where, "is %dx%d pixels, the photo %dx%d: it was not rendered "
                            "from this scene" % (tc.W // 2, tc.H // 2, tc.W, tc.H))
        # an EXR without the objects over the transparent film (as renders
        # before it was written): the EXR named, render again
        old = os.path.join(WORK, "post_old_exr")
        shutil.rmtree(old, ignore_errors=True)
        os.makedirs(old)
        src = os.path.join(RENDERED, "scene_00000000.exr")
        keep_ch = [n for n in read_names(src) if not n.startswith("ViewLayer.Objects.")]
        subprocess.run(["oiiotool", src, "--ch", ",".join(keep_ch), "-o",
                        os.path.join(old, "scene_00000000.exr")], check=True)
        p, out = post(PLAIN, old, "post_old")
        self.assert_refused(p, out, "scene_00000000.exr: ",
                            'no channel "ViewLayer.Objects.R": a frame with a <background> is '
                            "composited again from the layers")
        self.assertIn("render the scene again", p.stderr)


def read_names(path):
    inp = oiio.ImageInput.open(path)
    names = list(inp.spec().channelnames)
    inp.close()
    return names


class Blender(unittest.TestCase):
    def test_blender_sees_the_combined_layer(self):
        self.assertTrue(BLENDER, "--blender BLENDER is needed for this case")
        out = os.path.join(WORK, "post_blender")
        script = os.path.join(os.path.dirname(HERE), "exr", "blender_multilayer.py")
        res = {}
        for name, exr in (("composite", os.path.join(RENDERED, "scene_00000000.exr")),
                          ("full", os.path.join(tc.FULL_DIR, "scene_00000000.exr"))):
            r = subprocess.run([BLENDER, "-b", "--factory-startup", "--python-exit-code", "1",
                                "-P", script, "--", exr, str(tc.W), str(tc.H),
                                os.path.join(out, name)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            self.assertEqual(r.returncode, 0, r.stdout[-3000:])
            with open(os.path.join(out, name, "result.json"), encoding="utf-8") as f:
                res[name] = json.load(f)
        print("Blender's Image node on the composite frame's EXR: %s" % res["composite"]["outputs"])
        self.assertEqual(res["composite"]["type"], "MULTILAYER")
        self.assertEqual(res["composite"]["layer"], "ViewLayer")
        self.assertEqual(res["composite"]["outputs"][:2], ["Combined", "Alpha"])
        self.assertEqual(set(res["composite"]["outputs"]) - set(res["full"]["outputs"]),
                         {"Objects"})
        self.assertEqual(set(res["full"]["outputs"]) - set(res["composite"]["outputs"]), set())


if __name__ == "__main__":
    CLI, WORK, SRC = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    rest = sys.argv[4:]
    if rest[:1] == ["--blender"]:
        BLENDER, rest = rest[1], rest[2:]
    unittest.main(argv=sys.argv[:1] + rest, verbosity=2)
