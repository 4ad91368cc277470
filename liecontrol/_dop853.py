"""The C source of the native stroke integrator: Dormand–Prince 8(5,3) around a system's generated functions.

The explicit embedded Runge–Kutta method DOP853 of Hairer, Nørsett and Wanner (*Solving Ordinary Differential
Equations I*, 2nd ed., Springer 1993, section II.10: the coefficients, the error estimator that blends the fifth-
and third-order embedded solutions, and the dense output of order 7; the step-size control of section II.4, with
the starting step of the same section), written as C around the functions of :mod:`liecontrol._native_ode` (the
fields with the validity values, the validity, the turning and the parameter subexpressions), which also loads
and calls the compiled library.

The Butcher coefficients are mathematical constants; they are written into the C source from
``scipy.integrate._ivp.dop853_coefficients`` when the library is built (:func:`coefficients`), and tested
against the order conditions and by the measured order of the compiled method.
"""

from __future__ import annotations

import numpy as np

__all__ = ["coefficients", "c_source", "WHOLE_TURN"]

WHOLE_TURN = 0.5
"""Radians of turning (:func:`liecontrol._simulate.turning_function`, estimated for every segment before a batch is
integrated) below which a stroke's first segment starts with one step over the whole segment instead of the
starting step of HNW II.4; the step-size control rejects it when it is too long. HNW's guess assumes every derivative
as large as the first in units of the tolerance: on the paper stroke of ``purcell-wall`` (rtol 1e-10) it starts at
about 0.03 of the segment and takes three steps where one passes the error test (this change alone: 64 right-hand
sides a stroke instead of 92, the same end state to 1e-15; 2026-12-25)."""


def coefficients() -> dict[str, np.ndarray]:
    """The DOP853 tableau: ``A (16, 16)``, ``B (12,)``, ``C (16,)``, ``E3, E5 (13,)``, ``D (4, 16)``.

    Rows 0-11 of ``A`` are the 12 stages of a step, row 12 is ``B`` (the 13th evaluation is ``f`` at the new
    state, reused as the first stage of the next step), rows 13-15 the three extra stages of the dense output.
    ``E5``/``E3`` weigh the 13 evaluations into the fifth- and third-order error estimates; ``D`` gives the four
    highest coefficients of the interpolant of order 7.

    Returns
    -------
    dict of str to numpy.ndarray
    """
    from scipy.integrate._ivp import dop853_coefficients as tab

    return {k: np.array(getattr(tab, k), dtype=float) for k in ("A", "B", "C", "E3", "E5", "D")}


def _array(name: str, values: np.ndarray) -> str:
    dims = "".join(f"[{d}]" for d in values.shape)
    rows = values.reshape(-1, values.shape[-1])
    body = ",\n    ".join("{" + ", ".join(repr(float(v)) for v in row) + "}" for row in rows)
    return f"static const double {name}{dims} = {{\n    {body}}};" if values.ndim == 2 else \
        f"static const double {name}{dims} = {body};"


_C_SOURCE = r"""
/* Dormand-Prince 8(5,3) (Hairer, Norsett, Wanner, Solving ODEs I, II.10) around generated functions. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef long long int lc_int;
typedef int (*lc_eval)(const double**, double**, lc_int*, double*, int);
typedef int (*lc_size)(lc_int*, lc_int*, lc_int*, lc_int*);
#define DECLARE(f) DECLARE_(f)
#define DECLARE_(f) int f(const double**, double**, lc_int*, double*, int); int f##_work(lc_int*, lc_int*, lc_int*, lc_int*);
DECLARE(LC_RHS)
DECLARE(LC_VALID)
DECLARE(LC_TURN)
DECLARE(LC_PARAMS)
#define NQ @NQ@  /* the parameter-only subexpressions of the right-hand side (liecontrol._hoist) */
#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)

@TABLEAU@

#define NS 12          /* stages of a step */
#define NK 16          /* with f(y_new) and the three stages of the dense output */
#define SAFE 0.9
#define FACMIN (1.0 / 3.0)
#define FACMAX 6.0
#define WHOLE_TURN @WHOLE_TURN@  /* radians of turning below which a segment's first step tries the whole segment */
enum { OK = 0, INVALID = 1, NONFINITE = 2, STEPS = 3, SMALL = 4, BUDGET = 5 };

typedef struct {
    int n, m, np, nc;
    double rtol, atol, T;
    const double *u, *p;
    const double **arg; double **res; lc_int *iw; double *w;
    double *K, *y, *yn, *ys, *tmp, *xs, *F, *v, *vs, *q, *Gb, *Ge;
    int bad;  /* a state where the current step evaluated the field is outside the model's validity */
    int have_end;  /* Ge is G at the current state (the end of the last accepted step, or the checked start) */
    long long nfev, nstep, nrej;
} ctx;

static void grow(lc_size size, lc_int *a, lc_int *r, lc_int *i, lc_int *w) {
    lc_int sa = 0, sr = 0, si = 0, sw = 0;
    size(&sa, &sr, &si, &sw);
    if (sa > *a) *a = sa;
    if (sr > *r) *r = sr;
    if (si > *i) *i = si;
    if (sw > *w) *w = sw;
}

static int open_ctx(ctx *c, int n, int m, int np, int nc, double rtol, double atol) {
    lc_int a = 4, r = 1, i = 0, w = 0;
    memset(c, 0, sizeof(*c));
    c->n = n; c->m = m; c->np = np; c->nc = nc; c->rtol = rtol; c->atol = atol;
    grow(CAT(LC_RHS, _work), &a, &r, &i, &w);
    grow(CAT(LC_VALID, _work), &a, &r, &i, &w);
    grow(CAT(LC_TURN, _work), &a, &r, &i, &w);
    grow(CAT(LC_PARAMS, _work), &a, &r, &i, &w);
    c->arg = malloc(sizeof(double *) * (size_t)a);
    c->res = malloc(sizeof(double *) * (size_t)r);
    c->iw = malloc(sizeof(lc_int) * (size_t)(i + 1));
    c->w = malloc(sizeof(double) * (size_t)(w + 1));
    c->K = malloc(sizeof(double) * (size_t)(n * (NK + 12) + 2 * nc + NQ + 2 * n * m + 1));
    if (!c->arg || !c->res || !c->iw || !c->w || !c->K) return -1;
    c->y = c->K + NK * n; c->yn = c->y + n; c->ys = c->yn + n; c->tmp = c->ys + n; c->xs = c->tmp + n;
    c->F = c->xs + n; c->v = c->F + 7 * n; c->vs = c->v + nc; c->q = c->vs + nc; c->Gb = c->q + NQ;
    c->Ge = c->Gb + n * m;
    return 0;
}

static void close_ctx(ctx *c) { free(c->arg); free(c->res); free(c->iw); free(c->w); free(c->K); }

static int all_finite(const double *x, int n) {
    for (int k = 0; k < n; k++) if (!isfinite(x[k])) return 0;
    return 1;
}

/* the fields G(x) (n x m, by columns) into Gb and the validity values at x (computed with them) into vs: c->bad is
   set if one is not > 0 */
static int field(ctx *c, const double *x) {
    c->arg[0] = x; c->arg[1] = c->p; c->arg[2] = c->q; c->res[0] = c->Gb; c->res[1] = c->vs;
    c->nfev++;
    if (LC_RHS(c->arg, c->res, c->iw, c->w, 0)) return 1;
    for (int j = 0; j < c->nc; j++) if (!(c->vs[j] > 0)) c->bad = 1;
    return 0;
}

/* the segment's velocity T G u from the fields G */
static void combine(ctx *c, const double *G, double *out) {
    int n = c->n, m = c->m;
    for (int k = 0; k < n; k++) {
        double s = 0;
        for (int i = 0; i < m; i++) s += G[k + (size_t)i * n] * c->u[i];
        out[k] = c->T * s;
    }
}

/* the velocity at x into out (and G(x) into Gb, the validity values into vs) */
static int rhs(ctx *c, const double *x, double *out) {
    if (field(c, x)) return 1;
    combine(c, c->Gb, out);
    return 0;
}

/* the start state of a stroke: its fields kept for the first segment; 1 if every validity value is > 0 */
static int start(ctx *c, const double *x) {
    c->have_end = 0;
    if (field(c, x)) return 0;
    for (int j = 0; j < c->nc; j++) if (!(c->vs[j] > 0)) return 0;
    memcpy(c->Ge, c->Gb, sizeof(double) * (size_t)(c->n * c->m));
    c->have_end = 1;
    return 1;
}

/* the parameter-only subexpressions q of the right-hand side at the parameters p (once per stroke) */
static int set_params(ctx *c, const double *p) {
    c->p = p;
    c->arg[0] = p; c->res[0] = c->q;
    return LC_PARAMS(c->arg, c->res, c->iw, c->w, 0);
}

/* validity values at x into out (nc); 1 if every one is > 0 */
static int valid(ctx *c, const double *x, double *out) {
    if (c->nc == 0) return 1;
    c->arg[0] = x; c->arg[1] = c->p; c->arg[2] = c->q; c->res[0] = out;
    if (LC_VALID(c->arg, c->res, c->iw, c->w, 0)) return 0;
    for (int j = 0; j < c->nc; j++) if (!(out[j] > 0)) return 0;
    return 1;
}

static double rms_scaled(ctx *c, const double *a, const double *y) {
    double s = 0;
    for (int k = 0; k < c->n; k++) {
        double q = a[k] / (c->atol + c->rtol * fabs(y[k]));
        s += q * q;
    }
    return sqrt(s / c->n);
}

/* the starting step size (HNW II.4), from y with K[0] = f(y); uses K[1] as scratch */
static double start_step(ctx *c, const double *y) {
    int n = c->n;
    double *f0 = c->K, *f1 = c->K + n, d0 = rms_scaled(c, y, y), d1 = rms_scaled(c, f0, y), h0, h1, d2;
    h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    if (h0 > 1.0) h0 = 1.0;
    for (int k = 0; k < n; k++) c->ys[k] = y[k] + h0 * f0[k];
    if (rhs(c, c->ys, f1)) return h0;
    for (int k = 0; k < n; k++) c->tmp[k] = f1[k] - f0[k];
    d2 = rms_scaled(c, c->tmp, y) / h0;
    if (d1 <= 1e-15 && d2 <= 1e-15) h1 = fmax(1e-6, h0 * 1e-3);
    else h1 = pow(0.01 / fmax(d1, d2), 1.0 / 8.0);
    if (!(h1 > 0)) h1 = h0;
    return fmin(fmin(100 * h0, h1), 1.0);
}

/* one step of size h from y (K[0] = f(y)): y_new in yn, f(y_new) in K[NS]; the error norm (NaN: failure) */
static double step(ctx *c, const double *y, double h) {
    int n = c->n;
    double *K = c->K, e5 = 0, e3 = 0;
    c->bad = 0;
    for (int i = 1; i <= NS; i++) {
        double *to = i < NS ? c->ys : c->yn;
        for (int k = 0; k < n; k++) {
            double s = 0;
            for (int j = 0; j < i; j++) s += A[i][j] * K[j * n + k];
            to[k] = y[k] + h * s;
        }
        if (rhs(c, to, K + i * n)) return NAN;
    }
    for (int k = 0; k < n; k++) {
        double a = 0, b = 0, sc = c->atol + c->rtol * fmax(fabs(y[k]), fabs(c->yn[k]));
        for (int j = 0; j <= NS; j++) { a += E5[j] * K[j * n + k]; b += E3[j] * K[j * n + k]; }
        a /= sc; b /= sc;
        e5 += a * a; e3 += b * b;
    }
    if (e5 == 0 && e3 == 0) return all_finite(c->yn, n) && all_finite(K + NS * n, n) ? 0.0 : NAN;
    return fabs(h) * e5 / sqrt((e5 + 0.01 * e3) * n);
}

/* the interpolant of order 7 of the step of size h from y (after step() accepted it): F (7 x n) */
static int dense_prepare(ctx *c, const double *y, double h) {
    int n = c->n;
    double *K = c->K, *F = c->F;
    for (int i = NS + 1; i < NK; i++) {
        for (int k = 0; k < n; k++) {
            double s = 0;
            for (int j = 0; j < i; j++) s += A[i][j] * K[j * n + k];
            c->ys[k] = y[k] + h * s;
        }
        if (rhs(c, c->ys, K + i * n)) return -1;
    }
    for (int k = 0; k < n; k++) {
        double dy = c->yn[k] - y[k];
        F[k] = dy;
        F[n + k] = h * K[k] - dy;
        F[2 * n + k] = 2 * dy - h * (K[NS * n + k] + K[k]);
        for (int r = 0; r < 4; r++) {
            double s = 0;
            for (int j = 0; j < NK; j++) s += D[r][j] * K[j * n + k];
            F[(3 + r) * n + k] = h * s;
        }
    }
    return 0;
}

static void dense_eval(ctx *c, const double *y, double t, double *out) {
    int n = c->n;
    double *F = c->F, t1 = 1 - t;
    for (int k = 0; k < n; k++) {
        double v = F[5 * n + k] + t * F[6 * n + k];
        v = F[4 * n + k] + t1 * v;
        v = F[3 * n + k] + t * v;
        v = F[2 * n + k] + t1 * v;
        v = F[n + k] + t * v;
        v = F[k] + t1 * v;
        out[k] = y[k] + t * v;
    }
}

/* a watch point reached at state x (index j of G): record it, check it */
static int watch(ctx *c, const double *x, int j, double *grid, double *vout, int stop_invalid) {
    int n = c->n;
    if (grid) memcpy(grid + (size_t)j * n, x, sizeof(double) * (size_t)n);
    if (!all_finite(x, n)) return NONFINITE;
    double *v = vout ? vout + (size_t)j * c->nc : c->v;
    int ok = valid(c, x, v);
    return ok || !stop_invalid ? OK : INVALID;
}

/* x' = T G(x) u over s in [0, 1], x in place; the state at the G watch points s = j/G into grid (or none);
   turn: the segment's estimated turning in radians (negative: not known). Without grid and vout, the watch points
   of an accepted step are checked only if a state where the step evaluated the field (a stage or its end) is
   outside the model's validity; with either, always. */
static int segment(ctx *c, double *x, int G, double max_steps, int mode, double *grid, double *vout,
                   int stop_invalid, double *carry, double turn) {
    int n = c->n, next = 1, rejected = 0, st, always = grid || vout;
    double *y = c->y, *K = c->K, s = 0, h, since = 0;
    memcpy(y, x, sizeof(double) * (size_t)n);
    if (c->have_end) combine(c, c->Ge, K);  /* the fields here are known: the previous segment ended here */
    else {
        if (rhs(c, y, K)) return NONFINITE;
        memcpy(c->Ge, c->Gb, sizeof(double) * (size_t)(n * c->m));
        c->have_end = 1;
    }
    if (!all_finite(K, n)) return NONFINITE;
    int still = 1;
    for (int k = 0; k < n; k++) if (K[k] != 0) still = 0;
    if (still) {  /* no velocity: the state stays (uniqueness of the solution) */
        for (int j = 0; j < G; j++) if ((st = watch(c, y, j, grid, vout, stop_invalid))) return st;
        return OK;
    }
    /* the step of the previous segment (in real time) where there is one; else the whole segment if its velocity
       turns little (the step-size control rejects it if it is too long), else the starting step of HNW II.4 */
    if (carry && *carry > 0 && c->T > 0) h = fmin(*carry / fabs(c->T), 1.0);
    else if (turn >= 0 && turn < WHOLE_TURN) h = 1.0;
    else h = start_step(c, y);
    while (next <= G) {
        double target = mode == 1 ? (double)next / G : 1.0, hh = h;
        int last = 0;
        if (s + 1.01 * h >= target) { hh = target - s; last = 1; }
        if (++since > max_steps) return STEPS;
        double err = step(c, y, hh);
        if (!(err <= 1.0)) {
            double fac = err == err ? fmax(FACMIN, SAFE * pow(err, -1.0 / 8.0)) : FACMIN;
            h = hh * fac;
            rejected = 1;
            c->nrej++;
            if (h < 1e-15 * fmax(s, 1e-3)) return err == err ? SMALL : NONFINITE;
            continue;
        }
        c->nstep++;
        memcpy(c->Ge, c->Gb, sizeof(double) * (size_t)(n * c->m));  /* G at y_new: the last evaluation of step() */
        c->have_end = 1;
        double snew = last ? target : s + hh;
        int prepared = 0, check = always || c->bad;
        while (next <= G && (double)next / G <= snew && !check) { next++; since = 0; }
        while (next <= G && (double)next / G <= snew) {
            double sj = (double)next / G;
            double *out = c->tmp;
            if (sj >= snew || (last && next == G)) out = c->yn;
            else {
                if (!prepared && dense_prepare(c, y, hh)) return NONFINITE;
                prepared = 1;
                dense_eval(c, y, (sj - s) / hh, out);
            }
            if ((st = watch(c, out, next - 1, grid, vout, stop_invalid))) return st;
            next++;
            since = 0;
        }
        memcpy(y, c->yn, sizeof(double) * (size_t)n);
        memcpy(K, K + NS * n, sizeof(double) * (size_t)n);
        s = snew;
        double fac = err == 0 ? FACMAX : fmin(FACMAX, fmax(FACMIN, SAFE * pow(err, -1.0 / 8.0)));
        if (rejected) fac = fmin(fac, 1.0);
        rejected = 0;
        h = last ? fmax(h, hh * fac) : hh * fac;
    }
    if (carry) *carry = h * fabs(c->T);
    memcpy(x, y, sizeof(double) * (size_t)n);
    return OK;
}

/* c with a = c·b exactly (b not zero), else NaN: the turning τκ of u = c·b is |c|·τκ of b at the same state, since
   κ = |Dv·v|/|v| with v = G(x)u is homogeneous of degree 1 in u */
static double multiple(const double *a, const double *b, int m) {
    int l = 0;
    while (l < m && b[l] == 0) l++;
    if (l == m) return NAN;
    double c = a[l] / b[l];
    for (int i = 0; i < m; i++) if (a[i] != c * b[i]) return NAN;
    return c;
}

/* after set_params of the stroke's parameters */
static double turning(ctx *c, const double *x, const double *u, double tau) {
    double out = 0;
    c->arg[0] = x; c->arg[1] = u; c->arg[2] = &tau; c->arg[3] = c->p; c->arg[4] = c->q; c->res[0] = &out;
    if (LC_TURN(c->arg, c->res, c->iw, c->w, 0)) return NAN;
    return out;
}

/* N strokes of K segments: x0 (N, n), U (N, K, m), T (N, K), P (N, np) -> ends (N, K, n), grid (N, K, G, n) or
   NULL, turn (N, K), status (N), where (N: the failing segment, -1 the start), counts (3) += evaluations, steps,
   rejected steps. Returns BUDGET (nothing integrated) if a segment turns by more than limit radians. */
int CAT(LC_PREFIX, _strokes)(int N, int K, int G, int n, int m, int np, int nc, const double *X0, const double *U,
                             const double *T, const double *P, double rtol, double atol, double max_steps,
                             double limit, int mode, double *ends, double *grid, double *turn, long long *status,
                             long long *where, long long *counts) {
    ctx c;
    int over = 0;
    if (open_ctx(&c, n, m, np, nc, rtol, atol)) { close_ctx(&c); return -1; }
    for (int j = 0; j < N; j++) {
        set_params(&c, P + (size_t)j * np);
        for (int k = 0; k < K; k++) {
            const double *uk = U + ((size_t)j * K + k) * m;
            double tk = T[(size_t)j * K + k], r = -1;
            for (int i = 0; i < k && r < 0; i++) {  /* a multiple of an earlier segment's control: its turning */
                double c0 = multiple(uk, U + ((size_t)j * K + i) * m, m), ti = T[(size_t)j * K + i];
                if (c0 == c0 && ti > 0 && turn[(size_t)j * K + i] >= 0)
                    r = turn[(size_t)j * K + i] * fabs(c0) * (tk / ti);
            }
            if (!(r >= 0)) r = turning(&c, X0 + (size_t)j * n, uk, tk);
            turn[(size_t)j * K + k] = r;
            if (r > limit) over = 1;
        }
    }
    if (over) { close_ctx(&c); return BUDGET; }
    for (int j = 0; j < N; j++) {
        double *xx = c.xs;
        memcpy(xx, X0 + (size_t)j * n, sizeof(double) * (size_t)n);
        set_params(&c, P + (size_t)j * np);
        status[j] = OK;
        where[j] = 0;
        if (!start(&c, xx)) { status[j] = INVALID; where[j] = -1; continue; }
        double carry = 0;
        for (int k = 0; k < K; k++) {
            c.u = U + ((size_t)j * K + k) * m;
            c.T = T[(size_t)j * K + k];
            int st = segment(&c, xx, G, max_steps, mode, grid ? grid + ((size_t)j * K + k) * G * n : NULL, NULL, 1,
                             &carry, turn[(size_t)j * K + k]);
            memcpy(ends + ((size_t)j * K + k) * n, xx, sizeof(double) * (size_t)n);
            if (st) { status[j] = st; where[j] = k; break; }
        }
    }
    counts[0] += c.nfev; counts[1] += c.nstep; counts[2] += c.nrej;
    close_ctx(&c);
    return OK;
}

/* one segment, integrated through (validity values at the watch points into vout (G, nc)); the status */
int CAT(LC_PREFIX, _segment)(int G, int n, int m, int np, int nc, const double *x0, const double *u, double T,
                             const double *p, double rtol, double atol, double max_steps, int mode, double *end,
                             double *grid, double *vout, long long *counts) {
    ctx c;
    if (open_ctx(&c, n, m, np, nc, rtol, atol)) { close_ctx(&c); return -1; }
    c.u = u; c.T = T;
    set_params(&c, p);
    memcpy(end, x0, sizeof(double) * (size_t)n);
    int st = segment(&c, end, G, max_steps, mode, grid, vout, 0, NULL, -1.0);
    counts[0] += c.nfev; counts[1] += c.nstep; counts[2] += c.nrej;
    close_ctx(&c);
    return st;
}
"""


def c_source(prefix: str, nq: int = 0) -> str:
    """The C source of the integrator for generated functions ``<prefix>_rhs``, ``_valid``, ``_turn``, ``_params``.

    Parameters
    ----------
    prefix : str
        A C identifier.
    nq : int, default 0
        The number of parameter-only subexpressions ``_params`` computes (:mod:`liecontrol._hoist`).

    Returns
    -------
    str
    """
    tab = coefficients()
    tableau = "\n".join(_array(k, tab[k]) for k in ("A", "E3", "E5", "D"))
    head = (f"#define LC_PREFIX {prefix}\n#define LC_RHS {prefix}_rhs\n#define LC_VALID {prefix}_valid\n"
            f"#define LC_TURN {prefix}_turn\n#define LC_PARAMS {prefix}_params\n")
    return head + (_C_SOURCE.replace("@TABLEAU@", tableau).replace("@WHOLE_TURN@", repr(float(WHOLE_TURN)))
                   .replace("@NQ@", str(int(nq))))
