#!/usr/bin/env python3
"""Makes the pixel-art sprite of scenes/sprite.json: a 16 x 16 gem on a stone tile, drawn here
(no external asset), written as colour.png (sRGB, each art pixel 8 x 8 texels) and height.png
(16-bit grey: a smooth dome for the gem, a bevelled tile), then normal.png with
`relief height2normal`. Run from the repository root after building: python3 scenes/sprite/make_sprite.py"""
import math, os, struct, subprocess, sys, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ART, UP = 16, 8
N = ART * UP

def png(path, w, h, rows, channels, bits):
    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
    colour_type = {1: 0, 3: 2}[channels]
    raw = b"".join(b"\x00" + r for r in rows)
    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bits, colour_type, 0, 0, 0))
    data += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(data)

PALETTE = {"stone": (96, 92, 104), "mortar": (52, 48, 60), "gem": (40, 170, 220),
           "gem_light": (150, 230, 250), "gem_dark": (20, 90, 150), "gold": (220, 170, 50)}

def art_pixel(i, j):
    c = (ART - 1) / 2.0
    r = math.hypot(i - c, j - c)
    if i in (0, ART - 1) or j in (0, ART - 1):
        return "mortar"
    if r < 4.2:
        if (i - c) + (j - c) < -3:
            return "gem_light"
        return "gem" if r < 3.2 else "gem_dark"
    if r < 5.2:
        return "gold"
    return "stone"

def height(x, y):
    """Smooth height in [0, 1] at texel (x, y) (texel centres)."""
    u, v = (x + 0.5) / N * ART, (y + 0.5) / N * ART  # in art pixels
    c = ART / 2.0
    r = math.hypot(u - c, v - c)
    edge = min(u, v, ART - u, ART - v)          # distance to the tile border
    tile = 0.35 * min(1.0, max(0.0, (edge - 1.0) / 1.5))  # bevelled tile, mortar at 0
    ring = 0.5 * max(0.0, 1.0 - abs(r - 4.7) / 0.8) ** 2 if r < 5.5 else 0.0
    dome = 0.35 + 0.65 * math.sqrt(max(0.0, 1.0 - (r / 4.2) ** 2)) if r < 4.2 else 0.0
    return max(tile, ring + 0.35 * (r < 5.5), dome)

colour_rows, height_rows = [], []
for y in range(N):
    crow, hrow = bytearray(), bytearray()
    for x in range(N):
        crow += bytes(PALETTE[art_pixel(x // UP, y // UP)])
        hrow += struct.pack(">H", int(round(min(1.0, height(x, y)) * 65535)))
    colour_rows.append(bytes(crow))
    height_rows.append(bytes(hrow))
png(os.path.join(HERE, "colour.png"), N, N, colour_rows, 3, 8)
png(os.path.join(HERE, "height.png"), N, N, height_rows, 1, 16)
relief = sys.argv[1] if len(sys.argv) > 1 else "build/tools/relief"
# The sprite is 1 x 1 world units with a relief 8 cm deep.
subprocess.run([relief, "height2normal", os.path.join(HERE, "height.png"), "-o",
                os.path.join(HERE, "normal.png"), "--depth", "0.08", "--extent", "1,1",
                "--filter", "sobel", "--wrap", "clamp", "--bits", "16", "-q"], check=True)
print("wrote colour.png, height.png, normal.png in", HERE)
