/* TEMPORARY stub (calls libm through builtins) until grotto's own math lands. */
#include "grotto/core.h"
float gr_sqrtf(float x) { return __builtin_sqrtf(x); }
float gr_expf(float x) { return __builtin_expf(x); }
float gr_logf(float x) { return __builtin_logf(x); }
float gr_powf(float x, float y) { return __builtin_powf(x, y); }
float gr_sinf(float x) { return __builtin_sinf(x); }
float gr_cosf(float x) { return __builtin_cosf(x); }
float gr_tanf(float x) { return __builtin_tanf(x); }
float gr_atan2f(float y, float x) { return __builtin_atan2f(y, x); }
float gr_asinf(float x) { return __builtin_asinf(x); }
float gr_acosf(float x) { return __builtin_acosf(x); }
float gr_atanf(float x) { return __builtin_atanf(x); }
double gr_sqrt(double x) { return __builtin_sqrt(x); }
double gr_exp(double x) { return __builtin_exp(x); }
double gr_log(double x) { return __builtin_log(x); }
double gr_pow(double x, double y) { return __builtin_pow(x, y); }
double gr_sin(double x) { return __builtin_sin(x); }
double gr_cos(double x) { return __builtin_cos(x); }
double gr_tan(double x) { return __builtin_tan(x); }
double gr_atan2(double y, double x) { return __builtin_atan2(y, x); }
double gr_asin(double x) { return __builtin_asin(x); }
double gr_acos(double x) { return __builtin_acos(x); }
double gr_atan(double x) { return __builtin_atan(x); }
float gr_floorf(float x) { return __builtin_floorf(x); }
double gr_floor(double x) { return __builtin_floor(x); }
int gr_isfinitef(float x) { return x - x == 0.0f; }
int gr_isfinite(double x) { return x - x == 0.0; }
int gr_isnanf(float x) { return x != x; }
