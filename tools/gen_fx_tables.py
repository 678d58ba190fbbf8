#!/usr/bin/env python3
"""Writes src/fixed/fx_tables.h: the fixed-point build's tables of 2^-f and
log2(1 + f) at f = i / 256 (i = 0 .. 256), Q2.30 and Q16.16, and of
sin(2 pi i / 1024) (i = 0 .. 1024) in Q2.30 (signed), rounded to nearest.
Run from the top of the checkout: python3 tools/gen_fx_tables.py"""
import math

def arr(name, v):
    s = "static const uint32_t %s[257] = {\n" % name
    for i in range(0, 257, 8):
        s += "    " + ", ".join("%du" % x for x in v[i:i + 8]) + ",\n"
    return s + "};\n"

def arr_s(name, v):
    s = "static const int32_t %s[%d] = {\n" % (name, len(v))
    for i in range(0, len(v), 8):
        s += "    " + ", ".join("%d" % x for x in v[i:i + 8]) + ",\n"
    return s + "};\n"

e = [round(2 ** (-i / 256) * (1 << 30)) for i in range(257)]
sn = [round(math.sin(2 * math.pi * i / 1024) * (1 << 30)) for i in range(1025)]
l = [round(math.log2(1 + i / 256) * (1 << 16)) for i in range(257)]
out = ["/*\n * fx_tables.h - the fixed-point build's function tables, written by\n"
       " * tools/gen_fx_tables.py (do not edit): 2^-f and log2(1 + f) at f = i / 256,\n"
       " * i = 0 .. 256, in Q2.30 and Q16.16, and sin(2 pi i / 1024), i = 0 .. 1024,\n"
       " * in Q2.30, rounded to nearest.\n */",
       "#ifndef GROTTO_FX_TABLES_H\n#define GROTTO_FX_TABLES_H\n\n#include <stdint.h>\n",
       arr("fx_exp2_neg", e), arr("fx_log2_1p", l), arr_s("fx_sin", sn), "#endif"]
open("src/fixed/fx_tables.h", "w").write("\n".join(out) + "\n")
