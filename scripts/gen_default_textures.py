#!/usr/bin/python3
"""Generate the small textures of the bundled database (materials_db/textures).

    /usr/bin/python3 scripts/gen_default_textures.py [OUTPUT_DIR]

Standard library only (zlib and struct write the PNG files by hand), and
deterministic: the same script writes byte-identical files, so the committed
images can be checked against it.  The images are 8-bit sRGB PNGs:

    wood_grain_albedo.png   256 x 256  tileable oak-like growth rings
    checker.png              64 x  64  8 x 8 light/dark checker (tileable)
    road_sign_face.png      128 x 128  "no entry" face: red disc, white bar
    book_cover.png          128 x 192  dark blue cloth with a gold frame

scripts/gen_materials_db.py (the generator of the bundled database) runs these
functions and loads the images into its materials, and the add-on's export
copies them to materials_db/textures; running this script alone writes the
same bytes there.  The database loader only checks that they exist, the
renderer decodes them.
"""

import math
import os
import struct
import sys
import zlib


def write_png(path, width, height, rows):
    """rows: height lists of width (r, g, b) tuples of ints 0..255."""
    raw = bytearray()
    for row in rows:
        raw.append(0)  # filter type: none
        for r, g, b in row:
            raw += bytes((r, g, b))

    def chunk(kind, data):
        body = kind + data
        return (struct.pack(">I", len(data)) + body +
                struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF))

    png = b"\x89PNG\r\n\x1a\n"
    png += chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    # sRGB chunk, rendering intent perceptual
    png += chunk(b"sRGB", b"\x00")
    png += chunk(b"IDAT", zlib.compress(bytes(raw), 9))
    png += chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def hash01(x, y, seed):
    """A deterministic value in [0, 1) for integer lattice point (x, y)."""
    h = (x * 374761393 + y * 668265263 + seed * 2147483647) & 0xFFFFFFFF
    h = ((h ^ (h >> 13)) * 1274126177) & 0xFFFFFFFF
    h ^= h >> 16
    return h / 4294967296.0


def value_noise(x, y, period_x, period_y, seed):
    """Smooth tileable value noise in [0, 1)."""
    x0, y0 = int(math.floor(x)), int(math.floor(y))
    fx, fy = x - x0, y - y0
    sx, sy = fx * fx * (3 - 2 * fx), fy * fy * (3 - 2 * fy)

    def v(i, j):
        return hash01(i % period_x, j % period_y, seed)

    a = v(x0, y0) + (v(x0 + 1, y0) - v(x0, y0)) * sx
    b = v(x0, y0 + 1) + (v(x0 + 1, y0 + 1) - v(x0, y0 + 1)) * sx
    return a + (b - a) * sy


def clamp8(v):
    return max(0, min(255, int(round(v))))


def mix(c0, c1, t):
    return tuple(a + (b - a) * t for a, b in zip(c0, c1))


def wood_grain(size=256):
    light = (196, 146, 92)
    dark = (132, 86, 48)
    rows = []
    for y in range(size):
        row = []
        for x in range(size):
            u, v = x / size, y / size
            # distortion keeps the rings from being perfectly straight; the
            # noise periods divide the image so the texture tiles.
            d = value_noise(u * 4, v * 8, 4, 8, 1) - 0.5
            fine = value_noise(u * 64, v * 4, 64, 4, 2)
            rings = 0.5 + 0.5 * math.sin(2 * math.pi * (u * 12 + d * 0.7))
            t = min(1.0, max(0.0, 0.75 * rings ** 3 + 0.25 * fine))
            row.append(tuple(clamp8(c) for c in mix(light, dark, t)))
        rows.append(row)
    return size, size, rows


def checker(size=64, cells=8):
    light, dark = (230, 230, 230), (90, 90, 90)
    step = size // cells
    rows = [[light if ((x // step) + (y // step)) % 2 == 0 else dark
             for x in range(size)] for y in range(size)]
    return size, size, rows


def road_sign_face(size=128):
    backing = (170, 172, 175)       # galvanised plate around the disc
    red = (200, 16, 32)
    white = (245, 245, 245)
    rows = []
    c = (size - 1) / 2.0
    radius = size * 0.46
    ss = 4  # 4 x 4 supersampling for smooth edges
    for y in range(size):
        row = []
        for x in range(size):
            acc = [0.0, 0.0, 0.0]
            for j in range(ss):
                for i in range(ss):
                    px = x + (i + 0.5) / ss - 0.5 - c
                    py = y + (j + 0.5) / ss - 0.5 - c
                    r = math.hypot(px, py)
                    if r > radius:
                        col = backing
                    elif r > radius * 0.93:
                        col = white  # thin white rim
                    elif abs(py) < radius * 0.17 and abs(px) < radius * 0.68:
                        col = white  # the bar
                    else:
                        col = red
                    for k in range(3):
                        acc[k] += col[k]
            row.append(tuple(clamp8(a / (ss * ss)) for a in acc))
        rows.append(row)
    return size, size, rows


def book_cover(width=128, height=192):
    cloth = (24, 40, 92)
    gold = (205, 160, 60)
    rows = []
    for y in range(height):
        row = []
        for x in range(width):
            weave = 0.9 + 0.1 * hash01(x, y, 7)
            col = tuple(c * weave for c in cloth)
            border = min(x, y, width - 1 - x, height - 1 - y)
            if 8 <= border < 11:
                col = gold
            # two title bars and an ornament line
            if 40 <= y < 52 and 24 <= x < width - 24:
                col = gold
            if 60 <= y < 66 and 36 <= x < width - 36:
                col = gold
            if 150 <= y < 153 and 44 <= x < width - 44:
                col = gold
            row.append(tuple(clamp8(c) for c in col))
        rows.append(row)
    return width, height, rows


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    out = argv[1] if len(argv) > 1 else os.path.join(
        here, "..", "materials_db", "textures")
    os.makedirs(out, exist_ok=True)
    for name, make in (("wood_grain_albedo.png", wood_grain),
                       ("checker.png", checker),
                       ("road_sign_face.png", road_sign_face),
                       ("book_cover.png", book_cover)):
        w, h, rows = make()
        write_png(os.path.join(out, name), w, h, rows)
        print(os.path.join(out, name))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
