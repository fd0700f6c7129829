/* The compiled runtime of any template of the reduced formulation (driver/solvers/kernel.py
 * builds it with the system's C compiler at first use, as driver/fel_kernel.c, and calls it
 * through ctypes; driver/solvers/reduced.py runs its numpy code where no compiler is found).
 *
 * Why by hand: numpy pays per call and per small batched matrix, and the expansion of the
 * generators into the template's coefficients is ~10^3-10^4 products of a few numbers that no
 * library routine does; here one pass per instance does it, calling the LAPACK numpy uses
 * (pointers passed in) for the LU, the solve and the eigenvectors.
 *
 * tpl_solve, per instance, from x (the entries R_(ij) of the pivot solve m_S = R m_W, then x[nx-1]
 * = 1):
 *   1. the generators' coefficients cf[g U + u] = sum of pcoef[p] * x[pidx[p][0]] * ... over the
 *      products p with ptgt[p] = g U + u (the expansion of the generators in y, precomputed by
 *      kernel.py: every choice of one entry of each factor's linear form, collapsed and merged);
 *   2. the template filled from cf (fill = (row, column, coefficient)), its square block E | R in
 *      block upper triangular order (row_pos, col_pos, blk_off, as fel_kernel.c), transposed;
 *   3. LU of each diagonal block, the normal forms of R in B, the action matrix, dgeev;
 *   4. y = the eigenvectors' entries at g_1..g_s over their entry at 1, m at each root, which
 *      roots are near-real (to be polished) and the others' residuals (root_out).
 * polish_points: Gauss-Newton on the generators of X_[u] at m = N g~ (N orthonormal), as
 * driver/solvers/polish.py, and the residual (the largest generator at m / |m| over its sum of
 * |coefficients|).
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../kernels.h"

typedef long long i64;

/* The eigenvectors of the near-real eigenvalues of the nb x nb matrix M (column-major, destroyed)
 * only: balancing, Hessenberg form, its eigenvalues (dhseqr, no Schur vectors), inverse
 * iteration on the Hessenberg matrix for the selected ones (dhsein), back to M's coordinates
 * (dormhr, dgebak).  sel[j] = 1 where eigenvalue j (wr, wi) is near-real (a complex pair: both
 * or neither); its vector is column col[j] of V (a pair: the real and imaginary parts in col[j],
 * col[j] + 1, for the eigenvalue with wi > 0).  Returns the LAPACK info of the first call that
 * failed (0 ok); a vector whose inverse iteration failed has sel[j] = 2. */
static li near_real_vectors(const struct lapack *L, li nb, double *M, double near_real, double *wr, double *wi,
                            double *H, double *V, double *work, li lwork, li *select, li *ifail, int *sel, li *col)
{
    li ilo, ihi, info = 0, one = 1, mm = 0, mcols = 0;
    double scale[nb], tau[nb > 1 ? nb - 1 : 1], VL[1];
    L->gebal("B", &nb, M, &nb, &ilo, &ihi, scale, &info, 1);
    if (info) return info;
    L->gehrd(&nb, &ilo, &ihi, M, &nb, tau, work, &lwork, &info);
    if (info) return info;
    for (li j = 0; j < nb; j++)
        for (li i = 0; i < nb; i++) H[i + nb * j] = i > j + 1 ? 0.0 : M[i + nb * j];
    memcpy(V, H, sizeof(double) * nb * nb);            /* dhseqr destroys its copy */
    L->hseqr("E", "N", &nb, &ilo, &ihi, V, &nb, wr, wi, VL, &one, work, &lwork, &info, 1, 1);
    if (info) return info;
    for (li j = 0; j < nb; j++) {
        double complex w = wr[j] + I * wi[j];
        sel[j] = fabs(wi[j]) <= near_real * (1.0 + cabs(w));
        select[j] = 0;
    }
    for (li j = 0; j < nb; j++) {
        if (!sel[j]) continue;
        if (wi[j] != 0.0) {           /* a pair (j, j + 1): both selected, one column pair */
            sel[j + 1] = 1;
            select[j] = 1;
            col[j] = col[j + 1] = mm;
            mm += 2;
            j++;
        } else {
            select[j] = 1;
            col[j] = mm++;
        }
    }
    if (mm == 0) return 0;
    double wr2[nb], wi2[nb];          /* dhsein may perturb close eigenvalues */
    memcpy(wr2, wr, sizeof wr2);
    memcpy(wi2, wi, sizeof wi2);
    L->hsein("R", "N", "N", select, &nb, H, &nb, wr2, wi2, VL, &one, V, &nb, &mm, &mcols, work, ifail, ifail + nb,
             &info, 1, 1, 1);
    if (info < 0) return info;
    for (li j = 0; j < nb; j++)
        if (select[j] && ifail[nb + col[j]] != 0) { sel[j] = 2; if (wi[j] != 0.0) sel[j + 1] = 2; }
    L->ormhr("L", "N", &nb, &mcols, &ilo, &ihi, M, &nb, tau, V, &nb, work, &lwork, &info, 1, 1);
    if (info) return info;
    L->gebak("B", "R", &nb, &ilo, &ihi, scale, &mcols, V, &nb, &info, 1, 1);
    return info;
}

struct rtables {
    i64 nx;                          /* entries of x per instance, the last one 1 */
    i64 nprod, dmax;                 /* products, factors per product (padded with nx - 1) */
    const i64 *pidx; const double *pcoef; const i64 *ptgt;
    i64 ncoef;                       /* generators x monomials of y */
    i64 nfill; const i64 *fill;      /* (row, column, coefficient index) */
    i64 nrow, nsq, nb, ne, s;        /* rows (= nsq), |E| + |R|, |B|, |E|, unknowns */
    const i64 *action_rows;          /* per b in B: index in B of g_a b, or -1 - index in R */
    const i64 *gamma_index;          /* positions of 1, y_1..y_s in B */
    const i64 *row_pos, *col_pos; i64 nblk; const i64 *blk_off;
    /* the template's equations for the residuals: G generators over the U monomials ymon (U x s) */
    i64 ngen, nymon; const i64 *ymon;
    /* the coordinates m at a root: m[free[t]] = y^vexp[t], m[pivots[q]] = sum_t R_(q,t) y^vexp[t] */
    i64 n, npiv, nw; const i64 *pivots, *free, *vexp;
};

/* y^e for the exponents e (s of them) */
static double complex ypow(const double complex *y, const i64 *e, i64 s)
{
    double complex v = 1.0;
    for (i64 c = 0; c < s; c++)
        for (i64 q = 0; q < e[c]; q++) v *= y[c];
    return v;
}

/* The root j of an instance: its near-real flag, m and, for a root not near-real, the residual of
 * the template's equations (the largest |sum_u cf_(g,u) y^u| / sum_u |cf_(g,u) y^u|). */
static void root_out(const struct rtables *T, const double *xb, const double *cf, const double complex *y,
                     double near_real, i64 refine_all, double complex *m, double *res, unsigned char *ref)
{
    i64 s = T->s, U = T->nymon;
    int near = 1, finite = 1;
    for (i64 c = 0; c < s; c++) {
        near &= fabs(cimag(y[c])) <= near_real * (1.0 + cabs(y[c]));   /* false for NaN */
        finite &= isfinite(creal(y[c])) && isfinite(cimag(y[c]));
    }
    *ref = (unsigned char)((near || refine_all) && finite);
    double complex v[T->nw];
    for (i64 t = 0; t < T->nw; t++) v[t] = ypow(y, T->vexp + s * t, s);
    for (i64 t = 0; t < T->nw; t++) m[T->free[t]] = v[t];
    for (i64 q = 0; q < T->npiv; q++) {
        double complex a = 0;
        for (i64 t = 0; t < T->nw; t++) a += xb[T->nw * q + t] * v[t];
        m[T->pivots[q]] = a;
    }
    *res = INFINITY;
    if (*ref || !finite) return;     /* a refined root is judged after the polishing */
    double complex mon[U];
    for (i64 u = 0; u < U; u++) mon[u] = ypow(y, T->ymon + s * u, s);
    double worst = 0;
    for (i64 g = 0; g < T->ngen; g++) {
        double complex a = 0;
        double b = 1e-300;
        for (i64 u = 0; u < U; u++) {
            double c = cf[U * g + u];
            if (c != 0.0) { a += c * mon[u]; b += fabs(c) * cabs(mon[u]); }
        }
        double r = cabs(a) / b;
        if (!(r <= worst)) worst = r;     /* NaN propagates */
    }
    *res = isfinite(worst) ? worst : INFINITY;
}

/* status: 0 ok, 1 singular template, 2 eig did not converge, 3 out of memory (y NaN then) */
void tpl_solve(i64 k, const double *x, const struct rtables *T, const struct lapack *L, double near_real,
               i64 refine_all, double *cf_out, double complex *y_out, double complex *m_out, double *res_out,
               unsigned char *ref_out, i64 *status)
{
    li nsq = (li)T->nsq, nr = (li)(T->nsq - T->ne), nb = (li)T->nb, info = 0, one = 1;
    i64 s = T->s;
    double *at = malloc(sizeof(double) * nsq * nsq), *ab = malloc(sizeof(double) * nsq * nb);
    double *W = malloc(sizeof(double) * nsq * nr), *M = malloc(sizeof(double) * nb * nb);
    double *NF = malloc(sizeof(double) * nr * nb), *VR = malloc(sizeof(double) * nb * nb);
    double *wr = malloc(sizeof(double) * nb), *wi = malloc(sizeof(double) * nb), VL[1], wq;
    li *ipiv = malloc(sizeof(li) * nsq), lwork = -1;
    L->geev("N", "V", &nb, M, &nb, wr, wi, VL, &one, VR, &nb, &wq, &lwork, &info, 1, 1);
    lwork = (li)wq < 4 * nb ? 4 * nb : (li)wq;
    if (lwork < nb * (nb + 64)) lwork = nb * (nb + 64);    /* enough for dgehrd, dhseqr, dhsein, dormhr */
    double *work = malloc(sizeof(double) * lwork), *H = malloc(sizeof(double) * nb * nb);
    li *select = malloc(sizeof(li) * nb), *ifail = malloc(sizeof(li) * 2 * nb), *col = malloc(sizeof(li) * nb);
    int *sel = malloc(sizeof(int) * nb);
    int oom = !at || !ab || !W || !M || !NF || !VR || !wr || !wi || !ipiv || !work || !H || !select || !ifail
              || !col || !sel;
    for (i64 b = 0; b < k; b++) {
        const double *xb = x + T->nx * b;
        double *cf = cf_out + T->ncoef * b;
        double complex *y = y_out + nb * s * b;
        status[b] = oom ? 3 : 0;
        if (!oom) {
            /* 1. coefficients */
            memset(cf, 0, sizeof(double) * T->ncoef);
            for (i64 p = 0; p < T->nprod; p++) {
                const i64 *f = T->pidx + T->dmax * p;
                double v = T->pcoef[p];
                for (i64 q = 0; q < T->dmax; q++) v *= xb[f[q]];
                cf[T->ptgt[p]] += v;
            }
            /* 2. fill: at = the transposed square block, column-major, permuted; ab = the block
             * over B, row-major, rows permuted */
            memset(at, 0, sizeof(double) * nsq * nsq);
            memset(ab, 0, sizeof(double) * nsq * nb);
            for (i64 e = 0; e < T->nfill; e++) {
                i64 r = T->row_pos[T->fill[3 * e]], c = T->fill[3 * e + 1];
                double v = cf[T->fill[3 * e + 2]];
                if (c < nsq) at[T->col_pos[c] + nsq * r] = v;
                else ab[nb * r + (c - nsq)] = v;
            }
            /* 3. the action matrix (kernels.h: LU of the diagonal blocks, normal forms of R) */
            status[b] = action_matrix(L, nsq, (li)T->ne, nb, T->nblk, T->blk_off, T->col_pos, T->action_rows, at, ab,
                                      W, NF, ipiv, M);
        }
        if (!status[b]) {
            int finite = 1;
            for (li j = 0; j < nb * nb; j++) finite &= isfinite(M[j]);
            if (!finite) status[b] = 1;
            else if (refine_all) {
                L->geev("N", "V", &nb, M, &nb, wr, wi, VL, &one, VR, &nb, work, &lwork, &info, 1, 1);
                if (info != 0) status[b] = 2;
                for (li j = 0; j < nb; j++) { sel[j] = 1; col[j] = wi[j] < 0.0 ? j - 1 : j; }
            } else if (near_real_vectors(L, nb, M, near_real, wr, wi, H, VR, work, lwork, select, ifail, sel, col))
                status[b] = 2;
        }
        for (li j = 0; j < nb; j++) {
            double complex *m = m_out + T->n * (nb * b + j);
            double *res = res_out + nb * b + j;
            unsigned char *ref = ref_out + nb * b + j;
            if (!status[b] && sel[j] == 0) {
                /* 4'. a clearly complex root, not computed: NaN, residual 0 (not judged) */
                for (i64 c = 0; c < s; c++) y[s * j + c] = NAN;
                for (i64 i = 0; i < T->n; i++) m[i] = NAN;
                *res = 0.0;
                *ref = 0;
                continue;
            }
            /* 4. eigenvector j: column col[j], or for a complex pair columns (col[j], col[j] + 1)
             * as re +- i im */
            for (i64 c = 0; c < s; c++) {
                if (status[b] || sel[j] == 2) { y[s * j + c] = NAN; continue; }
                double complex v[2];
                for (int w = 0; w < 2; w++) {
                    i64 row = T->gamma_index[w ? c + 1 : 0];
                    double re = VR[row + nb * col[j]];
                    if (wi[j] == 0.0) v[w] = re;
                    else v[w] = re + (wi[j] > 0.0 ? I : -I) * VR[row + nb * (col[j] + 1)];
                }
                y[s * j + c] = v[1] / v[0];
            }
            root_out(T, xb, cf, y + s * j, near_real, refine_all, m, res, ref);
        }
    }
    free(at); free(ab); free(W); free(M); free(NF); free(VR); free(wr); free(wi); free(ipiv); free(work);
    free(H); free(select); free(ifail); free(col); free(sel);
}

/* The generators of X_[u] in m, for polish_points: term t is coef[t] * m[fac[dmax t]] * ... (the
 * index n meaning the factor 1), of generator owner[t]; scale[g] is g's sum of |coefficients|. */
struct ptables { i64 n, ngen, nterm, dmax; const i64 *fac; const double *coef; const i64 *owner; const double *scale; };

#define DEFINE_POLISH(SUF, S, ABS2, CONJ)                                                             \
/* the generators at m (n + 1 entries, m[n] = 1) and, if D is given, their gradients (ngen x (n+1)) */\
static void eval_##SUF(const struct ptables *T, const S *m, S *f, S *D)                               \
{                                                                                                     \
    i64 n1 = T->n + 1, d = T->dmax;                                                                   \
    for (i64 g = 0; g < T->ngen; g++) f[g] = 0;                                                       \
    if (D) memset(D, 0, sizeof(S) * T->ngen * n1);                                                    \
    for (i64 t = 0; t < T->nterm; t++) {                                                              \
        const i64 *a = T->fac + d * t;                                                                \
        S pre[d + 1], suf = T->coef[t];                                                               \
        pre[0] = 1.0;                                                                                 \
        for (i64 q = 0; q < d; q++) pre[q + 1] = pre[q] * m[a[q]];                                    \
        f[T->owner[t]] += T->coef[t] * pre[d];                                                        \
        if (D) {                                                                                      \
            S *row = D + n1 * T->owner[t];                                                            \
            for (i64 q = d - 1; q >= 0; q--) { row[a[q]] += pre[q] * suf; suf *= m[a[q]]; }           \
        }                                                                                             \
    }                                                                                                 \
}                                                                                                     \
                                                                                                      \
/* H z = r (q x q) by Gaussian elimination with partial pivoting; 0 when a pivot vanishes */          \
static int solve_##SUF(i64 q, S *H, S *r)                                                             \
{                                                                                                     \
    for (i64 c = 0; c < q; c++) {                                                                     \
        i64 p = c;                                                                                    \
        for (i64 i = c + 1; i < q; i++)                                                               \
            if (ABS2(H[q * i + c]) > ABS2(H[q * p + c])) p = i;                                       \
        if (H[q * p + c] == 0) return 0;                                                              \
        if (p != c) {                                                                                 \
            for (i64 j = 0; j < q; j++) { S t = H[q * c + j]; H[q * c + j] = H[q * p + j]; H[q * p + j] = t; }\
            S t = r[c]; r[c] = r[p]; r[p] = t;                                                        \
        }                                                                                             \
        S inv = 1.0 / H[q * c + c];                                                                   \
        for (i64 i = c + 1; i < q; i++) {                                                             \
            S l = H[q * i + c] * inv;                                                                 \
            for (i64 j = c; j < q; j++) H[q * i + j] -= l * H[q * c + j];                             \
            r[i] -= l * r[c];                                                                         \
        }                                                                                             \
    }                                                                                                 \
    for (i64 c = q - 1; c >= 0; c--) {                                                                \
        for (i64 j = c + 1; j < q; j++) r[c] -= H[q * c + j] * r[j];                                  \
        r[c] /= H[q * c + c];                                                                         \
    }                                                                                                 \
    return 1;                                                                                         \
}                                                                                                     \
                                                                                                      \
/* `steps` Gauss-Newton steps in g~ (m = N g~) on the generators and the chart <g0, g~> = 1 (g0 the \
 * start over |start|^2), the normal equations regularized by 1e-14 of their trace, a step that is \
 * not finite not taken, none after a step below 1e-14 of |g~|; then m and the residual */            \
static double polish_##SUF(const struct ptables *T, i64 qv, const double *N, S *m, i64 steps)         \
{                                                                                                     \
    i64 n = T->n, G = T->ngen, n1 = n + 1;                                                            \
    S g[qv], g0[qv], mm[n1], f[G + 1], D[G * n1], J[(G + 1) * qv], H[qv * qv], r[qv];                 \
    double nrm = 0;                                                                                   \
    for (i64 c = 0; c < qv; c++) {                                                                    \
        S v = 0;                                                                                      \
        for (i64 i = 0; i < n; i++) v += N[qv * i + c] * m[i];                                        \
        g[c] = v; nrm += ABS2(v);                                                                     \
    }                                                                                                 \
    for (i64 c = 0; c < qv; c++) g0[c] = CONJ(g[c]) / nrm;                                            \
    for (i64 it = 0; it < steps; it++) {                                                              \
        for (i64 i = 0; i < n; i++) {                                                                 \
            S v = 0;                                                                                  \
            for (i64 c = 0; c < qv; c++) v += N[qv * i + c] * g[c];                                   \
            mm[i] = v;                                                                                \
        }                                                                                             \
        mm[n] = 1.0;                                                                                  \
        eval_##SUF(T, mm, f, D);                                                                      \
        S ch = -1.0;                                                                                  \
        for (i64 c = 0; c < qv; c++) ch += g0[c] * g[c];                                              \
        f[G] = ch;                                                                                    \
        for (i64 e = 0; e < G; e++)                                                                   \
            for (i64 c = 0; c < qv; c++) {                                                            \
                S v = 0;                                                                              \
                for (i64 i = 0; i < n; i++) v += D[n1 * e + i] * N[qv * i + c];                       \
                J[qv * e + c] = v;                                                                    \
            }                                                                                         \
        for (i64 c = 0; c < qv; c++) J[qv * G + c] = g0[c];                                           \
        double tr = 0;                                                                                \
        for (i64 c = 0; c < qv; c++) {                                                                \
            S v = 0;                                                                                  \
            for (i64 e = 0; e <= G; e++) v -= CONJ(J[qv * e + c]) * f[e];                             \
            r[c] = v;                                                                                 \
            for (i64 c2 = 0; c2 < qv; c2++) {                                                         \
                S h = 0;                                                                              \
                for (i64 e = 0; e <= G; e++) h += CONJ(J[qv * e + c]) * J[qv * e + c2];               \
                H[qv * c + c2] = h;                                                                   \
            }                                                                                         \
            tr += creal(H[qv * c + c]);                                                               \
        }                                                                                             \
        for (i64 c = 0; c < qv; c++) H[qv * c + c] += 1e-14 * tr;                                     \
        if (!solve_##SUF(qv, H, r)) continue;                                                         \
        int finite = 1;                                                                               \
        double step = 0, size = 0;                                                                    \
        for (i64 c = 0; c < qv; c++) {                                                                \
            finite &= isfinite(creal(r[c])) && isfinite(cimag(r[c]));                                 \
            step = fmax(step, ABS2(r[c]));                                                            \
            size = fmax(size, ABS2(g[c]));                                                            \
        }                                                                                             \
        if (!finite) continue;                                                                        \
        for (i64 c = 0; c < qv; c++) g[c] += r[c];                                                    \
        if (step <= 1e-28 * size) break;      /* converged: a further step changes nothing */         \
    }                                                                                                 \
    nrm = 0;                                                                                          \
    for (i64 i = 0; i < n; i++) {                                                                     \
        S v = 0;                                                                                      \
        for (i64 c = 0; c < qv; c++) v += N[qv * i + c] * g[c];                                       \
        m[i] = v; nrm += ABS2(v);                                                                     \
    }                                                                                                 \
    nrm = 1.0 / sqrt(nrm);                                                                            \
    for (i64 i = 0; i < n; i++) mm[i] = m[i] * nrm;                                                   \
    mm[n] = 1.0;                                                                                      \
    eval_##SUF(T, mm, f, NULL);                                                                       \
    double worst = 0;                                                                                 \
    for (i64 e = 0; e < G; e++) {                                                                     \
        double a = sqrt(ABS2(f[e])) / T->scale[e];                                                    \
        if (isnan(a)) return INFINITY;                                                                \
        if (a > worst) worst = a;                                                                     \
    }                                                                                                 \
    return isfinite(worst) ? worst : INFINITY;                                                        \
}

DEFINE_POLISH(r, double, ABS2_R, CONJ_R)
DEFINE_POLISH(c, double complex, ABS2_C, CONJ_C)

/* P points m (P x n, in place) with their null-space bases N (P x n x qv, orthonormal columns):
 * `steps` steps each (in real arithmetic where m is real), residuals to res (P) */
void polish_points(i64 P, i64 qv, const struct ptables *T, const double *N, double complex *m, i64 steps,
                   double *res)
{
    i64 n = T->n;
    for (i64 p = 0; p < P; p++) {
        double complex *mp = m + n * p;
        const double *Np = N + n * qv * p;
        int real = 1;
        for (i64 i = 0; i < n; i++) real &= cimag(mp[i]) == 0.0;
        if (real) {
            double mr[n];
            for (i64 i = 0; i < n; i++) mr[i] = creal(mp[i]);
            res[p] = polish_r(T, qv, Np, mr, steps);
            for (i64 i = 0; i < n; i++) mp[i] = mr[i];
        } else
            res[p] = polish_c(T, qv, Np, mp, steps);
    }
}
