# SPDX-License-Identifier: GPL-3.0-or-later
"""Run the Blender tests of the add-on (ctest: blender_addon, tests/blender.cmake).

    blender -b --factory-startup --python-exit-code 1 -P tests/blender/run.py -- \
        [--synthpipe PATH] [--work DIR] [--tests DIR] [-k PATTERN]... [-q]

Loads addon/ from the source tree as the module ``synthpipe``, registers it,
runs unittest discovery over tests/blender/test_*.py and exits with status 0
when every test passed, 1 otherwise (also for import errors of a test file).

--synthpipe PATH   the synthpipe program for the export checks (sets SYNTHPIPE_CLI;
                   default: $SYNTHPIPE_CLI, else synthpipe on PATH, else build/synthpipe)
--work DIR         keep the tests' files in DIR (SYNTHPIPE_TEST_WORK; default: a
                   temporary folder, removed)
--tests DIR        run the test_*.py of tests/blender/DIR instead (ctest
                   blender_native: --tests native, the native module's tests)
-k PATTERN         run only tests whose name matches (unittest -k)
"""

import argparse
import importlib.util
import os
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ADDON = os.path.join(ROOT, "addon")


def load_addon():
    """Import addon/ as the package 'synthpipe' (the installed add-on's module name)."""
    if "synthpipe" in sys.modules:
        return sys.modules["synthpipe"]
    spec = importlib.util.spec_from_file_location(
        "synthpipe", os.path.join(ADDON, "__init__.py"), submodule_search_locations=[ADDON])
    mod = importlib.util.module_from_spec(spec)
    sys.modules["synthpipe"] = mod
    spec.loader.exec_module(mod)
    return mod


def main(argv):
    ap = argparse.ArgumentParser(prog="blender -b -P tests/blender/run.py --")
    ap.add_argument("--synthpipe", help="the synthpipe program")
    ap.add_argument("--work", help="folder for the tests' files (kept)")
    ap.add_argument("--tests", help="a folder of tests under tests/blender")
    ap.add_argument("-k", dest="patterns", action="append", default=[])
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    if args.synthpipe:
        os.environ["SYNTHPIPE_CLI"] = os.path.abspath(args.synthpipe)
    if args.work:
        os.makedirs(args.work, exist_ok=True)
        os.environ["SYNTHPIPE_TEST_WORK"] = os.path.abspath(args.work)
    os.environ["SYNTHPIPE_SOURCE_DIR"] = ROOT

    addon = load_addon()
    addon.register()

    tests = os.path.join(HERE, args.tests) if args.tests else HERE
    sys.path.insert(0, tests)
    loader = unittest.TestLoader()
    if args.patterns:
        loader.testNamePatterns = ["*%s*" % p if "*" not in p else p for p in args.patterns]
    suite = loader.discover(tests, pattern="test_*.py", top_level_dir=tests)
    runner = unittest.TextTestRunner(stream=sys.stdout, verbosity=1 if args.quiet else 2)
    result = runner.run(suite)
    sys.stdout.flush()
    if result.testsRun == 0:
        print("tests/blender/run.py: no tests ran", file=sys.stderr)
        return 1
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse
        code = exc.code if isinstance(exc.code, int) else 2
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(code)
