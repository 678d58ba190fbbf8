#!/usr/bin/env python3
"""Generates src/core/math_coeffs.h: the polynomial coefficients and tables
that src/core/math.c uses.  Run from the repository root:

    python3 tools/gen_math_coeffs.py > src/core/math_coeffs.h

Needs mpmath (Debian: python3-mpmath).  Deterministic: same output every run.

Method.  Each polynomial is a weighted minimax approximation computed by the
Remez exchange algorithm (Remez 1934; see J.-M. Muller, "Elementary
Functions: Algorithms and Implementation", 3rd ed., 2016, ch. 3) run on a
dense grid in 60-digit arithmetic.  The weight makes the error relative to
the final function value (not to the fitted remainder), so the printed
"rel err" is the relative error the approximation adds to the function
before the coefficients are rounded to float/double.  Coefficients are then
rounded to the target format; the error after rounding is printed too.
Tables are exact values rounded to nearest (hi) plus the rounded remainder
(lo).
"""
import struct
import sys
import mpmath as mp

mp.mp.dps = 60


def to_f32(v):
    return struct.unpack('<f', struct.pack('<f', float(v)))[0] if abs(v) < 1e38 else float(v)


def f32_round(v):
    """Round an mpf to the nearest float32 (via double: exact enough, the
    double rounding can only matter at exact ties which do not occur)."""
    d = float(v)
    f = struct.unpack('<f', struct.pack('<f', d))[0]
    # correct a possible double-rounding error
    cands = [f, nextf(f, 1), nextf(f, -1)]
    return min(cands, key=lambda c: abs(mp.mpf(c) - v))


def nextf(f, d):
    b = struct.unpack('<I', struct.pack('<f', f))[0]
    if f == 0.0:
        b = 1 if d > 0 else 0x80000001
    elif (f > 0) == (d > 0):
        b += 1
    else:
        b -= 1
    return struct.unpack('<f', struct.pack('<I', b & 0xffffffff))[0]


def f64_round(v):
    return float(v)  # mpmath rounds to nearest


def hexf(v, single):
    """A C99 hexadecimal literal with the exact value."""
    if v == 0:
        return '0.0f' if single else '0.0'
    s = float(v).hex()  # exact: float32 values are exact doubles
    return s + ('f' if single else '')


def remez(g, w, a, b, powers, iters=40, npts=6000):
    """Minimise max |w(x) (g(x) - sum c_i x^p_i)| over [a,b].  Returns c."""
    n = len(powers)
    grid = [a + (b - a) * (1 - mp.cos(mp.pi * k / (npts - 1))) / 2 for k in range(npts)]
    gv = [g(x) for x in grid]
    wv = [w(x) for x in grid]
    # initial reference: Chebyshev extrema mapped to grid indices
    ref = sorted(set(int(round((npts - 1) * (1 - mp.cos(mp.pi * j / (n)))) / 2) for j in range(n + 1)))
    while len(ref) < n + 1:
        ref = sorted(set(ref + [len(ref)]))
    c = None
    best = None
    for _ in range(iters):
        # solve sum c_i w x^p_i + (-1)^j E = w g   at the n+1 reference points
        A = mp.matrix(n + 1, n + 1)
        rhs = mp.matrix(n + 1, 1)
        for j, idx in enumerate(ref):
            x = grid[idx]
            for i, p in enumerate(powers):
                A[j, i] = wv[idx] * x ** p
            A[j, n] = (-1) ** j
            rhs[j] = wv[idx] * gv[idx]
        sol = mp.lu_solve(A, rhs)
        c = [sol[i] for i in range(n)]
        err = [wv[k] * (gv[k] - sum(ci * grid[k] ** p for ci, p in zip(c, powers))) for k in range(npts)]
        m = max(abs(e) for e in err)
        if best is None or m < best[0]:
            best = (m, c)
        # new reference: extrema of alternating sign runs
        ext = []
        k = 0
        while k < npts:
            s = mp.sign(err[k])
            j = k
            bi = k
            while j < npts and mp.sign(err[j]) == s:
                if abs(err[j]) > abs(err[bi]):
                    bi = j
                j += 1
            if s != 0:
                ext.append(bi)
            k = j
        while len(ext) > n + 1:
            # drop the smaller end, or merge the weakest
            if abs(err[ext[0]]) < abs(err[ext[-1]]):
                ext.pop(0)
            else:
                ext.pop()
        if len(ext) < n + 1:
            break
        if ext == ref:
            break
        ref = ext
    return best[1], best[0]


def max_err(g, w, a, b, powers, c, npts=20000):
    m = 0
    for k in range(npts):
        x = a + (b - a) * mp.mpf(k) / (npts - 1)
        e = abs(w(x) * (g(x) - sum(mp.mpf(ci) * x ** p for ci, p in zip(c, powers))))
        if e > m:
            m = e
    return m


out = []


def emit(s=''):
    out.append(s)


def poly(name, g, w, a, b, degree, single, comment, powers=None):
    if powers is None:
        powers = list(range(degree + 1))
    c, e = remez(g, w, a, b, powers)
    cr = [f32_round(ci) if single else f64_round(ci) for ci in c]
    er = max_err(g, w, a, b, powers, cr)
    emit('/* %s: %s on [%s, %s], degree %d; minimax rel err 2^%.1f, '
         'after rounding 2^%.1f */' % (name, comment, mp.nstr(a, 6), mp.nstr(b, 6), powers[-1],
                                        float(mp.log(e, 2)), float(mp.log(er, 2))))
    for i, v in enumerate(cr):
        emit('#define %s%d %s' % (name, i, hexf(v, single)))
    sys.stderr.write('%s: err 2^%.1f rounded 2^%.1f\n' % (name, float(mp.log(e, 2)), float(mp.log(er, 2))))
    return cr


def safe(f, lim):
    def h(x):
        if x == 0:
            return mp.mpf(lim)
        return f(x)
    return h


emit('/* Generated by tools/gen_math_coeffs.py - do not edit by hand. */')
emit('#ifndef GROTTO_MATH_COEFFS_H')
emit('#define GROTTO_MATH_COEFFS_H')
emit('')

LN2 = mp.log(2)

# ---- exp: Tang's table method.  e^r = 1 + r + r^2 E(r), |r| <= ln2/(2N).
for single, N, deg, pre in ((True, 32, 1, 'EXPF_C'), (False, 128, 3, 'EXP_C')):
    a = LN2 / (2 * N) * mp.mpf('1.002')
    g = safe(lambda r: (mp.exp(r) - 1 - r) / r ** 2, '0.5')
    w = lambda r: r ** 2 / mp.exp(r)
    poly(pre, g, w, -a, a, deg, single, 'e^r = 1 + r + r^2 E(r), E')

# ---- log1p(r) = r - r^2/2 + r^3 Q(r) on the table's range of r.
OFF32 = 0x3f338000
OFF64 = 0x3fe6700000000000


def f32_of_bits(b):
    return struct.unpack('<f', struct.pack('<I', b))[0]


def log_table(single):
    rows = []
    rmax = mp.mpf(0)
    rmin = mp.mpf(0)
    for i in range(128):
        lo = mp.mpf(f32_of_bits(OFF32 + i * 0x10000))
        hi = mp.mpf(f32_of_bits(OFF32 + (i + 1) * 0x10000))
        if OFF32 + i * 0x10000 <= 0x3f800000 < OFF32 + (i + 1) * 0x10000:
            c = mp.mpf(1)
        else:
            mid = (lo + hi) / 2
            c = mp.mpf(f32_round(1 / mid)) if single else mp.mpf(f64_round(1 / mid))
        L = -mp.log(c)
        q = 16 if single else 42
        Lhi = mp.nint(L * 2 ** q) / 2 ** q
        Llo = f32_round(L - Lhi) if single else f64_round(L - Lhi)
        rmax = max(rmax, hi * c - 1)
        rmin = min(rmin, lo * c - 1)
        rows.append((c, Lhi, Llo))
    return rows, rmin, rmax


for single, pre, tname, deg in ((True, 'LOGF_C', 'logf_tab', 1), (False, 'LOG_C', 'log_tab', 4)):
    rows, rmin, rmax = log_table(single)
    g = safe(lambda r: (mp.log1p(r) - r + r ** 2 / 2) / r ** 3, mp.mpf(1) / 3)
    w = lambda r: r ** 3 / mp.log1p(r) if r != 0 else mp.mpf(0)
    poly(pre, g, w, rmin * mp.mpf('1.001'), rmax * mp.mpf('1.001'), deg, single,
         'log1p(r) = r - r^2/2 + r^3 Q(r), Q')
    emit('/* %s[i] = {c, log(1/c) hi (a multiple of 2^-%d), lo}: c ~ 1/(midpoint of '
         'interval i); |r| = |z c - 1| <= %s */' % (tname, 16 if single else 42, mp.nstr(max(-rmin, rmax), 5)))
    ty = 'float' if single else 'double'
    emit('static const %s %s[128][3] = {' % (ty, tname))
    for c, Lhi, Llo in rows:
        emit('    {%s, %s, %s},' % (hexf(float(c), single), hexf(float(Lhi), single), hexf(Llo, single)))
    emit('};')

# ---- exp tables 2^(j/N)
for single, N, tname in ((True, 32, 'expf_tab'), (False, 128, 'exp_tab')):
    ty = 'float' if single else 'double'
    emit('/* %s[j] = 2^(j/%d) as {hi, lo} */' % (tname, N))
    emit('static const %s %s[%d][2] = {' % (ty, tname, N))
    for j in range(N):
        v = mp.power(2, mp.mpf(j) / N)
        h = f32_round(v) if single else f64_round(v)
        l = f32_round(v - mp.mpf(h)) if single else f64_round(v - mp.mpf(h))
        emit('    {%s, %s},' % (hexf(h, single), hexf(l, single)))
    emit('};')

# ---- sin/cos kernels on |r| <= pi/4 (+ margin for the reduction's rounding)
R = mp.pi / 4 * mp.mpf('1.0001')
Z = R ** 2
for single, sdeg, cdeg, ps, pc in ((True, 3, 2, 'SINF_C', 'COSF_C'), (False, 6, 5, 'SIN_C', 'COS_C')):
    gs = safe(lambda z: (mp.sin(mp.sqrt(z)) - mp.sqrt(z)) / mp.sqrt(z) ** 3, -mp.mpf(1) / 6)
    ws = lambda z: mp.sqrt(z) ** 3 / mp.sin(mp.sqrt(z)) if z != 0 else mp.mpf(0)
    poly(ps, gs, ws, mp.mpf(0), Z, sdeg, single, 'sin r = r + r^3 S(z), z = r^2, S')
    gc = safe(lambda z: (mp.cos(mp.sqrt(z)) - 1 + z / 2) / z ** 2, mp.mpf(1) / 24)
    wc = lambda z: z ** 2 / mp.cos(mp.sqrt(z))
    poly(pc, gc, wc, mp.mpf(0), Z, cdeg, single, 'cos r = 1 - z/2 + z^2 C(z), C')

# ---- atan kernel on |v| <= 1/16 (+ margin), asin kernel on [0, 1/2]
V = mp.mpf(1) / 16 * mp.mpf('1.01')
for single, deg, pre in ((True, 2, 'ATANF_C'), (False, 5, 'ATAN_C')):
    g = safe(lambda z: (mp.atan(mp.sqrt(z)) - mp.sqrt(z)) / mp.sqrt(z) ** 3, -mp.mpf(1) / 3)
    w = lambda z: mp.sqrt(z) ** 3 / mp.atan(mp.sqrt(z)) if z != 0 else mp.mpf(0)
    poly(pre, g, w, mp.mpf(0), V ** 2, deg, single, 'atan v = v + v^3 A(z), A')
for single, tname in ((True, 'atanf_tab'), (False, 'atan_tab')):
    ty = 'float' if single else 'double'
    emit('/* %s[k] = atan(k/8) as {hi, lo} */' % tname)
    emit('static const %s %s[9][2] = {' % (ty, tname))
    for k in range(9):
        v = mp.atan(mp.mpf(k) / 8)
        h = f32_round(v) if single else f64_round(v)
        l = f32_round(v - mp.mpf(h)) if single else f64_round(v - mp.mpf(h))
        emit('    {%s, %s},' % (hexf(h, single), hexf(l, single)))
    emit('};')

for single, deg, pre in ((True, 5, 'ASINF_C'), (False, 16, 'ASIN_C')):
    g = safe(lambda z: (mp.asin(mp.sqrt(z)) - mp.sqrt(z)) / mp.sqrt(z) ** 3, mp.mpf(1) / 6)
    w = lambda z: mp.sqrt(z) ** 3 / mp.asin(mp.sqrt(z)) if z != 0 else mp.mpf(0)
    poly(pre, g, w, mp.mpf(0), mp.mpf(1) / 4, deg, single, 'asin x = x + x^3 P(z), z = x^2, P')

# ---- constants: Cody-Waite splits and hi/lo pairs


def split_bits(v, bits, single):
    """v rounded to 'bits' significant bits (so k*hi is exact for small k)."""
    e = mp.floor(mp.log(abs(v), 2)) + 1
    s = mp.mpf(2) ** (bits - e)
    return mp.nint(v * s) / s


def const(name, v, single):
    emit('#define %s %s' % (name, hexf(f32_round(v) if single else f64_round(v), single)))


emit('/* Cody-Waite splits: *_1 has few enough bits that k * *_1 is exact. */')
h = split_bits(LN2 / 32, 11, True)
const('LN2_32F_1', h, True)
const('LN2_32F_2', LN2 / 32 - h, True)
const('INV_LN2_32F', 32 / LN2, True)
h = split_bits(LN2 / 128, 35, False)
const('LN2_128_1', h, False)
const('LN2_128_2', LN2 / 128 - h, False)
const('INV_LN2_128', 128 / LN2, False)
h = mp.nint(LN2 * 2 ** 16) / 2 ** 16
const('LN2F_HI', h, True)
const('LN2F_LO', LN2 - h, True)
h = mp.nint(LN2 * 2 ** 42) / 2 ** 42
const('LN2_HI', h, False)
const('LN2_LO', LN2 - h, False)
for single, sfx in ((True, 'F'), (False, '')):
    for name, v in (('PIO2', mp.pi / 2), ('PI', mp.pi), ('PIO4', mp.pi / 4)):
        hv = mp.mpf(f32_round(v)) if single else mp.mpf(f64_round(v))
        const('%s%s_HI' % (name, sfx), hv, single)
        const('%s%s_LO' % (name, sfx), v - hv, single)

# ---- 2/pi bits for the Payne-Hanek reduction: word k holds bits
# 32(k-2)+1 .. 32(k-1) of the binary expansion of 2/pi (words 0, 1 are the
# zero bits before the point, so any start position >= -63 is in range).
mp.mp.prec = 1500
tp = 2 / mp.pi
words = [0, 0]
frac = tp
for k in range(40):
    frac *= 2 ** 32
    wd = int(mp.floor(frac))
    frac -= wd
    words.append(wd)
emit('/* Bits of 2/pi, 32 per word, most significant first; words 0 and 1 are')
emit(' * the zero bits at positions -63..0 (bit j has weight 2^-j). */')
emit('static const uint32_t two_over_pi[%d] = {' % len(words))
for i in range(0, len(words), 6):
    emit('    ' + ', '.join('0x%08xu' % wd for wd in words[i:i + 6]) + ',')
emit('};')
emit('')
emit('#endif')
print('\n'.join(out))
