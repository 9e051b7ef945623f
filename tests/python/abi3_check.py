"""The _synthpipe module is one stable-ABI binary (docs/python-module.md).

Run by tests/python.cmake with a CPython of 3.11 or later (Debian's
/usr/bin/python3.11, the Python of Blender 4.2; also any other 3.11+
interpreter CMake finds, as a stand-in for Blender 5.x's 3.13):

  python3.X tests/python/abi3_check.py

with SYNTHPIPE_NATIVE_DIR (the module's folder) and SYNTHPIPE_SOURCE_DIR.
It loads the one module file, checks that it is the abi3 build, that the
interpreter accepts abi3 extensions, that every CPython symbol the binary
imports belongs to the stable ABI (when this interpreter ships
test.test_stable_abi_ctypes, CPython's own list of them), then samples and
renders a scene with it, and prints the ABI tag.  Exit status 0 when all
holds.
"""
import glob
import importlib.machinery
import importlib.util
import os
import subprocess
import sys


def fail(msg):
    print("abi3_check: " + msg, file=sys.stderr)
    sys.exit(1)


def main():
    if sys.version_info < (3, 11):
        fail("CPython %d.%d is older than the module's stable ABI (3.11)" % sys.version_info[:2])
    d = os.environ["SYNTHPIPE_NATIVE_DIR"]
    root = os.environ["SYNTHPIPE_SOURCE_DIR"]
    files = sorted(glob.glob(os.path.join(d, "_synthpipe*.so")))
    if [os.path.basename(f) for f in files] != ["_synthpipe.abi3.so"]:
        fail("expected exactly _synthpipe.abi3.so in %s, found %s" % (d, files))
    path = files[0]
    if ".abi3.so" not in importlib.machinery.EXTENSION_SUFFIXES:
        fail("this interpreter does not load .abi3.so modules: %s"
             % importlib.machinery.EXTENSION_SUFFIXES)

    # the CPython symbols the binary imports
    nm = subprocess.run(["nm", "-D", "--undefined-only", path], check=True,
                        capture_output=True, text=True).stdout.split()
    imported = sorted({s for s in nm if s.startswith(("Py", "_Py"))})
    if not imported:
        fail("no CPython symbol imported: not the module?")
    try:
        from test import test_stable_abi_ctypes as abi   # CPython's list
        stable = set(abi.SYMBOL_NAMES)
        oracle = "test.test_stable_abi_ctypes of CPython %d.%d" % sys.version_info[:2]
    except ImportError:
        stable = None
        oracle = None
    if stable is not None:
        outside = [s for s in imported if s not in stable]
        if outside:
            fail("symbols outside the stable ABI: %s" % outside)

    loader = importlib.machinery.ExtensionFileLoader("_synthpipe", path)
    spec = importlib.util.spec_from_file_location("_synthpipe", path, loader=loader)
    sp = importlib.util.module_from_spec(spec)
    sys.modules["_synthpipe"] = sp
    spec.loader.exec_module(sp)

    db = sp.Database(os.path.join(root, "materials_db"))
    sampler = sp.Sampler(sp.Scenario(os.path.join(root, "scenarios", "default.xml")), db)
    scene = sampler.scene(0)
    frame = sp.Renderer(db, threads=1).render(scene, width=16, height=12, spp=1)
    beauty = memoryview(frame.pixels("beauty"))
    if len(beauty) != 16 * 12 * 4:
        fail("beauty has %d floats" % len(beauty))
    try:
        sp.Renderer(db).render(42)
        fail("a wrong scene type raised nothing")
    except TypeError as e:   # the limited API's type names (PyType_GetName)
        if "not int" not in str(e):
            fail("unexpected TypeError text: %s" % e)

    print("%s: ABI tag abi3 (stable ABI of CPython 3.11), loaded by CPython %s (%s); "
          "%d CPython symbols imported%s; scene 0: %s"
          % (os.path.basename(path), sys.version.split()[0], sys.implementation.cache_tag,
             len(imported),
             ", all in the stable ABI (%s)" % oracle if oracle else
             " (no stable-ABI list in this interpreter: checked at compile time by "
             "Py_LIMITED_API)",
             scene["objects"][0]["model"]))


if __name__ == "__main__":
    main()
