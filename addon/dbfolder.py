# SPDX-License-Identifier: GPL-3.0-or-later
"""The database folder on disk: its layout (item and asset folders), the
existing tree (what is the exporter's, what stays), recovery after an
interrupted export, and the atomic swap of the new tree into place
(renameat2 RENAME_EXCHANGE, else two renames); see export.py."""

import ctypes
import errno
import filecmp
import os
import re
import shutil
import sys
import tempfile


from .xmlout import Src


ASSET_DIRS = ("textures", "meshes", "hdri")


ASSET_EXTS = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", ".tga", ".bmp",
              ".webp", ".spm", ".j2c", ".jp2", ".cin", ".dpx"}


ITEM_DIRS = ("materials", "models", "environments")


def safe_rel(rel):
    if not rel or rel.startswith("/") or "\\" in rel or ":" in rel:
        return False
    parts = rel.split("/")
    return all(p not in ("", ".", "..") for p in parts)


def list_tree(root):
    """relpath -> 'file' | 'link' for every file and symlink under root (not following links)."""
    out = {}
    if not os.path.isdir(root):
        return out
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        reldir = os.path.relpath(dirpath, root)
        reldir = "" if reldir == "." else reldir.replace(os.sep, "/") + "/"
        for d in list(dirnames):
            if os.path.islink(os.path.join(dirpath, d)):
                out[reldir + d] = 'link'
                dirnames.remove(d)
        for f in filenames:
            full = os.path.join(dirpath, f)
            out[reldir + f] = 'link' if os.path.islink(full) else 'file'
    return out


def managed(rel):
    """True for the paths the exporter owns (rebuilt from the file, not carried over)."""
    if rel == "database.xml":
        return True
    parts = rel.split("/")
    if len(parts) == 2 and parts[0] in ITEM_DIRS and parts[1].endswith(".xml"):
        return True
    if parts[0] in ASSET_DIRS and os.path.splitext(rel)[1].lower() in ASSET_EXTS:
        return True
    return ".tmp-" in parts[-1]


def same_bytes(content, old_path):
    try:
        st = os.lstat(old_path)
    except OSError:
        return False
    if not os.path.isfile(old_path) or os.path.islink(old_path):
        return False
    if isinstance(content, Src):
        if os.path.abspath(content.path) == os.path.abspath(old_path):
            return True
        try:
            return os.path.getsize(content.path) == st.st_size and \
                filecmp.cmp(content.path, old_path, shallow=False)
        except OSError:
            return False
    if st.st_size != len(content):
        return False
    with open(old_path, "rb") as f:
        return f.read() == content


def _pid_alive(pid):
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _siblings(db_dir, kind):
    """[(path, pid)] of DIR.new-PID-* or DIR.old-PID-* beside db_dir."""
    parent, base = os.path.split(db_dir)
    pat = re.compile(re.escape(base) + r"\.%s-(\d+)-" % kind)
    out = []
    try:
        for e in os.listdir(parent):
            m = pat.match(e)
            if m:
                out.append((os.path.join(parent, e), int(m.group(1))))
    except OSError:
        pass
    return out


def recover(db_dir, log):
    """Undo what an interrupted export left beside db_dir."""
    if not os.path.lexists(db_dir):
        olds = [p for p, pid in _siblings(db_dir, "old") if not _pid_alive(pid)]
        if olds:
            olds.sort(key=lambda p: os.path.getmtime(p))
            os.rename(olds[-1], db_dir)
            log("synthpipe: restored %s from %s (an export was interrupted)" % (db_dir, olds[-1]))
    for kind in ("new", "old"):
        for p, pid in _siblings(db_dir, kind):
            if not _pid_alive(pid):
                shutil.rmtree(p, ignore_errors=True)


_RENAME_EXCHANGE = 2


_AT_FDCWD = -100


def _exchange(a, b):
    """Atomically swap two paths with renameat2(RENAME_EXCHANGE); False if unsupported."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    fn.restype = ctypes.c_int
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP):
        return False
    raise OSError(err, "cannot swap %s and %s: %s" % (a, b, os.strerror(err)))


def _fsync_dir(path):
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def swap(new_dir, db_dir, log):
    if not os.path.lexists(db_dir):
        os.rename(new_dir, db_dir)
    elif _exchange(new_dir, db_dir):
        shutil.rmtree(new_dir, ignore_errors=True)  # new_dir now holds the old tree
    else:
        parent, base = os.path.split(db_dir)
        old = tempfile.mkdtemp(prefix="%s.old-%d-" % (base, os.getpid()), dir=parent)
        os.rmdir(old)
        os.rename(db_dir, old)
        os.rename(new_dir, db_dir)
        shutil.rmtree(old, ignore_errors=True)
    _fsync_dir(os.path.dirname(db_dir))
