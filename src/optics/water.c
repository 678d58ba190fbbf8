/*
 * water.c - the optical properties of sea water as named presets, and the
 * Henyey-Greenstein phase function with its inverse-CDF sampler.
 *
 * Channels: red, green, blue are represented by 600, 550 and 450 nm, the
 * points of the published 25 nm grid nearest to the peaks of the sRGB
 * colour-matching functions (CIE 1931 2-degree observer through the
 * IEC 61966-2-1 matrix: 605, 540 and 445 nm). docs/optics.md gives the
 * reasoning and the whole table.
 *
 * Sources of the numbers (re-entered by hand; every value in 1/m):
 *  - "pure": absorption of pure water, Pope & Fry 1997 (Appl. Opt. 36,
 *    8710-8723, table 3); scattering of pure sea water after Morel 1974
 *    ("Optical properties of pure water and pure sea water", in Optical
 *    Aspects of Oceanography), as tabulated by Smith & Baker 1981 (Appl.
 *    Opt. 20, 177-184, table 1, column b_sw).
 *  - "clear-ocean": the clearest natural waters of Smith & Baker 1981
 *    (table 1: a_w, their upper bound on the absorption of pure water from
 *    the clearest measured ocean and lake waters; b_sw as above).
 *  - "jerlov-*": Solonenko & Mobley 2015, "Inherent optical properties of
 *    Jerlov water types", Appl. Opt. 54(17), 5392-5401, tables 4-8 (the a
 *    and b columns at 450, 550, 600 nm). The paper's rows for type 5C at
 *    600-700 nm are misprinted (copies of other rows), so 5C red is derived:
 *    b from the paper's own eq. (8) with its table 3 parameters for 5C
 *    (B_s = 1.50, B_l = 0.022), giving 1.147; a as a(I, 600) plus the
 *    non-water excess of 5C over type I at 575 nm scaled by the mean 575 to
 *    600 nm ratio of that excess in the bracketing types 3C and 7C, giving
 *    0.258 (docs/optics.md shows the arithmetic).
 *  - The molecular part b_w of the Jerlov scattering is the pure-water term
 *    of Solonenko & Mobley's eq. (8), 5.83e-3 (400 / lambda)^4.322; the rest
 *    is particle scattering, given the mean cosine G_PARTICLE = 0.924 of
 *    Petzold's average-particle phase function (Mobley 1994, "Light and
 *    Water", sec. 3.8). g is composed as in optics.h.
 *
 * HG: p(t) = (1 - g^2) / (4 pi d^1.5), d = 1 + g^2 - 2 g t, with d written
 * as (1 - g)^2 + 2 g (1 - t) for g >= 0 and (1 + g)^2 - 2 g (1 + t) for
 * g < 0: sums of non-negative terms, so no cancellation near the peak. The
 * sampler inverts the CDF F(t) = (1 - g^2) / (2 g) ((1 + g^2 - 2 g t)^-0.5
 * - 1 / (1 + g)); with q = 1 - g + 2 g u,
 *   1 - t = 2 (1 - g)^2 (1 - u) (1 + g u) / q^2,
 *   1 + t = 2 (1 + g)^2 u (1 - g + g u) / q^2
 * (from the usual t = (1 + g^2 - ((1 - g^2) / q)^2) / (2 g), factored), so
 * there is no division by g, every factor is a sum of non-negative terms
 * for the sign of g at hand, and g = 0 gives 2u - 1.
 *
 * Determinism: +, -, *, / and gr_sqrtf only; no state; thread-safe.
 */
#include "grotto/optics.h"

#define N_CH 3
#define G_PARTICLE GR_R(0.924)
#define INV_4PI GR_R(0.0795774715459476678844418816863)

typedef struct water_preset {
    const char *name;
    float a[N_CH];  /* absorption, R G B (600, 550, 450 nm) */
    float b[N_CH];  /* scattering, R G B */
    float bw[N_CH]; /* its molecular part (mean cosine 0), R G B */
} water_preset;

/* b_w of Solonenko & Mobley 2015 eq. (8), 5.83e-3 (400/lambda)^4.322, at
 * 600, 550, 450 nm. */
#define BW_SM { 0.001011f, 0.001472f, 0.003504f }
/* b_sw, Morel 1974 via Smith & Baker 1981 table 1, at 600, 550, 450 nm. */
#define BSW_MOREL { 0.0014f, 0.0019f, 0.0045f }

static const water_preset presets[] = {
    /* Pope & Fry 1997; Morel 1974. All scattering molecular. */
    { "pure", { 0.2224f, 0.0565f, 0.00922f }, BSW_MOREL, BSW_MOREL },
    /* Smith & Baker 1981, clearest natural waters. */
    { "clear-ocean", { 0.244f, 0.0638f, 0.0145f }, BSW_MOREL, BSW_MOREL },
    /* Solonenko & Mobley 2015, tables 4-8: a, b at 600, 550, 450 nm. */
    { "jerlov-I", { 0.228f, 0.062f, 0.018f }, { 0.00122f, 0.00170f, 0.00381f }, BW_SM },
    { "jerlov-IA", { 0.228f, 0.0622f, 0.0221f }, { 0.00283f, 0.00354f, 0.00631f }, BW_SM },
    { "jerlov-IB", { 0.2278f, 0.0623f, 0.0235f }, { 0.0488f, 0.0536f, 0.0680f }, BW_SM },
    { "jerlov-II", { 0.228f, 0.0622f, 0.0241f }, { 0.309f, 0.358f, 0.504f }, BW_SM },
    { "jerlov-III", { 0.229f, 0.0646f, 0.0388f }, { 0.845f, 0.980f, 1.38f }, BW_SM },
    { "jerlov-1C", { 0.236f, 0.076f, 0.105f }, { 0.314f, 0.365f, 0.514f }, BW_SM },
    { "jerlov-3C", { 0.239f, 0.082f, 0.154f }, { 0.916f, 1.06f, 1.50f }, BW_SM },
    /* Red (600 nm) derived, see the header: the paper's row is misprinted. */
    { "jerlov-5C", { 0.258f, 0.117f, 0.297f }, { 1.147f, 1.33f, 1.87f }, BW_SM },
    { "jerlov-7C", { 0.301f, 0.195f, 0.542f }, { 2.03f, 2.35f, 3.30f }, BW_SM },
    { "jerlov-9C", { 0.390f, 0.348f, 0.943f }, { 2.69f, 3.12f, 4.39f }, BW_SM },
};

#define N_PRESETS ((int)(sizeof presets / sizeof presets[0]))

/* The list in the error message; test_water.c checks it names every preset. */
static const char valid_names[] =
    "pure, clear-ocean, jerlov-I, jerlov-IA, jerlov-IB, jerlov-II, jerlov-III, "
    "jerlov-1C, jerlov-3C, jerlov-5C, jerlov-7C, jerlov-9C";

int gr_water_preset_count(void) { return N_PRESETS; }

const char *gr_water_preset_name(int i)
{
    if (i < 0 || i >= N_PRESETS) {
        return NULL;
    }
    return presets[i].name;
}

static char lower_ascii(char c) { return (c >= 'A' && c <= 'Z') ? (char)(c - 'A' + 'a') : c; }

static int same_name(const char *a, const char *b)
{
    while (*a != '\0' && *b != '\0') {
        if (lower_ascii(*a) != lower_ascii(*b)) {
            return 0;
        }
        a++;
        b++;
    }
    return *a == '\0' && *b == '\0';
}

gr_status gr_water_preset(const char *name, gr_water_optics *out, gr_error *err)
{
    const water_preset *p = NULL;
    gr_real bsum = GR_R(0.0), bpsum = GR_R(0.0);
    gr_real s[N_CH], a[N_CH];
    int i = 0;

    if (name == NULL || out == NULL) {
        return gr_error_set(err, GR_EINVAL, "water preset: NULL %s", (name == NULL) ? "name" : "output");
    }
    for (i = 0; i < N_PRESETS; i++) {
        if (same_name(name, presets[i].name)) {
            p = &presets[i];
            break;
        }
    }
    if (p == NULL) {
        /* Quote at most 40 characters of the bad name, so the list fits. */
        char shown[48];
        size_t n = 0;
        while (name[n] != '\0' && n < 40) {
            shown[n] = name[n];
            n++;
        }
        if (name[n] != '\0') {
            shown[n++] = '.';
            shown[n++] = '.';
            shown[n++] = '.';
        }
        shown[n] = '\0';
        return gr_error_set(err, GR_EINVAL, "unknown water preset \"%s\" (valid: %s)", shown, valid_names);
    }
    for (i = 0; i < N_CH; i++) {
        gr_real bp = p->b[i] - p->bw[i];
        a[i] = p->a[i];
        s[i] = p->b[i];
        bsum += p->b[i];
        bpsum += (bp > GR_R(0.0)) ? bp : GR_R(0.0);
    }
    out->sigma_a = gr_v3(a[0], a[1], a[2]);
    out->sigma_s = gr_v3(s[0], s[1], s[2]);
    out->g = (bsum > GR_R(0.0)) ? (G_PARTICLE * (bpsum / bsum)) : GR_R(0.0);
    return GR_OK;
}

/* g with NaN as 0, clamped to [-GR_HG_G_MAX, GR_HG_G_MAX]. */
static gr_real hg_g(gr_real g)
{
    if (!(g == g)) {
        return GR_R(0.0);
    }
    return gr_clampr(g, -GR_HG_G_MAX, GR_HG_G_MAX);
}

gr_real gr_phase_hg(gr_real cos_theta, gr_real g)
{
    gr_real t, d, om, op;

    if (!(cos_theta == cos_theta)) {
        return GR_R(0.0);
    }
    g = hg_g(g);
    t = gr_clampr(cos_theta, GR_R(-1.0), GR_R(1.0));
    om = GR_R(1.0) - g;
    op = GR_R(1.0) + g;
    if (g >= GR_R(0.0)) {
        d = (om * om) + ((GR_R(2.0) * g) * (GR_R(1.0) - t));
    } else {
        d = (op * op) + ((GR_R(-2.0) * g) * (GR_R(1.0) + t));
    }
    /* d >= (1 - |g|)^2 >= 1e-6: no division by zero. */
    return ((om * op) * INV_4PI) / (d * gr_sqrtf(d));
}

gr_real gr_phase_hg_sample(gr_real u, gr_real g)
{
    gr_real om, op, w, q, fa, fb, x, y;

    g = hg_g(g);
    if (!(u == u)) {
        u = GR_R(0.5);
    }
    u = gr_clampr(u, GR_R(0.0), GR_R(1.0));
    if (g == GR_R(0.0)) {
        return (GR_R(2.0) * u) - GR_R(1.0);
    }
    om = GR_R(1.0) - g;
    op = GR_R(1.0) + g;
    w = GR_R(1.0) - u;
    /* q = 1 - g + 2 g u, fa = 1 + g u, fb = 1 - g + g u, each written as a
     * sum of non-negative terms for the sign of g. */
    if (g > GR_R(0.0)) {
        q = om + ((GR_R(2.0) * g) * u);
        fa = GR_R(1.0) + (g * u);
        fb = om + (g * u);
    } else {
        q = op + ((GR_R(-2.0) * g) * w);
        fa = op + ((-g) * w);
        fb = GR_R(1.0) + ((-g) * w);
    }
    q = q * q;
    x = (GR_R(2.0) * (om * om)) * ((w * fa) / q); /* 1 - cos theta */
    if (x <= GR_R(1.0)) {
        return gr_clampr(GR_R(1.0) - x, GR_R(-1.0), GR_R(1.0));
    }
    y = (GR_R(2.0) * (op * op)) * ((u * fb) / q); /* 1 + cos theta */
    return gr_clampr(y - GR_R(1.0), GR_R(-1.0), GR_R(1.0));
}
