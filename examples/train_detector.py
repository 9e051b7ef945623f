#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Train a small torchvision detector on a synthpipe dataset for a few
iterations (docs/training.md).  No pretrained weights: nothing is downloaded.

    PYTHONPATH=build/python /usr/bin/python3 examples/train_detector.py out/default-render \
        [--iterations 8] [--batch 2] [--lr 0.01] [--threads 2] [--save model.pt]

The model (``--model``) is torchvision's Faster R-CNN (``FasterRCNN``, the
detection targets of synthpipe.torch as they are), randomly initialised
(seed 0), with ``num_classes`` from the dataset:

- ``tiny`` (default): a four-layer convolutional backbone (stride 16, 64
  channels), one feature map with anchors of 16-128 pixels, a 128-wide box
  head, images kept at their size (240-320 pixels).  About 0.3 s of CPU an
  iteration of two 320 x 240 images;
- ``mobilenet``: ``fasterrcnn_mobilenet_v3_large_320_fpn`` (MobileNetV3-Large
  FPN, 1024-wide box head).  On Debian's reference BLAS (libblas3, which
  python3-torch uses unless libopenblas0 is installed) its fully connected
  box head makes an iteration take about 50 s of CPU.

Each iteration takes the next batch of the loader (shuffled with a fixed
generator) and makes one SGD step; the losses are printed.  At the end the
model runs in eval mode on the first frame and prints its detections.

Exit status 0 when every loss was finite, the mean loss of the last quarter
of the iterations is below that of the first quarter (with --check-decrease)
and the model gave detections of the documented form; 1 otherwise.  The
smoke test ``train_detector`` in ctest runs it on the rendered default
(tests/training.cmake).
"""

import argparse
import math
import sys
import time

import torch
import torchvision

from synthpipe.torch import SynthpipeDetection, collate


def build_model(kind, num_classes):
    from torchvision.models.detection import FasterRCNN
    if kind == "mobilenet":
        return torchvision.models.detection.fasterrcnn_mobilenet_v3_large_320_fpn(
            weights=None, weights_backbone=None, num_classes=num_classes)
    from torchvision.models.detection.anchor_utils import AnchorGenerator
    from torchvision.models.detection.faster_rcnn import FastRCNNPredictor, TwoMLPHead
    from torchvision.ops import MultiScaleRoIAlign
    nn = torch.nn
    backbone = nn.Sequential(
        nn.Conv2d(3, 16, 3, 2, 1), nn.ReLU(inplace=True),
        nn.Conv2d(16, 32, 3, 2, 1), nn.ReLU(inplace=True),
        nn.Conv2d(32, 64, 3, 2, 1), nn.ReLU(inplace=True),
        nn.Conv2d(64, 64, 3, 2, 1), nn.ReLU(inplace=True))
    backbone.out_channels = 64
    anchors = AnchorGenerator(sizes=((16, 32, 64, 128),), aspect_ratios=((0.5, 1.0, 2.0),))
    return FasterRCNN(
        backbone, rpn_anchor_generator=anchors,
        box_roi_pool=MultiScaleRoIAlign(["0"], output_size=7, sampling_ratio=2),
        box_head=TwoMLPHead(64 * 7 * 7, 128), box_predictor=FastRCNNPredictor(128, num_classes),
        min_size=240, max_size=320,
        rpn_batch_size_per_image=128, box_batch_size_per_image=128,
        rpn_pre_nms_top_n_train=600, rpn_post_nms_top_n_train=300,
        rpn_pre_nms_top_n_test=300, rpn_post_nms_top_n_test=100)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dataset", help="a synthpipe run dataset or render output folder")
    ap.add_argument("--split", help="train on this split only")
    ap.add_argument("--iterations", type=int, default=8)
    ap.add_argument("--batch", type=int, default=2)
    ap.add_argument("--lr", type=float, default=0.01)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--model", choices=("tiny", "mobilenet"), default="tiny")
    ap.add_argument("--check-decrease", action="store_true",
                    help="fail unless the loss went down (last quarter below first quarter)")
    ap.add_argument("--save", metavar="FILE", help="save the trained weights (state_dict)")
    a = ap.parse_args(argv)

    torch.manual_seed(0)
    torch.set_num_threads(a.threads)
    ds = SynthpipeDetection(a.dataset, split=a.split, masks=False, empty=False)
    if not len(ds):
        print("train_detector: no frame with a visible object in %s" % a.dataset, file=sys.stderr)
        return 1
    gen = torch.Generator().manual_seed(0)
    loader = torch.utils.data.DataLoader(ds, batch_size=a.batch, shuffle=True, generator=gen,
                                         collate_fn=collate, num_workers=0)
    model = build_model(a.model, ds.num_classes)
    params = [p for p in model.parameters() if p.requires_grad]
    opt = torch.optim.SGD(params, lr=a.lr, momentum=0.9, weight_decay=1e-4)
    print("dataset: %s, %d frames with objects, %d classes (%s)" % (
        a.dataset, len(ds), ds.num_classes - 1, ", ".join(ds.categories.values())))

    model.train()
    it, t0, losses = 0, time.perf_counter(), []
    while it < a.iterations:
        for images, targets in loader:
            if it >= a.iterations:
                break
            parts = model(list(images), list(targets))
            loss = sum(parts.values())
            if not math.isfinite(loss.item()):
                print("train_detector: iteration %d: loss is %s (%s)" % (
                    it, loss.item(), {k: v.item() for k, v in parts.items()}), file=sys.stderr)
                return 1
            opt.zero_grad()
            loss.backward()
            opt.step()
            losses.append(loss.item())
            print("iteration %d: loss %.4f (%s)" % (it, loss.item(), ", ".join(
                "%s %.4f" % (k.replace("loss_", ""), v.item()) for k, v in parts.items())))
            it += 1
    dt = time.perf_counter() - t0
    print("trained %d iterations of batch %d in %.1f s" % (it, a.batch, dt))
    q = max(1, len(losses) // 4)
    first, last = sum(losses[:q]) / q, sum(losses[-q:]) / q
    print("mean loss: first %d iterations %.4f, last %d %.4f" % (q, first, q, last))
    if a.check_decrease and not last < first:
        print("train_detector: the loss did not go down", file=sys.stderr)
        return 1

    model.eval()
    image, target = ds[0]
    with torch.no_grad():
        (out,) = model([image])
    if set(out) != {"boxes", "labels", "scores"} or out["boxes"].ndim != 2 or \
            out["boxes"].shape[1:] != (4,) or len(out["labels"]) != len(out["boxes"]):
        print("train_detector: unexpected detections %r" % {k: tuple(v.shape) for k, v in out.items()},
              file=sys.stderr)
        return 1
    print("eval on frame 0: %d detections, ground truth %d boxes" % (
        len(out["boxes"]), len(target["boxes"])))
    if a.save:
        torch.save(model.state_dict(), a.save)
        print("saved: %s" % a.save)
    return 0


if __name__ == "__main__":
    sys.exit(main())
