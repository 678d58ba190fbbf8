#!/usr/bin/env python3
"""Writes src/fixed/fx_tables.h: the fixed-point build's tables of 2^-f and
log2(1 + f) at f = i / 256 (i = 0 .. 256), Q2.30 and Q16.16, rounded to
nearest. Run from the top of the checkout: python3 tools/gen_fx_tables.py"""
import math

def arr(name, v):
    s = "static const uint32_t %s[257] = {\n" % name
    for i in range(0, 257, 8):
        s += "    " + ", ".join("%du" % x for x in v[i:i + 8]) + ",\n"
    return s + "};\n"

e = [round(2 ** (-i / 256) * (1 << 30)) for i in range(257)]
l = [round(math.log2(1 + i / 256) * (1 << 16)) for i in range(257)]
out = ["/*\n * fx_tables.h - the fixed-point build's two function tables, written by\n"
       " * tools/gen_fx_tables.py (do not edit): 2^-f and log2(1 + f) at f = i / 256,\n"
       " * i = 0 .. 256, in Q2.30 and Q16.16, rounded to nearest.\n */",
       "#ifndef GROTTO_FX_TABLES_H\n#define GROTTO_FX_TABLES_H\n\n#include <stdint.h>\n",
       arr("fx_exp2_neg", e), arr("fx_log2_1p", l), "#endif"]
open("src/fixed/fx_tables.h", "w").write("\n".join(out) + "\n")
