/* Evaluation of a bicubic Bézier patch (§8.12): the double Bernstein sum
 * with its partial derivatives and unit normal, and whole grids by the
 * direct methods (Horner on the power form, de Casteljau, the Bernstein
 * sum) that the tessellator offers beside forward differencing. */
#include <math.h>
#include <string.h>

#include "geo/curve.h"
#include "geo/patch.h"
#include "internal/patch.h"

static void bernstein3(double t, double w[4], double dw[4])
{
    double s = 1.0 - t;
    w[0] = s * s * s;
    w[1] = 3 * t * s * s;
    w[2] = 3 * t * t * s;
    w[3] = t * t * t;
    if (dw) {
        dw[0] = -3 * s * s;
        dw[1] = 3 * s * s - 6 * t * s;
        dw[2] = 6 * t * s - 3 * t * t;
        dw[3] = 3 * t * t;
    }
}

/* Position and the two partial derivatives by the double Bernstein sum (§8.12). */
void geo_patch_eval_direct(const double *cp, double u, double v, double p[3], double du[3], double dv[3])
{
    double wu[4], wv[4], dwu[4], dwv[4];
    bernstein3(u, wu, dwu);
    bernstein3(v, wv, dwv);
    for (int d = 0; d < 3; d++) {
        double sp = 0, su = 0, sv = 0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double c = cp[(i * 4 + j) * 3 + d];
                sp += wu[i] * wv[j] * c;
                su += dwu[i] * wv[j] * c;
                sv += wu[i] * dwv[j] * c;
            }
        p[d] = sp;
        if (du)
            du[d] = su;
        if (dv)
            dv[d] = sv;
    }
}

double geo_patch_scale2(const double *cp)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 16; k++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], cp[k * 3 + d]);
            hi[d] = fmax(hi[d], cp[k * 3 + d]);
        }
    double e = 0;
    for (int d = 0; d < 3; d++)
        e += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    return e;
}

/* Unit normal from the partial derivatives; where they are parallel or
 * vanish (a collapsed edge), the normal a short way inside the patch. */
bool geo_patch_unit_normal(const double *cp, double u, double v, const double du[3], const double dv[3],
                         double scale2, double n[3])
{
    double x = du[1] * dv[2] - du[2] * dv[1], y = du[2] * dv[0] - du[0] * dv[2], z = du[0] * dv[1] - du[1] * dv[0];
    double len2 = x * x + y * y + z * z;
    bool degenerate = !(len2 > 1e-20 * scale2 * scale2);
    if (degenerate) {
        double p[3], a[3], b[3];
        double uu = u < 0.5 ? u + 1e-3 : u - 1e-3, vv = v < 0.5 ? v + 1e-3 : v - 1e-3;
        geo_patch_eval_direct(cp, uu, vv, p, a, b);
        x = a[1] * b[2] - a[2] * b[1];
        y = a[2] * b[0] - a[0] * b[2];
        z = a[0] * b[1] - a[1] * b[0];
        len2 = x * x + y * y + z * z;
    }
    double inv = len2 > 0 ? 1.0 / sqrt(len2) : 0.0;
    n[0] = x * inv;
    n[1] = y * inv;
    n[2] = z * inv;
    return degenerate;
}

void geo_patch_evaluate(const geo_patch_set *set, uint32_t patch, double u, double v, double position[3],
                        double normal[3])
{
    const double *cp = set->control + (size_t)patch * 48;
    double du[3], dv[3];
    geo_patch_eval_direct(cp, u, v, position, du, dv);
    if (normal)
        geo_patch_unit_normal(cp, u, v, du, dv, geo_patch_scale2(cp), normal);
}

/* The same grid by a direct method per point (for comparison and checks). */
void geo_patch_grid_direct(const double *cp, uint32_t nu, uint32_t nv, geo_eval_method method, float *pos)
{
    uint32_t cols = nu + 1;
    double power[4][4][3]; /* power[a][b]: coefficient of u^a v^b */
    if (method == GEO_EVAL_HORNER) {
        double tmp[4][12];
        for (int i = 0; i < 4; i++) /* along v for each i */
            geo_bezier_to_power(cp + i * 12, 3, tmp[i]);
        for (int b = 0; b < 4; b++) {
            double col[12], pc[12];
            for (int i = 0; i < 4; i++)
                memcpy(col + i * 3, tmp[i] + b * 3, 3 * sizeof(double));
            geo_bezier_to_power(col, 3, pc);
            for (int a = 0; a < 4; a++)
                memcpy(power[a][b], pc + a * 3, 3 * sizeof(double));
        }
    }
    for (uint32_t k = 0; k <= nv; k++) {
        double v = (double)k / nv, row[12];
        if (method == GEO_EVAL_HORNER)
            for (int a = 0; a < 4; a++)
                for (int d = 0; d < 3; d++)
                    row[a * 3 + d] = ((power[a][3][d] * v + power[a][2][d]) * v + power[a][1][d]) * v + power[a][0][d];
        for (uint32_t i = 0; i <= nu; i++) {
            double u = (double)i / nu, p[3];
            if (method == GEO_EVAL_HORNER) {
                geo_power_eval_horner(row, 3, u, p);
            } else if (method == GEO_EVAL_CASTELJAU) {
                double q[12];
                for (int r = 0; r < 4; r++)
                    geo_bezier_eval_casteljau(cp + r * 12, 3, v, q + r * 3);
                geo_bezier_eval_casteljau(q, 3, u, p);
            } else {
                geo_patch_eval_direct(cp, u, v, p, NULL, NULL);
            }
            float *o = pos + ((size_t)k * cols + i) * 3;
            o[0] = (float)p[0];
            o[1] = (float)p[1];
            o[2] = (float)p[2];
        }
    }
}
