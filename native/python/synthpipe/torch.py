# SPDX-License-Identifier: GPL-3.0-or-later
"""PyTorch loaders of synthpipe datasets (docs/training.md).

    from synthpipe.torch import SynthpipeDetection, collate
    ds = SynthpipeDetection("out/default-render", masks=True, depth=True)
    image, target = ds[0]
    loader = torch.utils.data.DataLoader(ds, batch_size=2, collate_fn=collate)

``image`` is a float32 tensor 3 x H x W in [0, 1] (the picture as written,
sRGB); ``target`` the dict torchvision's detection models take, plus the
ground truth a synthetic dataset has:

| key | tensor |
| --- | --- |
| ``boxes`` | float32 N x 4, ``[x0, y0, x1, y1]`` in pixel-edge coordinates (the per-frame JSON's ``bbox`` ``[x, y, w, h]`` as ``[x, y, x + w, y + h]``) |
| ``labels`` | int64 N, the class ids of ``database.xml`` (1-based; 0 is free for torchvision's background) |
| ``masks`` | uint8 N x H x W, 1 where the instance id map shows the object (``masks=True``) |
| ``depth`` | float32 1 x H x W, metres from the camera plane, ``depth_background`` (0) where the EXR has +inf (``depth=True``) |
| ``image_id`` | int64, the frame id of a run dataset, else the sample index |
| ``area`` | float32 N, visible pixels |
| ``iscrowd`` | int64 N, zeros |
| ``instances`` | int64 N, the instance ids of the objects |

N counts the visible objects (at least one pixel), in the order of the
per-frame JSON.  ``num_classes`` (the largest class id + 1) is what a
torchvision detector's ``num_classes`` wants; ``categories`` maps ids to
names.
"""

import numpy as np
import torch
import torch.utils.data

from synthpipe.dataset import open_dataset

__all__ = ["SynthpipeDetection", "collate"]


class SynthpipeDetection(torch.utils.data.Dataset):
    """The frames of a synthpipe dataset (a ``synthpipe run`` folder or a
    ``synthpipe render`` output folder) for detection and segmentation.

    split, variant: only the frames of that split (a run dataset without
    splits names its one split ``all``) and variant (None: every split,
    every variant; variant ``""``: the base scenario's frames only).  masks, depth: read
    the instance masks and the depth pass.  transforms: a callable
    ``(image, target) -> (image, target)`` applied last.  empty: keep frames
    without visible objects (torchvision's detectors accept them)."""

    def __init__(self, root, split=None, variant=None, *, masks=True, depth=False,
                 depth_background=0.0, transforms=None, empty=True):
        ds = open_dataset(root)
        if split is not None or variant is not None:
            ds = ds.subset(split, variant)
        self.frames = [f for f in ds.frames if empty or f.visible_objects]
        self.categories = dict(ds.categories)
        self.num_classes = (max(self.categories) if self.categories else 0) + 1
        self.masks = masks
        self.depth = depth
        self.depth_background = float(depth_background)
        self.transforms = transforms

    def __len__(self):
        return len(self.frames)

    def target(self, i):
        """The target of frame i without reading its picture."""
        f = self.frames[i]
        objs = f.visible_objects
        boxes = np.zeros((len(objs), 4), np.float32)
        for k, o in enumerate(objs):
            x, y, w, h = o["bbox"]
            boxes[k] = (x, y, x + w, y + h)
        inst = np.asarray([int(o["instance"]) for o in objs], np.int64)
        t = {
            "boxes": torch.from_numpy(boxes),
            "labels": torch.as_tensor([int(o["class_id"]) for o in objs], dtype=torch.int64),
            "image_id": torch.tensor(f.id if f.id is not None else f.index, dtype=torch.int64),
            "area": torch.as_tensor([float(o["pixels"]) for o in objs], dtype=torch.float32),
            "iscrowd": torch.zeros(len(objs), dtype=torch.int64),
            "instances": torch.from_numpy(inst),
        }
        if self.masks:
            ids = f.read_instance().astype(np.int64)
            t["masks"] = torch.from_numpy((ids[None, :, :] == inst[:, None, None]).astype(np.uint8))
        if self.depth:
            d = f.read_depth().astype(np.float32)
            d[~np.isfinite(d)] = self.depth_background
            t["depth"] = torch.from_numpy(d)[None]
        return t

    def __getitem__(self, i):
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError("frame %d of %d" % (i, len(self)))
        f = self.frames[i]
        image = torch.from_numpy(f.read_image()).permute(2, 0, 1).to(torch.float32) / 255.0
        target = self.target(i)
        if self.transforms is not None:
            image, target = self.transforms(image, target)
        return image, target


def collate(batch):
    """For a DataLoader of detection samples: (images, targets) as tuples
    (images may differ in size), as torchvision's detection references do."""
    return tuple(zip(*batch))
