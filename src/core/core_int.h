/*
 * core_int.h - helpers shared inside src/core (not part of the public API).
 */
#ifndef GROTTO_CORE_INT_H
#define GROTTO_CORE_INT_H

#include "grotto/core.h"

/* The portable correctly rounded square roots (integer digit-by-digit on
 * the significand). gr_sqrtf/gr_sqrt use them when GR_HW_SQRT is 0; they
 * are always compiled so tests can check them against the IEEE operation. */
float gr__sqrtf_soft(float x);
double gr__sqrt_soft(double x);

#endif /* GROTTO_CORE_INT_H */
