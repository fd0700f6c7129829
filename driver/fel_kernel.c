/* The f+E+λ solver per instance in C: driver/felkernel.py builds this file with the system's C
 * compiler at first use and calls it through ctypes; driver/minimal.py runs its numpy code
 * instead where no compiler (or no LAPACK of numpy's) is found.
 *
 * Why by hand: numpy pays a fixed cost per call and per batched matrix (copies into LAPACK's
 * layout), and the solver's steps are ~40 small operations per chunk of instances (null space,
 * products of linear forms, scatter into the template, Newton steps on ten polynomials) that no
 * library routine does batched.  Here one pass per instance does all of them, calling the same
 * LAPACK as numpy (dgetrf, dgetrs, dgeev, dgemm; pointers passed in) on the template's diagonal
 * blocks and the 23x23 action matrix.  Measured against numpy's batched solve + eig in the same
 * run: `python3 -m driver bench --paper solver`.
 *
 * Conventions (shared with driver/minimal.py's template tables):
 *   the generators' terms: term t is coef[t] * m[fac[4t]] * ... * m[fac[4t+3]], factor index 12
 *   meaning "no factor" (m_12 = 1); term_gen[t] is its generator (terms ordered by generator);
 *   monomials of degree d in the 5 variables (g1..g4, g5 = 1) in the order of minimal._monomials;
 *   the same terms grouped for the expansion into coefficients (struct tables below);
 *   fill[3e..3e+2] = (template row, template column, flat coefficient index), the flat index being
 *   gen_off[i] + monomial index for generator i.
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"

typedef long long i64;

/* Householder QR of the 12x7 matrix C^T (7 reflections): the last 5 columns of Q are an
 * orthonormal basis of the null space of C.  N is 12x5 row-major. */
static void null_space(const double *C /* 7x12 row-major */, double *N)
{
    double A[12][7], v[7][12], beta[7];
    for (int i = 0; i < 12; i++)
        for (int j = 0; j < 7; j++)
            A[i][j] = C[12 * j + i];
    for (int k = 0; k < 7; k++) {
        double s = 0;
        for (int i = k; i < 12; i++) s += A[i][k] * A[i][k];
        double alpha = sqrt(s);
        if (A[k][k] > 0) alpha = -alpha;
        for (int i = 0; i < 12; i++) v[k][i] = i < k ? 0.0 : A[i][k];
        v[k][k] -= alpha;
        double vv = 0;
        for (int i = k; i < 12; i++) vv += v[k][i] * v[k][i];
        beta[k] = vv > 0 ? 2.0 / vv : 0.0;
        for (int j = k; j < 7; j++) {
            double d = 0;
            for (int i = k; i < 12; i++) d += v[k][i] * A[i][j];
            d *= beta[k];
            for (int i = k; i < 12; i++) A[i][j] -= d * v[k][i];
        }
    }
    /* Q e_c = H_0 H_1 ... H_6 e_c for c = 7..11 */
    for (int c = 0; c < 5; c++) {
        double x[12] = {0};
        x[7 + c] = 1.0;
        for (int k = 6; k >= 0; k--) {
            double d = 0;
            for (int i = k; i < 12; i++) d += v[k][i] * x[i];
            d *= beta[k];
            for (int i = k; i < 12; i++) x[i] -= d * v[k][i];
        }
        for (int i = 0; i < 12; i++) N[5 * i + c] = x[i];
    }
}

/* The template's tables (built by driver/minimal.py's _kernel_tables; see the header). */
struct tables {
    i64 nterm; const i64 *fac; const double *coef; const i64 *term_gen;
    const i64 *gen_off; i64 ncoef;
    /* the terms grouped by an outer factor (driver/minimal.py's _term_groups): npair products of
     * two coordinates (pair[2q], pair[2q+1]); groups (generator, kind 0/1/2 for degree 2/3/4,
     * outer: a coordinate for kind 1, a pair for kind 2, first inner term, inner count); inner
     * terms coef * pair; the index tables of products of monomials of degrees 1*1, 2*1, 2*2 */
    i64 npair; const i64 *pair; i64 ngroup; const i64 *group; const double *inner_coef; const i64 *inner_pair;
    const i64 *mul11, *mul21, *mul22;
    i64 nfill; const i64 *fill;
    i64 nrow, nsq, nb, ne;          /* template rows, |E| + |R|, |B|, |E| */
    const i64 *action_rows;         /* per b in B: index into B of g_a b, or -1 - index in R */
    const i64 *gamma_index;         /* positions of 1, g1..g4 in B */
    /* the block upper triangular form of the square block (Dulmage-Mendelsohn, computed by
     * minimal._kernel_tables): the position of each row and column of E | R, and the blocks'
     * offsets blk_off[0] = 0 < ... < blk_off[nblk] = nsq */
    const i64 *row_pos, *col_pos; i64 nblk; const i64 *blk_off;
};

/* One instance: the 7x12 data matrix, its null space N (times the chart, if any), the generators'
 * coefficients cf in (g1..g4, 1) (exactly, from the grouped terms), and
 * the template filled from them: at (nsq x nsq, column-major) is the square block over the
 * columns E | R, ab (nrow x nb, row-major) the block over the columns B; if `permuted`, at is the
 * transpose of the square block (column-major) and both have their rows and columns in the
 * block triangular order (row_pos, col_pos). */
static void fill_one(const struct tables *T, const double *pf, const double *pd, const double *chart,
                     int permuted, double *N, double *cf, double *at, double *ab)
{
    double C[7 * 12];
    for (int r = 0; r < 7; r++) {
        double u1 = pd[2 * r], v1 = pd[2 * r + 1], u2 = pf[2 * r], v2 = pf[2 * r + 1];
        double n1 = u1 * u1 + v1 * v1;
        double row[12] = {u2 * u1, u2 * v1, u2, u2 * n1, v2 * u1, v2 * v1, v2, v2 * n1, u1, v1, 1.0, n1};
        memcpy(C + 12 * r, row, sizeof row);
    }
    null_space(C, N);
    if (chart) {
        for (int i = 0; i < 12; i++) {
            double row[5];
            for (int c = 0; c < 5; c++) {
                double s = 0;
                for (int q = 0; q < 5; q++) s += N[5 * i + q] * chart[5 * q + c];
                row[c] = s;
            }
            memcpy(N + 5 * i, row, sizeof row);
        }
    }
    /* the generators' coefficients from the grouped terms: every product of two coordinates that
     * occurs, once (pair), then per group Q = sum of coef * pair, times its outer factor */
    double P[T->npair][15];
    for (i64 q = 0; q < T->npair; q++) {
        const double *la = N + 5 * T->pair[2 * q], *lb = N + 5 * T->pair[2 * q + 1];
        for (int i = 0; i < 15; i++) P[q][i] = 0.0;
        for (int i = 0; i < 5; i++)
            for (int j = 0; j < 5; j++) P[q][T->mul11[5 * i + j]] += la[i] * lb[j];
    }
    memset(cf, 0, sizeof(double) * T->ncoef);
    for (i64 g = 0; g < T->ngroup; g++) {
        const i64 *G = T->group + 5 * g;   /* generator, kind, outer, first inner, inner count */
        double Q[15] = {0};
        for (i64 e = G[3]; e < G[3] + G[4]; e++) {
            const double c = T->inner_coef[e], *pp = P[T->inner_pair[e]];
            for (int i = 0; i < 15; i++) Q[i] += c * pp[i];
        }
        double *dst = cf + T->gen_off[G[0]];
        if (G[1] == 0) {                   /* degree 2: Q itself */
            for (int i = 0; i < 15; i++) dst[i] += Q[i];
        } else if (G[1] == 1) {            /* degree 3: Q times the coordinate G[2] */
            const double *l = N + 5 * G[2];
            for (int i = 0; i < 15; i++)
                for (int v = 0; v < 5; v++) dst[T->mul21[5 * i + v]] += Q[i] * l[v];
        } else {                           /* degree 4: Q times the pair G[2] */
            const double *pp = P[G[2]];
            for (int i = 0; i < 15; i++)
                for (int j = 0; j < 15; j++) dst[T->mul22[15 * i + j]] += Q[i] * pp[j];
        }
    }
    i64 nsq = T->nsq, nb = T->nb;
    memset(at, 0, sizeof(double) * nsq * nsq);
    memset(ab, 0, sizeof(double) * T->nrow * nb);
    for (i64 e = 0; e < T->nfill; e++) {
        i64 r = T->fill[3 * e], c = T->fill[3 * e + 1];
        double x = cf[T->fill[3 * e + 2]];
        if (permuted) r = T->row_pos[r];
        if (c < nsq) {
            if (permuted) at[nsq * r + T->col_pos[c]] = x;   /* the transpose, column-major */
            else at[nsq * c + r] = x;
        }
        else ab[nb * r + (c - nsq)] = x;
    }
}

/* Steps 1-3 for k instances (xf, xd: k x 7 x 2): N (k x 12 x 5), the coefficients (k x ncoef),
 * AT (k x nsq x nsq: row-major, the transpose of the square block) and AB (k x nrow x nb). */
void fel_fill(i64 k, const double *xf, const double *xd, const double *chart, const struct tables *T,
              double *N_out, double *coef_out, double *AT, double *AB)
{
    for (i64 b = 0; b < k; b++)
        fill_one(T, xf + 14 * b, xd + 14 * b, chart, 0, N_out + 60 * b, coef_out + T->ncoef * b,
                 AT + T->nsq * T->nsq * b, AB + T->nrow * T->nb * b);
}

/* The Newton refinement, written once for real and once for complex scalars (a real root, exactly
 * real from dgeev, stays real under the steps: real arithmetic is about four times cheaper).
 * ABS2 is |x|^2, CONJ the conjugate (driver/kernels.h). */
#define DEFINE_REFINE(SUF, S, ABS2, CONJ)                                                              \
/* the ten generators at m (13 coordinates, m[12] = 1) and, if Df is given, their gradients (rows of \
 * 13, the last one scratch) */                                                                       \
static void gen_eval_##SUF(const S *m, const struct tables *T, S *f, S *Df)                           \
{                                                                                                     \
    for (int i = 0; i < 10; i++) f[i] = 0;                                                            \
    if (Df) memset(Df, 0, sizeof(S) * 130);                                                           \
    for (i64 t = 0; t < T->nterm; t++) {                                                              \
        const i64 *a = T->fac + 4 * t;                                                                \
        S x0 = m[a[0]], x1 = m[a[1]], x2 = m[a[2]], x3 = m[a[3]];                                     \
        i64 g = T->term_gen[t];                                                                       \
        double c = T->coef[t];                                                                        \
        S p01 = x0 * x1, p23 = x2 * x3;                                                               \
        f[g] += c * p01 * p23;                                                                        \
        if (Df) {  /* column 12 (the factor 1) collects what is not a derivative */                   \
            S *row = Df + 13 * g, c23 = c * p23, c01 = c * p01;                                       \
            row[a[0]] += c23 * x1;                                                                    \
            row[a[1]] += c23 * x0;                                                                    \
            row[a[2]] += c01 * x3;                                                                    \
            row[a[3]] += c01 * x2;                                                                    \
        }                                                                                             \
    }                                                                                                 \
}                                                                                                     \
                                                                                                      \
/* H d = r for 4 x 4 H by Gaussian elimination with partial pivoting (pivots by |x|^2); 0 when a   \
 * pivot vanishes (d is then not computed) */                                                         \
static int solve4_##SUF(S H[4][4], S *r)                                                              \
{                                                                                                     \
    for (int c = 0; c < 4; c++) {                                                                     \
        int p = c;                                                                                    \
        for (int i = c + 1; i < 4; i++)                                                               \
            if (ABS2(H[i][c]) > ABS2(H[p][c])) p = i;                                                 \
        if (H[p][c] == 0) return 0;                                                                   \
        if (p != c) {                                                                                 \
            for (int j = 0; j < 4; j++) { S s = H[c][j]; H[c][j] = H[p][j]; H[p][j] = s; }            \
            S s = r[c]; r[c] = r[p]; r[p] = s;                                                        \
        }                                                                                             \
        S inv = 1.0 / H[c][c];                                                                        \
        for (int i = c + 1; i < 4; i++) {                                                             \
            S l = H[i][c] * inv;                                                                      \
            for (int j = c; j < 4; j++) H[i][j] -= l * H[c][j];                                       \
            r[i] -= l * r[c];                                                                         \
        }                                                                                             \
    }                                                                                                 \
    for (int c = 3; c >= 0; c--) {                                                                    \
        for (int j = c + 1; j < 4; j++) r[c] -= H[c][j] * r[j];                                       \
        r[c] /= H[c][c];                                                                              \
    }                                                                                                 \
    return 1;                                                                                         \
}                                                                                                     \
                                                                                                      \
static void point_##SUF(const double *N, const S *gamma, S *m)                                        \
{                                                                                                     \
    for (int i = 0; i < 12; i++) {                                                                    \
        S s = N[5 * i + 4];                                                                           \
        for (int c = 0; c < 4; c++) s += N[5 * i + c] * gamma[c];                                     \
        m[i] = s;                                                                                     \
    }                                                                                                 \
    m[12] = 1.0;                                                                                      \
}                                                                                                     \
                                                                                                      \
/* `steps` Gauss-Newton steps on the ten equations in g1..g4 (the exact Jacobian (d f / d m) N,   \
 * and a Levenberg term 1e-14 trace(H) as in minimal._refine); a step that is not finite is not  \
 * taken */                                                                                           \
static void newton_##SUF(const struct tables *T, const double *N, S *gamma, i64 steps)                \
{                                                                                                     \
    S m[13], f[10], Df[130];                                                                          \
    for (i64 it = 0; it < steps; it++) {                                                              \
        point_##SUF(N, gamma, m);                                                                     \
        gen_eval_##SUF(m, T, f, Df);                                                                  \
        S J[10][4], H[4][4], r[4];                                                                    \
        for (int i = 0; i < 10; i++)                                                                  \
            for (int c = 0; c < 4; c++) {                                                             \
                S x = 0;                                                                              \
                for (int j = 0; j < 12; j++) x += Df[13 * i + j] * N[5 * j + c];                      \
                J[i][c] = x;                                                                          \
            }                                                                                         \
        double tr = 0;                                                                                \
        for (int c = 0; c < 4; c++) {                                                                 \
            S x = 0;                                                                                  \
            for (int i = 0; i < 10; i++) x -= CONJ(J[i][c]) * f[i];                                   \
            r[c] = x;                                                                                 \
            for (int d = 0; d < 4; d++) {                                                             \
                S h = 0;                                                                              \
                for (int i = 0; i < 10; i++) h += CONJ(J[i][c]) * J[i][d];                            \
                H[c][d] = h;                                                                          \
            }                                                                                         \
            tr += creal(H[c][c]);                                                                \
        }                                                                                             \
        for (int c = 0; c < 4; c++) H[c][c] += 1e-14 * tr;                                            \
        if (!solve4_##SUF(H, r)) continue;                                                            \
        int finite = 1;                                                                               \
        for (int c = 0; c < 4; c++) finite &= isfinite(creal(r[c])) && isfinite(cimag(r[c]));         \
        if (finite)                                                                                   \
            for (int c = 0; c < 4; c++) gamma[c] += r[c];                                             \
    }                                                                                                 \
}                                                                                                     \
                                                                                                      \
/* m = N (gamma, 1) and the residual: the largest |generator| at m / |m| (infinite where that is  \
 * not finite) */                                                                                     \
static double residual_##SUF(const struct tables *T, const double *N, const S *gamma, S *m)           \
{                                                                                                     \
    S f[10], mn[13];                                                                                  \
    point_##SUF(N, gamma, m);                                                                         \
    double nrm = 0;                                                                                   \
    for (int i = 0; i < 12; i++) nrm += ABS2(m[i]);                                                   \
    nrm = 1.0 / sqrt(nrm);                                                                            \
    for (int i = 0; i < 12; i++) mn[i] = m[i] * nrm;                                                  \
    mn[12] = 1.0;                                                                                     \
    gen_eval_##SUF(mn, T, f, NULL);                                                                   \
    double worst = 0;                                                                                 \
    for (int i = 0; i < 10; i++) {                                                                    \
        double a = ABS2(f[i]);                                                                        \
        if (isnan(a)) return INFINITY;                                                                \
        if (a > worst) worst = a;                                                                     \
    }                                                                                                 \
    worst = sqrt(worst);                                                                              \
    return isfinite(worst) ? worst : INFINITY;                                                        \
}

DEFINE_REFINE(r, double, ABS2_R, CONJ_R)
DEFINE_REFINE(c, double complex, ABS2_C, CONJ_C)

/* One root: the Newton steps if `refine` (in real arithmetic where gamma is real), then m and the
 * residual. */
static void refine_root(const struct tables *T, const double *N, double complex *gamma, int refine,
                        i64 steps, double complex *m, double *res)
{
    int real = 1;
    for (int c = 0; c < 4; c++) real &= cimag(gamma[c]) == 0.0;
    if (real) {
        double g[4], mr[13];
        for (int c = 0; c < 4; c++) g[c] = creal(gamma[c]);
        if (refine) newton_r(T, N, g, steps);
        *res = residual_r(T, N, g, mr);
        for (int c = 0; c < 4; c++) gamma[c] = g[c];
        for (int i = 0; i < 12; i++) m[i] = mr[i];
    } else {
        double complex mc[13];
        if (refine) newton_c(T, N, gamma, steps);
        *res = residual_c(T, N, gamma, mc);
        memcpy(m, mc, sizeof(double complex) * 12);
    }
}

/* The eigenvalue stage and the refinement per instance, for k instances (xf, xd: k x 7 x 2):
 * fill the template, LU of its square block and the normal forms of R in B (the transposed
 * system against the |R| unit vectors, as in minimal._eigen_stage), the action matrix, dgeev,
 * gamma from the eigenvectors, then refine_root for every root (Newton steps at the near-real
 * roots: |Im g_c| <= near_real (1 + |g_c|) for c = 1..4, or all with refine_all).
 * Outputs: gamma (k x nb x 4), m (k x nb x 12), res (k x nb), refined (k x nb), status (k: 0 ok,
 * 1 singular template, 2 eig did not converge, 3 out of memory; m NaN and res infinite then). */
void fel_solve(i64 k, const double *xf, const double *xd, const double *chart, const struct tables *T,
               const struct lapack *L, double near_real, i64 refine_all, i64 steps,
               double complex *gamma_out, double complex *m_out, double *res_out, unsigned char *refined,
               i64 *status)
{
    li nsq = (li)T->nsq, nr = (li)(T->nsq - T->ne), nb = (li)T->nb, info = 0;
    double N[60], cf[T->ncoef], *at = malloc(sizeof(double) * nsq * nsq), *ab = malloc(sizeof(double) * T->nrow * nb);
    double *W = malloc(sizeof(double) * nsq * nr), M[nb * nb], NF[nr * nb], wr[nb], wi[nb], VR[nb * nb], VL[1];
    li *ipiv = malloc(sizeof(li) * nsq);
    /* dgeev's workspace, from a query */
    li lwork = -1, one = 1;
    double wq;
    L->geev("N", "V", &nb, M, &nb, wr, wi, VL, &one, VR, &nb, &wq, &lwork, &info, 1, 1);
    lwork = (li)wq;
    if (lwork < 4 * nb) lwork = 4 * nb;
    double *work = malloc(sizeof(double) * lwork);
    if (!at || !ab || !W || !ipiv || !work) {   /* out of memory: every instance fails, status 3 */
        for (i64 b = 0; b < k; b++) status[b] = 3;
        free(at); free(ab); free(W); free(ipiv); free(work);
        return;
    }
    for (i64 b = 0; b < k; b++) {
        double complex *gamma = gamma_out + 4 * nb * b, *m = m_out + 12 * nb * b;
        double *res = res_out + nb * b;
        unsigned char *ref = refined + nb * b;
        status[b] = 0;
        fill_one(T, xf + 14 * b, xd + 14 * b, chart, 1, N, cf, at, ab);
        /* the action matrix from the blocks (kernels.h): LU of the diagonal blocks of the square
         * block's transpose alone (3 blocks of 88, 12, 3 for the shipped template: 62% of the
         * flops of one LU of 103).  (With the LU of the block itself and dgetrs 'T', the first
         * chart lost the true root in 3.8% of 20 000 noise-free scenes instead of 2.8%, and
         * 0.164% instead of 0.144% of 50 000 after all charts.) */
        status[b] = action_matrix(L, nsq, (li)T->ne, nb, T->nblk, T->blk_off, T->col_pos, T->action_rows, at, ab, W,
                                  NF, ipiv, M);
        if (!status[b]) {
            L->geev("N", "V", &nb, M, &nb, wr, wi, VL, &one, VR, &nb, work, &lwork, &info, 1, 1);
            if (info != 0) status[b] = 2;
        }
        if (status[b]) {
            for (li s = 0; s < nb; s++) {
                for (int c = 0; c < 4; c++) gamma[4 * s + c] = NAN;
                for (int c = 0; c < 12; c++) m[12 * s + c] = NAN;
                res[s] = INFINITY;
                ref[s] = 0;
            }
            continue;
        }
        for (li s = 0; s < nb; s++) {
            /* eigenvector s: column s, or for a complex pair columns (s, s + 1) as re +- i im */
            double complex v[5];
            for (int c = 0; c < 5; c++) {
                i64 row = T->gamma_index[c];
                if (wi[s] == 0.0) v[c] = VR[row + nb * s];
                else if (wi[s] > 0.0) v[c] = VR[row + nb * s] + I * VR[row + nb * (s + 1)];
                else v[c] = VR[row + nb * (s - 1)] - I * VR[row + nb * s];
            }
            for (int c = 0; c < 4; c++) gamma[4 * s + c] = v[c + 1] / v[0];
            int near = 1;
            for (int c = 0; c < 4; c++) {
                double complex g = gamma[4 * s + c];
                near &= fabs(cimag(g)) <= near_real * (1.0 + cabs(g));  /* false for NaN */
            }
            ref[s] = (unsigned char)(near || refine_all);
            refine_root(T, N, gamma + 4 * s, ref[s], steps, m + 12 * s, res + s);
        }
    }
    free(at); free(ab); free(W); free(ipiv); free(work);
}
