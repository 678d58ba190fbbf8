/*
 * gaunt.c - the real Gaunt tensor C_ijk = integral over the sphere of
 * y_i y_j y_k, stored sparse, and the SH product and triple product built
 * on it (Kakuta et al. eq. (11): the sky scattering integral is the triple
 * product of the sky, E and phase coefficients).
 *
 * Basis: the real orthonormal SH of docs/sh.md (Sloan 2008): for band l,
 *   y_lm = N_lm Phi_m(phi) P_l^|m|(cos theta),
 *   Phi_m = cos(m phi) (m > 0), 1 (m = 0), sin(|m| phi) (m < 0),
 *   N_lm = sqrt(2) K_l|m| (m != 0), K_l0 (m = 0),
 *   K_lm = sqrt((2l+1)/(4 pi) (l-|m|)!/(l+|m|)!),
 * with the Condon-Shortley phase (-1)^m inside P_l^m.
 *
 * Method. The integral splits into a phi and a theta part:
 *   C = N1 N2 N3 * F * I,  F = int_0^2pi Phi1 Phi2 Phi3 dphi,
 *   I = int_-1^1 P_l1^a P_l2^b P_l3^c dx,  (a, b, c) = (|m1|, |m2|, |m3|).
 * F is found exactly by writing each cos/sin as two exponentials: it is
 * n pi/4 for a small integer n, and nonzero only if one of a, b, c is the
 * sum of the other two and the number of sines is even. I is the classical
 * Gaunt integral of three associated Legendre functions; with the complex
 * SH Y_l^m = K_lm P_l^m e^{i m phi} (same P, so the same phase) and
 *   int Y1 Y2 Y3 = sqrt((2l1+1)(2l2+1)(2l3+1)/(4 pi)) W0 Wm
 * (Gaunt 1929; e.g. Edmonds, "Angular Momentum in Quantum Mechanics",
 * eq. 4.6.3), where W0 = (l1 l2 l3; 0 0 0) and Wm = (l1 l2 l3; +-a +-b +-c)
 * with the sign - on the |m| that is the sum of the other two, one gets
 * I = (-1)^max(a,b,c) int Y1 Y2 Y3 / (2 pi K1 K2 K3), the K cancel, and
 *   C = sqrt(2)^(number of m != 0) (n / 8) (-1)^max(a,b,c)
 *       sqrt((2l1+1)(2l2+1)(2l3+1)/(4 pi)) W0 Wm.
 * (The same reduction of real Gaunt coefficients to one product of 3j
 * symbols is in Homeier & Steinborn 1996, "Some properties of the coupling
 * coefficients of real spherical harmonics", J. Mol. Struct. 368.)
 *
 * The 3j symbols come from the Racah formula (Racah 1942) rewritten with
 * binomial coefficients (as in Johansson & Forssen 2016, SIAM J. Sci.
 * Comput. 38(1)):
 *   (j1 j2 j3; m1 m2 m3) = (-1)^(j1-j2-m3) T sqrt(R),
 *   T = sum_k (-1)^k C(A,k) C(B, j1-m1-k) C(Cc, j2+m2-k),
 *   R = prod (j+-m)! / (A! B! Cc! (J+1)!),
 * A = j1+j2-j3, B = j1-j2+j3, Cc = -j1+j2+j3, J = j1+j2+j3. T is an
 * integer with |T| <= 2^A 2^B 2^Cc = 2^J (every term is a distinct part of
 * the expansion of 2^A 2^B 2^Cc), so it is exact in int64 for J <= 50.
 * R, and with it everything under the square root of C above (times 4 pi),
 * is kept as exact prime exponents (Legendre's formula for the factorials;
 * all primes <= 47).
 *
 * Exactness: C^2 4 pi is an exactly known rational T0^2 Tm^2 R'; only the
 * final conversion rounds: C = sign * (|T0 Tm| E_num / E_den) *
 * sqrt(S / (4 pi)), with R' = (E_num / E_den)^2 S, S square-free. Integer
 * products are formed exactly while they stay below 2^53 and flushed into
 * a double otherwise, so a coefficient carries a handful of roundings
 * (relative error a few 1e-16). Zeros are exact: an entry is dropped only
 * when the selection rules forbid it or T0 Tm is the integer 0 (the rare
 * "accidental" zeros of Wm are thus caught exactly, never by a threshold).
 *
 * Selection rules (all proved by the formula above; tests/sh/test_gaunt.c
 * checks them against brute force): C_ijk != 0 requires
 *   1. l1 + l2 + l3 even (else W0 = 0),
 *   2. |l1 - l2| <= l3 <= l1 + l2 (the triangle rule of both 3j symbols),
 *   3. one of |m1|, |m2|, |m3| is the sum of the other two (else F = 0),
 *   4. an even number of negative m (sines), i.e. sign(m3) is - exactly
 *      when one of m1, m2 is negative, and m3 != 0 then (else F = 0);
 * and then, for two sines and one cosine, F (and the sign of C) is
 * negative exactly when the cosine's |m| is the sum of the sines' |m|.
 *
 * Storage: every nonzero entry in all index orders, sorted
 * lexicographically by (i, j, k); the order is a property of the build
 * loop, not of a sort. Indices fit uint16 (and uint8 for the float form:
 * GR_SH_MAX_BANDS^2 = 256).
 *
 * Determinism: integer arithmetic, then a fixed sequence of +, -, *, / and
 * gr_sqrt (the IEEE square root); products and sums over the table run in
 * table order. The same bits on every platform. No state; thread-safe.
 * Stack: gr_sh_gaunt_count/_build/_coeff use about 23 KB of work tables.
 */
#include "grotto/sh.h"

#define N_PRIMES 15
#define MAX_JSUM 50 /* 3j symbols for j1 + j2 + j3 <= 50: primes <= 47 cover 51! */
#define EXACT_LIMIT 9007199254740992ULL /* 2^53 */

static const int primes[N_PRIMES] = { 2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47 };

/* Work tables: binomials (Pascal's triangle, exact in uint64 up to n = 50)
 * and the prime exponents of n!. Built on the caller's stack per call, so
 * the library has no global mutable state. */
typedef struct tables {
    uint64_t binom[MAX_JSUM + 1][MAX_JSUM + 1]; /* binom[n][r], r <= n */
    int fact[MAX_JSUM + 2][N_PRIMES];           /* exponent of primes[p] in n! */
} tables;

static void tables_init(tables *t)
{
    int n, r, p;
    for (n = 0; n <= MAX_JSUM; n++) {
        for (r = 0; r <= MAX_JSUM; r++) {
            t->binom[n][r] = 0;
        }
        t->binom[n][0] = 1;
        for (r = 1; r <= n; r++) {
            t->binom[n][r] = t->binom[n - 1][r - 1] + ((r < n) ? t->binom[n - 1][r] : 0);
        }
    }
    for (n = 0; n <= MAX_JSUM + 1; n++) {
        for (p = 0; p < N_PRIMES; p++) {
            /* Legendre's formula: the exponent of p in n! is sum_i floor(n / p^i). */
            int q = n, e = 0;
            while (q > 0) {
                q /= primes[p];
                e += q;
            }
            t->fact[n][p] = e;
        }
    }
}

static uint64_t binom(const tables *t, int n, int r)
{
    return (r < 0 || r > n) ? 0 : t->binom[n][r];
}

static void add_fact(const tables *t, int e[N_PRIMES], int n, int sign)
{
    int p;
    for (p = 0; p < N_PRIMES; p++) {
        e[p] += sign * t->fact[n][p];
    }
}

/* Adds sign * the exponents of v (1 <= v, all prime factors <= 47: every
 * caller passes 2l+1 <= 33 or a power of two). */
static void add_int(int e[N_PRIMES], int v, int sign)
{
    int p;
    for (p = 0; p < N_PRIMES && v > 1; p++) {
        while (v % primes[p] == 0) {
            v /= primes[p];
            e[p] += sign;
        }
    }
}

/* The 3j symbol as (-1)^phase * T * sqrt(R): returns T (0 when the symbol
 * vanishes or the arguments are outside the rules), adds the exponents of
 * R to e and sets *phase_odd to the parity of j1 - j2 - m3. */
static int64_t w3j_parts(const tables *t, int j1, int j2, int j3, int m1, int m2, int m3,
                         int e[N_PRIMES], int *phase_odd)
{
    int A = j1 + j2 - j3, B = j1 - j2 + j3, Cc = -j1 + j2 + j3, J = j1 + j2 + j3;
    int k;
    int64_t sum = 0;

    *phase_odd = 0;
    if (j1 < 0 || j2 < 0 || j3 < 0 || A < 0 || B < 0 || Cc < 0 || J > MAX_JSUM) {
        return 0;
    }
    if (m1 + m2 + m3 != 0 || m1 > j1 || -m1 > j1 || m2 > j2 || -m2 > j2 || m3 > j3 || -m3 > j3) {
        return 0;
    }
    for (k = 0; k <= A; k++) {
        /* Each product is <= 2^J <= 2^50 and so is the partial sum. */
        int64_t term = (int64_t)(binom(t, A, k) * binom(t, B, j1 - m1 - k) * binom(t, Cc, j2 + m2 - k));
        sum += ((k & 1) != 0) ? -term : term;
    }
    if (sum == 0) {
        return 0;
    }
    add_fact(t, e, j1 + m1, 1);
    add_fact(t, e, j1 - m1, 1);
    add_fact(t, e, j2 + m2, 1);
    add_fact(t, e, j2 - m2, 1);
    add_fact(t, e, j3 + m3, 1);
    add_fact(t, e, j3 - m3, 1);
    add_fact(t, e, A, -1);
    add_fact(t, e, B, -1);
    add_fact(t, e, Cc, -1);
    add_fact(t, e, J + 1, -1);
    *phase_odd = ((j1 - j2 - m3) & 1) != 0;
    return sum;
}

/* A product of integers in double: exact while the running integer stays
 * below 2^53, then flushed (one rounding) into the double. */
typedef struct prod {
    double d;       /* the flushed part */
    uint64_t pend;  /* the exact pending part, < 2^53 */
} prod;

static void prod_mul(prod *p, uint64_t v)
{
    /* v < 2^53 always; pend * v < 2^53 is tested without overflow. */
    if (v != 0 && p->pend > (EXACT_LIMIT - 1) / v) {
        p->d *= (double)p->pend;
        p->pend = 1;
    }
    p->pend *= v;
}

static double prod_value(const prod *p) { return p->d * (double)p->pend; }

/* t1 t2 sqrt(prod p^e) as num / den, returned, and the square-free rest
 * *sqf under the root: t1 t2 sqrt(prod p^e) = (num / den) sqrt(sqf). */
static double sqrt_exponents(const int e[N_PRIMES], uint64_t t1, uint64_t t2, double *sqf)
{
    prod num = { 1.0, 1 }, den = { 1.0, 1 }, s = { 1.0, 1 };
    int p, k;
    prod_mul(&num, t1);
    prod_mul(&num, t2);
    for (p = 0; p < N_PRIMES; p++) {
        int q = e[p] / 2, r = e[p] % 2;
        if (r < 0) { /* floor division: e = 2q + r, r in {0, 1} */
            q -= 1;
            r += 2;
        }
        for (k = 0; k < q; k++) {
            prod_mul(&num, (uint64_t)primes[p]);
        }
        for (k = 0; k < -q; k++) {
            prod_mul(&den, (uint64_t)primes[p]);
        }
        if (r != 0) {
            prod_mul(&s, (uint64_t)primes[p]);
        }
    }
    *sqf = prod_value(&s);
    return prod_value(&num) / prod_value(&den);
}

/* The phi integral of Phi_m1 Phi_m2 Phi_m3 over [0, 2 pi], in units of
 * pi / 4. cos(a x) = (e^{iax} + e^{-iax}) / 2, sin(a x) = (e^{iax} -
 * e^{-iax}) / (2i), 1 = 2/2; a term integrates to 2 pi iff its frequency is
 * 0. So the integral is (2 pi / 8) S (1/i)^(sines), S the signed count. */
static int phi_integral(int m1, int m2, int m3)
{
    int ms[3], sines = 0, s = 0, q, c;
    ms[0] = m1;
    ms[1] = m2;
    ms[2] = m3;
    for (q = 0; q < 3; q++) {
        sines += ms[q] < 0;
    }
    if ((sines & 1) != 0) {
        return 0; /* imaginary part of a real integral: 0 */
    }
    for (c = 0; c < 8; c++) { /* bit q of c: the -|m| exponential of factor q */
        int freq = 0, w = 1;
        for (q = 0; q < 3; q++) {
            int a = (ms[q] < 0) ? -ms[q] : ms[q];
            int neg = (c >> q) & 1;
            if (a == 0) {
                if (neg) {
                    w = 0; /* the constant has one term, counted as 2/2 */
                } else {
                    w *= 2;
                }
            } else {
                freq += neg ? -a : a;
                if (neg && ms[q] < 0) {
                    w = -w;
                }
            }
        }
        if (freq == 0) {
            s += w;
        }
    }
    return (sines == 2) ? -s : s;
}

static int iabs(int v) { return (v < 0) ? -v : v; }

/* C for (l1 m1, l2 m2, l3 m3), with *nonzero = 1 exactly when it is not 0.
 * want_value 0 skips the floating-point part (for counting). */
static double real_gaunt(const tables *t, int l1, int m1, int l2, int m2, int l3, int m3,
                         int want_value, int *nonzero)
{
    int a = iabs(m1), b = iabs(m2), c = iabs(m3);
    int s1 = 1, s2 = 1, s3 = 1, n, p, odd0 = 0, oddm = 0, nz = 0, top;
    int e[N_PRIMES];
    int64_t t0, tm;
    double mag, sqf, s;

    *nonzero = 0;
    if (((l1 + l2 + l3) & 1) != 0 || l3 < iabs(l1 - l2) || l3 > l1 + l2) {
        return 0.0;
    }
    if (a > l1 || b > l2 || c > l3) {
        return 0.0;
    }
    n = phi_integral(m1, m2, m3);
    if (n == 0) {
        return 0.0;
    }
    /* The |m| that is the sum of the other two gets the minus sign. */
    if (c == a + b) {
        s3 = -1;
        top = c;
    } else if (b == a + c) {
        s2 = -1;
        top = b;
    } else {
        s1 = -1; /* a == b + c: phi_integral is 0 otherwise */
        top = a;
    }
    for (p = 0; p < N_PRIMES; p++) {
        e[p] = 0;
    }
    t0 = w3j_parts(t, l1, l2, l3, 0, 0, 0, e, &odd0);
    tm = w3j_parts(t, l1, l2, l3, s1 * a, s2 * b, s3 * c, e, &oddm);
    if (t0 == 0 || tm == 0) {
        return 0.0;
    }
    *nonzero = 1;
    if (!want_value) {
        return 0.0;
    }
    /* C^2 4 pi = 2^nz (n/8)^2 (2l1+1)(2l2+1)(2l3+1) T0^2 R0 Tm^2 Rm. */
    nz = (m1 != 0) + (m2 != 0) + (m3 != 0);
    e[0] += nz - 6;
    add_int(e, iabs(n), 1);
    add_int(e, iabs(n), 1);
    add_int(e, (2 * l1) + 1, 1);
    add_int(e, (2 * l2) + 1, 1);
    add_int(e, (2 * l3) + 1, 1);
    /* |T0|, |Tm| < 2^50 each: factors of the numerator product. */
    mag = sqrt_exponents(e, (uint64_t)((t0 < 0) ? -t0 : t0), (uint64_t)((tm < 0) ? -tm : tm), &sqf);
    s = gr_sqrt(sqf / (4.0 * GR_PI));
    mag *= s;
    {
        int neg = (n < 0) ^ (top & 1) ^ odd0 ^ oddm ^ (t0 < 0) ^ (tm < 0);
        return neg ? -mag : mag;
    }
}

static void split_index(int idx, int *l, int *m)
{
    int ll = 0;
    while ((ll + 1) * (ll + 1) <= idx) {
        ll++;
    }
    *l = ll;
    *m = idx - (ll * (ll + 1));
}

/* Visits every nonzero C_ijk for `bands` in lexicographic (i, j, k) order.
 * For each (i, j) the candidates k follow from the rules in the header:
 * l3 in |l1-l2| .. l1+l2 step 2, |m3| in {|m1|+|m2|, ||m1|-|m2||}, the sign
 * of m3 fixed by the number of sines. With out NULL, only counts. Returns
 * the number of entries, or stops (returning cap + 1) when out is full. */
static size_t walk(const tables *t, int bands, gr_sh_gaunt_entry *out, size_t cap)
{
    int nidx = bands * bands, i, j;
    size_t count = 0;

    for (i = 0; i < nidx; i++) {
        int l1, m1;
        split_index(i, &l1, &m1);
        for (j = 0; j < nidx; j++) {
            int l2, m2, l3, neg, lo, hi;
            split_index(j, &l2, &m2);
            neg = (m1 < 0) != (m2 < 0);
            lo = iabs(l1 - l2);
            hi = l1 + l2;
            if (hi > bands - 1) {
                hi = bands - 1;
            }
            for (l3 = lo; l3 <= hi; l3 += 2) {
                /* Two candidate |m3|, visited so that k ascends. */
                int cand[2], q, a = iabs(m1), b = iabs(m2);
                int d = iabs(a - b), sum = a + b;
                if (neg) {
                    cand[0] = -sum;
                    cand[1] = -d;
                } else {
                    cand[0] = d;
                    cand[1] = sum;
                }
                for (q = 0; q < 2; q++) {
                    int m3 = cand[q], nzf = 0;
                    double v;
                    if ((q == 1 && cand[1] == cand[0]) || iabs(m3) > l3 || (neg && m3 == 0)) {
                        continue;
                    }
                    v = real_gaunt(t, l1, m1, l2, m2, l3, m3, out != NULL, &nzf);
                    if (!nzf) {
                        continue;
                    }
                    if (out != NULL) {
                        if (count >= cap) {
                            return cap + 1;
                        }
                        out[count].i = (uint16_t)i;
                        out[count].j = (uint16_t)j;
                        out[count].k = (uint16_t)gr_sh_index(l3, m3);
                        out[count].pad = 0;
                        out[count].c = v;
                    }
                    count++;
                }
            }
        }
    }
    return count;
}

size_t gr_sh_gaunt_count(int bands)
{
    tables t;
    if (bands < 1 || bands > GR_SH_MAX_BANDS) {
        return 0;
    }
    tables_init(&t);
    return walk(&t, bands, NULL, 0);
}

gr_status gr_sh_gaunt_build(int bands, gr_sh_gaunt_entry *out, size_t cap, size_t *n, gr_error *err)
{
    tables t;
    size_t got;

    if (n != NULL) {
        *n = 0;
    }
    if (bands < 1 || bands > GR_SH_MAX_BANDS) {
        return gr_error_set(err, GR_ERANGE, "sh gaunt: bands %d outside 1..%d", bands, GR_SH_MAX_BANDS);
    }
    if (n == NULL || out == NULL) {
        return gr_error_set(err, GR_EINVAL, "sh gaunt: no output buffer or count given");
    }
    tables_init(&t);
    got = walk(&t, bands, out, cap);
    if (got > cap) {
        return gr_error_set(err, GR_EINVAL,
                            "sh gaunt: buffer of %zu entries too small for %d bands (see gr_sh_gaunt_count)",
                            cap, bands);
    }
    *n = got;
    gr_error_clear(err);
    return GR_OK;
}

double gr_sh_gaunt_coeff(int i, int j, int k)
{
    tables t;
    int l1, m1, l2, m2, l3, m3, nzf = 0, nidx = GR_SH_MAX_BANDS * GR_SH_MAX_BANDS;
    if (i < 0 || j < 0 || k < 0 || i >= nidx || j >= nidx || k >= nidx) {
        return 0.0;
    }
    tables_init(&t);
    split_index(i, &l1, &m1);
    split_index(j, &l2, &m2);
    split_index(k, &l3, &m3);
    return real_gaunt(&t, l1, m1, l2, m2, l3, m3, 1, &nzf);
}

double gr_sh_wigner_3j(int j1, int j2, int j3, int m1, int m2, int m3)
{
    tables t;
    int e[N_PRIMES], p, odd = 0;
    int64_t tv;
    double mag, sqf;
    for (p = 0; p < N_PRIMES; p++) {
        e[p] = 0;
    }
    tables_init(&t);
    tv = w3j_parts(&t, j1, j2, j3, m1, m2, m3, e, &odd);
    if (tv == 0) {
        return 0.0;
    }
    mag = sqrt_exponents(e, (uint64_t)((tv < 0) ? -tv : tv), 1, &sqf);
    mag *= gr_sqrt(sqf);
    return (odd ^ (tv < 0)) ? -mag : mag;
}

void gr_sh_gaunt_compact(const gr_sh_gaunt_entry *t, size_t n, gr_sh_gaunt_entryf *out)
{
    size_t q;
    if (t == NULL || out == NULL) {
        return;
    }
    for (q = 0; q < n; q++) {
        /* Indices < 256 by construction (bands <= 16); the double to float
         * conversion is IEEE round-to-nearest. */
        out[q].i = (uint8_t)t[q].i;
        out[q].j = (uint8_t)t[q].j;
        out[q].k = (uint8_t)t[q].k;
        out[q].pad = 0;
        out[q].c = (gr_real)t[q].c;
    }
}

#define NMAX (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

void gr_sh_product(const gr_sh_gaunt_entry *t, size_t n, int bands, const double *a, const double *b,
                   double *out)
{
    double acc[NMAX];
    unsigned nidx = (unsigned)(bands * bands), q;
    size_t e;
    if (t == NULL || a == NULL || b == NULL || out == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return;
    }
    for (q = 0; q < nidx; q++) {
        acc[q] = 0.0;
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            acc[t[e].k] += (t[e].c * a[t[e].i]) * b[t[e].j];
        }
    }
    for (q = 0; q < nidx; q++) {
        out[q] = acc[q];
    }
}

void gr_sh_productf(const gr_sh_gaunt_entryf *t, size_t n, int bands, const gr_real *a, const gr_real *b,
                    gr_real *out)
{
    gr_real acc[NMAX];
    unsigned nidx = (unsigned)(bands * bands), q;
    size_t e;
    if (t == NULL || a == NULL || b == NULL || out == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return;
    }
    for (q = 0; q < nidx; q++) {
        acc[q] = GR_R(0.0);
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            acc[t[e].k] += (t[e].c * a[t[e].i]) * b[t[e].j];
        }
    }
    for (q = 0; q < nidx; q++) {
        out[q] = acc[q];
    }
}

double gr_sh_triple(const gr_sh_gaunt_entry *t, size_t n, int bands, const double *f, const double *g,
                    const double *h)
{
    unsigned nidx = (unsigned)(bands * bands);
    double s = 0.0;
    size_t e;
    if (t == NULL || f == NULL || g == NULL || h == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return 0.0;
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            s += ((t[e].c * f[t[e].i]) * g[t[e].j]) * h[t[e].k];
        }
    }
    return s;
}

gr_real gr_sh_triplef(const gr_sh_gaunt_entryf *t, size_t n, int bands, const gr_real *f, const gr_real *g,
                      const gr_real *h)
{
    unsigned nidx = (unsigned)(bands * bands);
    gr_real s = GR_R(0.0);
    size_t e;
    if (t == NULL || f == NULL || g == NULL || h == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return GR_R(0.0);
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            s += ((t[e].c * f[t[e].i]) * g[t[e].j]) * h[t[e].k];
        }
    }
    return s;
}

void gr_sh_product_matrix(const gr_sh_gaunt_entry *t, size_t n, int bands, const double *c, double *m)
{
    unsigned nidx = (unsigned)(bands * bands), q;
    size_t e;
    if (t == NULL || c == NULL || m == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return;
    }
    for (q = 0; q < nidx * nidx; q++) {
        m[q] = 0.0;
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            m[(t[e].i * nidx) + t[e].j] += t[e].c * c[t[e].k];
        }
    }
}

void gr_sh_product_matrixf(const gr_sh_gaunt_entryf *t, size_t n, int bands, const gr_real *c, gr_real *m)
{
    unsigned nidx = (unsigned)(bands * bands), q;
    size_t e;
    if (t == NULL || c == NULL || m == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return;
    }
    for (q = 0; q < nidx * nidx; q++) {
        m[q] = GR_R(0.0);
    }
    for (e = 0; e < n; e++) {
        if (t[e].i < nidx && t[e].j < nidx && t[e].k < nidx) {
            m[(t[e].i * nidx) + t[e].j] += t[e].c * c[t[e].k];
        }
    }
}

gr_real gr_sh_bilinearf(const gr_real *m, int bands, const gr_real *a, const gr_real *b)
{
    int nidx = bands * bands, i, j;
    gr_real s = GR_R(0.0);
    if (m == NULL || a == NULL || b == NULL || bands < 1 || bands > GR_SH_MAX_BANDS) {
        return GR_R(0.0);
    }
    for (i = 0; i < nidx; i++) {
        gr_real row = GR_R(0.0);
        for (j = 0; j < nidx; j++) {
            row += m[(i * nidx) + j] * b[j];
        }
        s += a[i] * row;
    }
    return s;
}
