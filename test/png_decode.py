"""A small PNG decoder for the python tests (Debian's python3 has no imaging module by default):
8- or 16-bit grey, RGB and RGBA images, unfiltered into raw bytes."""
import struct
import zlib

CHANNELS = {0: 1, 2: 3, 6: 4}


def png_raw(png):
    """PNG bytes -> (width, height, bytes per pixel, channels, raw bytes row after row)."""
    assert png[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
    pos, idat = 8, b''
    while pos < len(png):
        n, kind = struct.unpack('>I4s', png[pos:pos + 8])
        data = png[pos + 8:pos + 8 + n]
        if kind == b'IHDR':
            width, height, depth, color = struct.unpack('>IIBB', data[:10])
            assert color in CHANNELS and depth in (8, 16), (depth, color)
            ch = CHANNELS[color]
            bpp = ch * depth // 8
        elif kind == b'IDAT':
            idat += data
        pos += 12 + n
    raw, stride = zlib.decompress(idat), width * bpp
    out, prev = bytearray(), bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], (prev[i - bpp] if i >= bpp else 0)
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line
        prev = line
    return width, height, bpp, ch, bytes(out)
