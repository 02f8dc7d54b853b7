#!/usr/bin/python3
"""Convert GIMP pattern files (.pat) to binary PPM images (stdlib only).

GIMP's pattern format (gimp/devel-docs/pat.txt): a big-endian header of five 32-bit
words -- header size, version (1), width, height, bytes per pixel (1 grey, 2 grey+alpha,
3 RGB, 4 RGBA) -- then the magic "GPAT", the pattern's name (UTF-8, NUL-terminated) up
to the header size, then width * height * bytes pixel bytes, row by row.

usage: gimp_pattern_to_ppm.py IN.pat OUT.ppm
"""
import struct
import sys


def read_pattern(path):
    with open(path, "rb") as f:
        data = f.read()
    if len(data) < 24:
        raise ValueError(f"{path}: too short for a GIMP pattern header")
    header_size, version, width, height, depth = struct.unpack(">5I", data[:20])
    if data[20:24] != b"GPAT" or version != 1:
        raise ValueError(f"{path}: not a GIMP pattern (magic {data[20:24]!r}, version {version})")
    if depth not in (1, 2, 3, 4) or not (0 < width <= 8192 and 0 < height <= 8192):
        raise ValueError(f"{path}: unsupported pattern {width}x{height}x{depth}")
    pixels = data[header_size:header_size + width * height * depth]
    if len(pixels) != width * height * depth:
        raise ValueError(f"{path}: pixel data is truncated")
    rgb = bytearray(width * height * 3)
    for i in range(width * height):
        px = pixels[i * depth:(i + 1) * depth]
        if depth <= 2:  # grey (+ alpha, dropped)
            rgb[3 * i:3 * i + 3] = bytes((px[0],)) * 3
        else:  # RGB (+ alpha, dropped)
            rgb[3 * i:3 * i + 3] = px[:3]
    return width, height, bytes(rgb)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[-1])
    width, height, rgb = read_pattern(sys.argv[1])
    with open(sys.argv[2], "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (width, height))
        f.write(rgb)


if __name__ == "__main__":
    main()
