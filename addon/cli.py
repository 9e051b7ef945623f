# SPDX-License-Identifier: GPL-3.0-or-later
"""The add-on's headless command line (see addon/README.md).

    blender -b FILE.blend --python-exit-code 1 -P addon/cli.py -- export --db DIR
        [--check PATH | --no-check] [--only-materials] [--only-models]
        [--only-environments] [--allow-unsupported] [--bake] [--bake-size N]
        [--bake-samples N] [--name NAME] [--scene NAME] [--quiet]
    blender -b FILE.blend --python-exit-code 1 -P addon/cli.py -- validate [--db DIR]
        [--only-...]
    blender -b [FILE.blend] --python-exit-code 1 -P addon/cli.py -- prepare
        [--import MODEL_FILE]... [--object NAME]... [--up auto|y|-y|x|-x|-z]
        [--origin bottom|center|keep] [--no-apply] [--no-group] [--no-mark]
        [--class CLASS] [--save OUT.blend] [--quiet]

Exit status: 0 success; 2 bad input (bad arguments, problems in the file,
unsupported nodes without --allow-unsupported, a failed `synthpipe check`);
1 I/O or internal error.  Messages go to stderr, the summary to stdout.

The add-on used is the package this file belongs to (loaded as ``synthpipe``
and registered), unless a ``synthpipe`` add-on is already registered (enabled
in the preferences), which is then used.
"""

import argparse
import importlib.util
import os
import sys
import traceback


def _addon():
    """The synthpipe package, registered."""
    import bpy
    for name, mod in list(sys.modules.items()):
        if (name == "synthpipe" or name.endswith(".synthpipe")) and hasattr(mod, "export") \
                and hasattr(bpy.types.Material, "synthpipe"):
            return mod
    here = os.path.dirname(os.path.abspath(__file__))
    mod = sys.modules.get("synthpipe")
    if mod is None:
        spec = importlib.util.spec_from_file_location(
            "synthpipe", os.path.join(here, "__init__.py"), submodule_search_locations=[here])
        mod = importlib.util.module_from_spec(spec)
        sys.modules["synthpipe"] = mod
        spec.loader.exec_module(mod)
    mod.register()
    return mod


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print("%s: error: %s" % (self.prog, message), file=sys.stderr)
        raise SystemExit(2)


def parser():
    ap = _Parser(prog="blender -b FILE.blend --python-exit-code 1 -P addon/cli.py --",
                 description="Export or validate the synthpipe database of a .blend file.")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    p = sub.add_parser("prepare", help="import model files and/or prepare models (Prepare "
                                       "Model: apply transforms, Z up, origin, size check)")
    p.add_argument("--import", dest="imports", action="append", default=[], metavar="FILE",
                   help="import a model file first (glb, gltf, obj, dae, fbx, stl, ply; "
                        "repeatable: each file becomes one model)")
    p.add_argument("--object", dest="objects", action="append", default=[], metavar="NAME",
                   help="prepare the model of this object (repeatable)")
    p.add_argument("--up", choices=["auto", "y", "-y", "x", "-x", "-z"], default="auto",
                   help="the axis that is the model's up now (default: auto, keep the "
                        "orientation seen in the viewport)")
    p.add_argument("--origin", choices=["bottom", "center", "keep"], default="bottom")
    p.add_argument("--no-apply", action="store_true", help="do not apply rotation and scale")
    p.add_argument("--no-group", action="store_true",
                   help="do not group several top-level objects of one file under a new empty")
    p.add_argument("--no-mark", action="store_true", help="do not mark the roots for export")
    p.add_argument("--class", dest="semantic_class", default="", metavar="CLASS",
                   help="the semantic class of the prepared models")
    p.add_argument("--save", metavar="FILE.blend",
                   help="save the result (default: nothing is saved)")
    p.add_argument("--quiet", action="store_true", help="print only warnings")
    p.set_defaults(scene=None)  # the active scene: the one the importers import into
    for name, help_ in (("export", "export the database folder"),
                        ("validate", "list the problems an export would report")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("--db", metavar="DIR", required=(name == "export"),
                       help="the database folder (validate: the reference database; default: "
                            "the Scene's)")
        p.add_argument("--scene", metavar="NAME", help="the scene (default: the active one)")
        p.add_argument("--only-materials", action="store_true",
                       help="export only the materials; keep the database's models and "
                            "environments")
        p.add_argument("--only-models", action="store_true",
                       help="export only the models; keep the database's materials and "
                            "environments")
        p.add_argument("--only-environments", action="store_true",
                       help="export only the environments")
        if name == "export":
            g = p.add_mutually_exclusive_group()
            g.add_argument("--check", metavar="PATH",
                           help="the synthpipe program that checks the new database (default: "
                                "the Scene's, $SYNTHPIPE_CLI, or synthpipe on PATH)")
            g.add_argument("--no-check", action="store_true", help="do not run synthpipe check")
            p.add_argument("--allow-unsupported", action="store_true",
                           help="export materials without their unsupported nodes (each "
                                "dropped with a warning and a <dropped> element) instead of "
                                "failing")
            p.add_argument("--bake", action="store_true",
                           help="first bake the unsupported value nodes to images (Cycles, "
                                "cached; the .blend file is not saved)")
            p.add_argument("--bake-size", type=int, metavar="N", help="baked image size")
            p.add_argument("--bake-samples", type=int, metavar="N", help="Cycles bake samples")
            p.add_argument("--name", help="the database name written to database.xml")
        p.add_argument("--quiet", action="store_true", help="print only problems")
    return ap


def _scope(args):
    only = [s for s, on in (('MATERIALS', args.only_materials), ('MODELS', args.only_models),
                            ('ENVIRONMENTS', args.only_environments)) if on]
    return set(only) if only else None


_UP = {"auto": 'AUTO', "y": 'Y', "-y": 'NEG_Y', "x": 'X', "-x": 'NEG_X', "-z": 'NEG_Z'}


def _prepare(sp_mod, scene, args):
    """cli.py prepare: import files, prepare their models (and the named objects), save."""
    import bpy
    importers, prepare = sp_mod.importers, sp_mod.prepare
    groups = []
    for path in args.imports:
        try:
            new = importers.import_file(os.path.abspath(path))
        except RuntimeError as exc:
            print("error: %s" % exc, file=sys.stderr)
            return 2
        if not new:
            print("error: %s: nothing was imported" % path, file=sys.stderr)
            return 2
        if not args.quiet:
            print("imported %s: %s" % (path, ", ".join(o.name for o in new)))
        groups.append(new)
    for name in args.objects:
        obj = bpy.data.objects.get(name)
        if obj is None:
            print("error: no object '%s'" % name, file=sys.stderr)
            return 2
        groups.append([obj])
    if not groups:
        print("error: nothing to prepare: give --import FILE or --object NAME", file=sys.stderr)
        return 2
    warnings = 0
    for objs in groups:
        _, log = prepare.prepare_model(bpy.context, objs, up=_UP[args.up],
                                       apply=not args.no_apply, origin=args.origin.upper(),
                                       mark=not args.no_mark,
                                       semantic_class=args.semantic_class,
                                       group=not args.no_group)
        for line in log:
            if ": warning: " in line:
                warnings += 1
                print("warning: " + line.replace(": warning: ", ": ", 1), file=sys.stderr)
            elif not args.quiet:
                print(line)
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save))
        if not args.quiet:
            print("saved %s" % os.path.abspath(args.save))
    elif not args.quiet:
        print("not saved (no --save)")
    return 0


def main(argv):
    args = parser().parse_args(argv)
    import bpy
    sp_mod = _addon()
    export, validate, nodes = sp_mod.export, sp_mod.validate, sp_mod.nodes
    dbview, reference = sp_mod.dbview, sp_mod.reference
    scene = bpy.context.scene
    if args.scene:
        scene = bpy.data.scenes.get(args.scene)
        if scene is None:
            print("error: no scene '%s' in %s" % (args.scene, bpy.data.filepath or "the file"),
                  file=sys.stderr)
            return 2
    if args.command == "prepare":
        return _prepare(sp_mod, scene, args)
    if not bpy.data.filepath:
        print("warning: no .blend file was given: exporting Blender's startup scene",
              file=sys.stderr)
    scope = _scope(args)

    if args.command == "validate":
        ref = reference.read_db(os.path.abspath(args.db)) if args.db else None
        probs = validate.problems(scene, scope, ref)
        for p in probs:
            print("%s: %s" % (p.severity.lower(), p), file=sys.stderr)
        n = len(validate.errors(probs))
        if not args.quiet:
            print("%d errors, %d warnings" % (n, len(probs) - n))
        return 2 if n else 0

    if args.bake:
        sp = scene.synthpipe
        size = args.bake_size or sp.bake_resolution
        samples = args.bake_samples or sp.bake_samples
        for mat in dbview.file_materials():
            ex = nodes.material_export(mat)
            if ex.kind == 'GRAPH' and any(i.bakeable for i in ex.graph.unsupported()):
                before = dict(nodes.BAKE_STATS)
                done = nodes.bake_nodes(mat, resolution=size, samples=samples)
                if not args.quiet and done:
                    print("baked node%s %s of material '%s' (%d baked, %d from the cache)" % (
                        "s" if len(done) > 1 else "", ", ".join(done), mat.name,
                        nodes.BAKE_STATS["baked"] - before["baked"],
                        nodes.BAKE_STATS["cached"] - before["cached"]))
    try:
        result = export.export_database(
            scene, args.db, scope=scope, cli=args.check, check=False if args.no_check else None,
            allow_unsupported=True if args.allow_unsupported else None, name=args.name,
            log=lambda *a: print(*a, file=sys.stderr))
    except export.ExportError as exc:
        print("error: " + exc.details(), file=sys.stderr)
        if any(p.code == 'UNSUPPORTED_NODE' for p in exc.problems):
            print("hint: bake them (--bake, or the material panel's Bake button) or pass "
                  "--allow-unsupported", file=sys.stderr)
        return 2
    except OSError as exc:
        print("error: %s" % exc, file=sys.stderr)
        return 1
    for w in result.warnings:
        print("warning: %s" % w, file=sys.stderr)
    if not args.quiet:
        if result.check_output:
            print(result.check_output.rstrip())
        print(result.summary())
    return 0


def _run():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    except Exception:
        traceback.print_exc()
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(code)


if __name__ == "__main__":
    _run()
