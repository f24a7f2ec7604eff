# Writes hills-sky.png beside this file: python3 scenes/textures/hills-sky.py
# A small procedural equirectangular sky (512 x 256, sRGB PNG): a blue gradient sky,
# a sun with a halo, hills on the horizon and a ground below. Longitude runs left to
# right with the image centre facing -z; the top row is the zenith.
import math, struct, zlib
W, H = 512, 256
sun_lon, sun_lat = math.radians(50.0), math.radians(22.0)
sun_dir = (math.cos(sun_lat) * math.sin(sun_lon), math.sin(sun_lat), -math.cos(sun_lat) * math.cos(sun_lon))
def srgb(x):
    x = max(0.0, min(1.0, x))
    return x * 12.92 if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055
def hills(lon):
    return math.radians(2.0 + 1.6 * math.sin(3 * lon + 0.5) + 1.1 * math.sin(7 * lon + 2.0) + 0.6 * math.sin(13 * lon))
rows = []
for y in range(H):
    lat = (0.5 - (y + 0.5) / H) * math.pi
    row = bytearray([0])
    for x in range(W):
        lon = ((x + 0.5) / W - 0.5) * 2 * math.pi
        d = (math.cos(lat) * math.sin(lon), math.sin(lat), -math.cos(lat) * math.cos(lon))
        if lat > hills(lon):
            t = max(0.0, math.sin(lat)) ** 0.5
            c = [0.75 * (1 - t) + 0.12 * t, 0.82 * (1 - t) + 0.3 * t, 0.95 * (1 - t) + 0.8 * t]
            cos_sun = sum(a * b for a, b in zip(d, sun_dir))
            glow = 0.35 * math.exp((cos_sun - 1) * 30.0)
            c = [ci + glow * w for ci, w in zip(c, (1.0, 0.85, 0.6))]
            if cos_sun > math.cos(math.radians(2.5)):
                c = [1.0, 0.97, 0.9]
        elif lat > 0:
            shade = 0.7 + 0.3 * math.sin(5 * lon)
            c = [0.1 * shade, 0.16 * shade, 0.08 * shade]
        else:
            t = min(1.0, -lat / (math.pi / 2))
            c = [0.1 - 0.04 * t, 0.12 - 0.05 * t, 0.07 - 0.03 * t]
        row += bytes(round(255 * srgb(ci)) for ci in c)
    rows.append(bytes(row))
raw = b"".join(rows)
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
open(__file__.replace(".py", ".png"), "wb").write(png)
print(len(png))
