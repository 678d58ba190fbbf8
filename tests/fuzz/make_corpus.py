#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (tests/fuzz/corpus/<target>/)
and their dictionaries (tests/fuzz/<target>.dict); docs/robustness.md.

Run from the repository root: python3 tests/fuzz/make_corpus.py. The output
is committed; rerun only to change the seeds. Every seed is small (a few KB
at most) and valid or nearly so, so that the fuzzer starts from the readers'
deep paths. The cache seeds are built here with their own CRC-64/XZ
(docs/cache.md), independent of src/io/cache.c.
"""
import os
import struct

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def dict_file(target, words):
    with open(os.path.join(ROOT, target + ".dict"), "w") as f:
        f.write("# libFuzzer dictionary for fuzz_%s (written by make_corpus.py)\n" % target)
        for w in words:
            if isinstance(w, str):
                w = w.encode()
            f.write('"' + "".join(
                chr(b) if 0x20 <= b < 0x7f and chr(b) not in '"\\' else "\\x%02x" % b
                for b in w) + '"\n')


# ---- scene files: the demos, the golden quick scene, and a few edge forms ----
for d in ("demos", os.path.join("tests", "golden")):
    for n in sorted(os.listdir(d)):
        if n.endswith(".ini"):
            with open(os.path.join(d, n), "rb") as f:
                put("scene", n, f.read())
put("scene", "forms.ini",
    "\ufeff# BOM, CRLF, comments, quotes, vectors with commas\r\n"
    "[camera]\r\nposition = 0, 1.5, 20   # a comment\r\nlook_at = 0 1 -10\r\nup = 0 2 0\r\n"
    "[sun]\ndirection = 1 1 1\nradiance = 5\n"
    "[sky]\nmodel = envmap\nenvmap = \"sky #1.pfm\"\n"
    "[water]\ntype = jerlov-IB\ndepth = 5e0\n"
    "[waves]\nmodel = gerstner\ngerstner = 0 10 0.1 0.5 0; 45 3 0.02 0.3 90\n"
    "calm_box = -5 -5 5 5\n"
    "[cave]\nmesh = \"cave.obj\"\n"
    "[render]\nextent = -10 -10 10 10\nfloor_grid = 8 8\nvolume_grid = 4 4 4\nseed = 4294967295\n")
put("scene", "spectrum.ini",
    "[waves]\nmodel = spectrum\nspectrum = phillips\nwind_speed = 12\nresolution = 64\n"
    "choppy = 1.5\n[render]\nmethod = reference\nsun_visibility = grid\n"
    "interface = paper\nocclusion = above_water\noccluded_reflection = black\n"
    "[sun]\nelevation = 30\nazimuth = -45\n")

SCENE_WORDS = ["[camera]", "[image]", "[sun]", "[sky]", "[water]", "[waves]", "[cave]",
               "[render]", " = ", "=", "#", "\"", ",", ";", "\r\n", "\ufeff",
               "position", "look_at", "up", "vfov", "width", "height", "exposure",
               "direction", "elevation", "azimuth", "radiance", "angular_radius",
               "model", "color", "turbidity", "intensity", "envmap", "type", "ior",
               "sigma_a", "sigma_s", "g", "depth", "floor_albedo", "grid", "gerstner",
               "spectrum", "wind_speed", "wind_direction", "fetch", "patch", "resolution",
               "choppy", "calm", "calm_box", "calm_blend", "mesh", "albedo", "ambient",
               "method", "threads", "seed", "floor_grid", "volume_grid", "rays", "sh_bands",
               "steps", "spp", "extent", "interface", "occlusion", "occluded_reflection",
               "sun_visibility", "tone", "clamp", "filmic", "analytic", "constant", "flat", "phillips", "jonswap",
               "builtin", "none", "fast", "reference", "first_light", "auto", "physical",
               "paper", "full", "above_water", "rock", "black", "traced", "jerlov-IA",
               "clear-ocean", "pure", "nan", "inf", "-0", "1e38", "1e-40", "1e-20", "1e-45", "4294967296",
               "16384", "0.5", "-1"]
dict_file("scene", SCENE_WORDS)

# ---- --set assignments (one a line) -----------------------------------------
put("set", "readme.txt", "water.depth=5\nsun.elevation=30\n")
put("set", "many.txt",
    "camera.position = 0 2 30\ncamera.up=0,1,0\nimage.width=64\nimage.height=48\n"
    "sky.model=constant\nsky.color=0.2 0.3 0.5\nwater.type=jerlov-II\nwaves.model=gerstner\n"
    "waves.gerstner=0 10 0.1 0.5 0;90 4 0.05 0.4 10\nwaves.calm_box=-1 -1 1 1\n"
    "cave.mesh=none\nrender.rays=16\nrender.extent=auto\nrender.volume_grid=4 4 4\n"
    "sun.direction=0 1 -1\nsun.azimuth=20\nimage.exposure=auto\nimage.exposure=-2.5\n"
    "image.tone=filmic\n")
put("set", "paths.txt", "sky.envmap=\"a b.hdr\"\ncave.mesh=builtin\ncave.mesh=\"none\"\n"
    "render.seed=4294967295\nwaves.resolution=128\n")
put("set", "bad.txt", "water.ior=abc\nnosection=1\nsun.=1\n.x=1\nrender.rays=0\nwater.g=1\n")
dict_file("set", [w for w in SCENE_WORDS if not w.startswith("[")] +
          ["camera.", "image.", "sun.", "sky.", "water.", "waves.", "cave.", "render.", "\n"])

# ---- OBJ --------------------------------------------------------------------
put("obj", "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
put("obj", "forms.obj",
    "# every accepted form\r\nmtllib a.mtl\no cave\ng rock\ns 1\nusemtl stone\n"
    "v 0 0 0\nv 1 0 0 1\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\nvt 0 0\nvt 1 0\nvn 0 0 1\n"
    "f 1/1 2/2 3/1\nf 1//1 3//1 4//1\nf 1/1/1 2/2/1 3/1/1 4/2/1\nf -4 -3 -2 -1\n"
    "f 5 6 7\nv 2 0 0\nv 2 1 0 \\\n\nv 3 1 1e-3\nl 1 2\np 3\n")
put("obj", "cube.obj",
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 1 2 3 4\nf 5 8 7 6\nf 1 5 6 2\nf 2 6 7 3\nf 3 7 8 4\nf 5 1 4 8\n")
put("obj", "cont.obj", "v 0 0 0\nv 1 \\\r\n 0 0\nv 0 1 0\nf 1 \\\n 2 3 # tail\n")
dict_file("obj", ["v ", "vt ", "vn ", "f ", "o ", "g ", "s ", "l ", "p ", "usemtl ", "mtllib ",
                  "/", "//", "#", "\\\n", "\\\r\n", "\r\n", "-1", "4294967296", "268435457",
                  "1e39", "nan", "inf", "0x1p3"])

# ---- PFM --------------------------------------------------------------------
def pfm(kind, w, h, scale, vals, little):
    hdr = ("%s\n%d %d\n%s\n" % (kind, w, h, scale)).encode()
    return hdr + b"".join(struct.pack("<f" if little else ">f", v) for v in vals)

put("pfm", "rgb-le.pfm", pfm("PF", 2, 2, "-1.0", [0.1 * i for i in range(12)], True))
put("pfm", "grey-be.pfm", pfm("Pf", 3, 1, "1", [0.5, 1.0, 2.0], False))
put("pfm", "sky-le.pfm", pfm("PF", 8, 4, "-1", [(i % 7) * 0.25 for i in range(96)], True))
dict_file("pfm", ["PF", "Pf", "\n", " ", "-1.0", "1.0", "32768", "32769", "0", "nan",
                  "\x00\x00\x80\x7f", "\x00\x00\xc0\x7f", "\x00\x00\x80\xbf"])

# ---- Radiance .hdr ------------------------------------------------------------
def hdr_header(w, h, extra=()):
    return ("#?RADIANCE\n# a comment\nFORMAT=32-bit_rle_rgbe\n%s\n-Y %d +X %d\n"
            % ("".join(e + "\n" for e in extra), h, w)).encode()

def rle_component(vals):
    out = bytearray()
    i = 0
    while i < len(vals):
        j = i
        while j < len(vals) and j - i < 127 and vals[j] == vals[i]:
            j += 1
        if j - i >= 3:
            out += bytes([128 + j - i, vals[i]])
            i = j
        else:
            k = i
            while k < len(vals) and k - i < 128 and not (
                    k + 2 < len(vals) and vals[k] == vals[k + 1] == vals[k + 2]):
                k += 1
            out += bytes([k - i]) + bytes(vals[i:k])
            i = k
    return bytes(out)

flat = hdr_header(2, 2) + bytes([128, 64, 32, 129, 0, 0, 0, 0, 255, 255, 255, 120, 1, 2, 3, 140])
put("hdr", "flat.hdr", flat)
w = 16
rows = b""
for y in range(3):
    px = [(min(255, 16 * x), 100, 200 if x > 8 else 50, 128 + y) for x in range(w)]
    rows += bytes([2, 2, w >> 8, w & 255])
    for c in range(4):
        rows += rle_component([p[c] for p in px])
put("hdr", "rle.hdr", hdr_header(w, 3, ["EXPOSURE=2", "EXPOSURE=0.5"]) + rows)
put("hdr", "rgbe.hdr", b"#?RGBE\r\nSOFTWARE=x\r\n\r\n-Y 1 +X 3\r\n" + bytes(range(1, 13)))
dict_file("hdr", ["#?RADIANCE\n", "#?RGBE\n", "FORMAT=32-bit_rle_rgbe\n", "FORMAT=32-bit_rle_xyze\n",
                  "EXPOSURE=", "-Y ", "+X ", "+Y ", "-X ", "\n\n", "\x02\x02", "\x01\x01\x01",
                  "32768", "1e-30"])

# ---- the cache --------------------------------------------------------------
POLY = 0xC96C5795D7870F42


def crc64(data):
    crc = 0xFFFFFFFFFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ POLY if crc & 1 else crc >> 1
    return crc ^ 0xFFFFFFFFFFFFFFFF


assert crc64(b"123456789") == 0x995DC9BBDF1939FA
MAGIC = bytes([0x89, 0x47, 0x52, 0x43, 0x0D, 0x0A, 0x1A, 0x0A])
KEY = 0x0123456789ABCDEF


def cache(key, sections):
    total = sum(len(v) for _, v in sections)
    n = len(sections)
    size = 56 + 16 * n + 4 * total
    h = MAGIC + struct.pack("<IIQQII", 1, 0x01020304, key, size, n, 0)
    for tag, vals in sections:
        h += tag.encode() + struct.pack("<IQ", 0, len(vals))
    h += struct.pack("<Q", crc64(h))
    body = h
    for _, vals in sections:
        body += b"".join(struct.pack("<f", v) for v in vals)
    return body + struct.pack("<Q", crc64(body))


FLOR = [0.5 * i - 2.0 for i in range(12)]
VOLU = [1.0 / (i + 1) for i in range(8)]
put("cache", "valid.bin", cache(KEY, [("FLOR", FLOR), ("VOLU", VOLU)]))
put("cache", "stale.bin", cache(KEY ^ 1, [("FLOR", FLOR), ("VOLU", VOLU)]))
put("cache", "three.bin", cache(7, [("FLOR", FLOR[:3]), ("VOLU", []), ("SHCO", VOLU)]))
put("cache", "empty.bin", cache(KEY, []))
dict_file("cache", [MAGIC, "FLOR", "VOLU", struct.pack("<I", 1), struct.pack("<I", 0x01020304),
                    struct.pack("<Q", KEY), struct.pack("<I", 64), struct.pack("<I", 65),
                    b"\x00\x00\x80\x7f", b"\x00\x00\xc0\xff"])
print("corpus written under", CORPUS)
