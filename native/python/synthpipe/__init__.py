# SPDX-License-Identifier: GPL-3.0-or-later
"""synthpipe's Python side for datasets (docs/report.md, docs/training.md).

- ``synthpipe.dataset``: reading a dataset, either the folder one
  ``synthpipe render`` writes (docs/format-outputs.md) or a ``synthpipe run``
  dataset (docs/format-dataset.md): frames, their files, boxes, categories.
- ``synthpipe.report``: ``synthpipe report DATASET``, the HTML dataset report.
- ``synthpipe.yolo``: ``synthpipe yolo DATASET``, YOLO text labels.
- ``synthpipe.torch``: a PyTorch ``Dataset`` (images, boxes, labels, masks,
  depth) with torchvision-detection targets.

Pure Python; ``synthpipe.report`` uses the native module ``_synthpipe`` (the
C library) when it can be imported, for the scenario's distributions.
"""

__all__ = ["dataset", "load_native"]


def load_native():
    """The native module _synthpipe, or None when it cannot be imported
    (not built: SP_BUILD_PYTHON=OFF, or not on the import path)."""
    try:
        import _synthpipe
    except ImportError:
        return None
    return _synthpipe
