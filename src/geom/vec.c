/*
 * vec.c - small vector helpers and the names of the lecture layer's enums.
 */
#include "polyhit/geom.h"

#include <math.h>

ph_vec3 ph_vec3_make(float x, float y, float z)
{
    ph_vec3 r = { x, y, z };
    return r;
}

ph_vec3 ph_vec3_add(ph_vec3 a, ph_vec3 b)
{
    return ph_vec3_make(a.x + b.x, a.y + b.y, a.z + b.z);
}

ph_vec3 ph_vec3_sub(ph_vec3 a, ph_vec3 b)
{
    return ph_vec3_make(a.x - b.x, a.y - b.y, a.z - b.z);
}

ph_vec3 ph_vec3_scale(ph_vec3 a, float s)
{
    return ph_vec3_make(a.x * s, a.y * s, a.z * s);
}

float ph_vec3_dot(ph_vec3 a, ph_vec3 b)
{
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

ph_vec3 ph_vec3_cross(ph_vec3 a, ph_vec3 b)
{
    return ph_vec3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

float ph_vec3_length(ph_vec3 a)
{
    /* In double so that tiny and huge vectors neither underflow nor overflow. */
    return (float)sqrt((double)a.x * a.x + (double)a.y * a.y + (double)a.z * a.z);
}

ph_vec3 ph_vec3_normalize(ph_vec3 a)
{
    const double len = sqrt((double)a.x * a.x + (double)a.y * a.y + (double)a.z * a.z);
    if (!(len > 0.0) || !isfinite(len))
        return a;
    return ph_vec3_make((float)(a.x / len), (float)(a.y / len), (float)(a.z / len));
}

bool ph_vec3_is_finite(ph_vec3 a)
{
    return isfinite(a.x) && isfinite(a.y) && isfinite(a.z);
}

const char *ph_method_name(ph_method method)
{
    switch (method) {
    case PH_METHOD_HALF_SPACE: return "half-space";
    case PH_METHOD_CROSSING: return "crossing";
    case PH_METHOD_WINDING: return "winding";
    case PH_METHOD_BARYCENTRIC: return "barycentric";
    case PH_METHOD_MOLLER_TRUMBORE: return "moller-trumbore";
    case PH_METHOD_WATERTIGHT: return "watertight";
    case PH_METHOD_COUNT: break;
    }
    return "unknown method";
}

const char *ph_fill_rule_name(ph_fill_rule rule)
{
    return rule == PH_RULE_NONZERO ? "nonzero" : "even-odd";
}
