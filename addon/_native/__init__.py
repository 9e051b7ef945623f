"""The compiled native module of the add-on (docs/python-module.md).

The build puts ``_synthpipe.abi3.so`` (stable ABI: any CPython >= 3.11) here in the build tree's copy of
the add-on (``build/addon/synthpipe/_native/``); for the add-on in the source
tree copy it here by hand (``cp build/python/_synthpipe*.so addon/_native/``,
ignored by git) or point ``SYNTHPIPE_NATIVE_DIR`` at ``build/python``.  It is
imported lazily (addon/native_preview.py), never when the add-on loads.
"""
