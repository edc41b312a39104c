"""Pillow's reading of the PNGs `harness report` draws (tests/pictures.rs): for each file named,
its path, width, height and the CRC-32 of its pixels as 8-bit RGB rows, one line each. Pillow
checks the signature and every chunk's CRC (verify), then decodes. Exit 3 without Pillow."""

import sys
import zlib

try:
    from PIL import Image
except ImportError as e:
    print(f"no Pillow: {e}", file=sys.stderr)
    sys.exit(3)

for path in sys.argv[1:]:
    with Image.open(path) as im:
        assert im.format == "PNG", (path, im.format)
        im.verify()
    with Image.open(path) as im:
        rgb = im.convert("RGB")
        print(path, rgb.width, rgb.height, zlib.crc32(rgb.tobytes()))
