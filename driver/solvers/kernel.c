/* The compiled runtime of any template of the reduced formulation (driver/solvers/kernel.py
 * builds it with the system's C compiler at first use, as driver/fel_kernel.c, and calls it
 * through ctypes; driver/solvers/reduced.py runs its numpy code where no compiler is found).
 *
 * Why by hand: numpy pays per call and per small batched matrix, and the expansion of the
 * generators into the template's coefficients is ~10^3-10^4 products of a few numbers that no
 * library routine does; here one pass per instance does it, calling the LAPACK numpy uses
 * (pointers passed in) where a call does enough work to pay for itself (one gemm, dgebal's
 * permutations, dgehrd, dgeev) and doing the small blocks' LU, the balancing's scaling, the
 * Hessenberg matrix's eigenvalues (dhseqr only where that iteration does not converge) and the
 * eigenvectors by hand.
 *
 * tpl_solve, per instance, from x (the entries R_(ij) of the pivot solve m_S = R m_W, then x[nx-1]
 * = 1):
 *   1. the generators' coefficients cf[g U + u] = sum of pcoef[p] * x[f_0] * ... * x[f_last] over
 *      the products p of coefficient g U + u (the expansion of the generators in y, precomputed by
 *      kernel.py: every choice of one entry of each factor's linear form, collapsed and merged),
 *      the products of all factors but the last once per distinct prefix;
 *   2. the template filled from cf (fill = (row, column, coefficient)), its square block E | R in
 *      block upper triangular order (row_pos, col_pos, blk_off, as fel_kernel.c), transposed;
 *   3. LU of each diagonal block, the normal forms of R in B, the action matrix
 *      (block_action_matrix), its near-real eigenvalues' eigenvectors (near_real_vectors: from
 *      the action matrix's chains, chain_vector; all of them by dgeev with refine_all);
 *   4. y = the eigenvectors' entries at g_1..g_s over their entry at 1, m at each root, which
 *      roots are near-real (to be polished) and the others' residuals (root_out); every root, or
 *      in the compact output the roots computed only (not the clearly complex ones).
 * polish_points: Gauss-Newton on the generators of X_[u] at m = N g~ (N orthonormal), as
 * driver/solvers/polish.py, and the residual (the largest generator at m / |m| over its sum of
 * |coefficients|).  finish_points: F, the parameters and f of the real points, as
 * driver/solvers/recover.py.
 */
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../kernels.h"

typedef long long i64;

/* The eigenvalue stage by hand where LAPACK pays per call more than the work (|B| is 8-76): the
 * scaling, the eigenvalues of the Hessenberg matrix and the inverse iteration below; the
 * permutations that isolate eigenvalues (dgebal's job "P") and the Hessenberg form (dgehrd: a
 * reduction by hand had twice its backward error on lambda+E+lambda's action matrices, 1.6e-15
 * against 7e-16, and missed more roots) by LAPACK.
 *
 * scale: D^-1 M D on the rows and columns lo..hi - 1 (0-based, the block dgebal's permutations
 * leave), D a diagonal of powers of 2 chosen row by row until no step reduces the sum of the row's
 * and the column's 2-norms in the block by 5 % (the criterion of dgebal's scaling since LAPACK
 * 3.5; the 1-norms of the original Parlett-Reinsch balancing missed more roots of lambda+E+lambda).
 * d receives D (1 outside the block). */
static void scale(li n, li lo, li hi, double *M, double *d)
{
    for (li i = 0; i < n; i++) d[i] = 1.0;
    for (int sweep = 0, again = 1; again && sweep < 100; sweep++) {
        again = 0;
        for (li i = lo; i < hi; i++) {
            double c = 0.0, r = 0.0;
            for (li j = lo; j < hi; j++) { c += M[j + n * i] * M[j + n * i]; r += M[i + n * j] * M[i + n * j]; }
            c = sqrt(c);
            r = sqrt(r);
            if (c == 0.0 || r == 0.0) continue;
            double f = 1.0, s = c + r;
            while (c < r / 2.0 && f < 0x1p400) { f *= 2.0; c *= 2.0; r /= 2.0; }
            while (c / 2.0 >= r && f > 0x1p-400) { f /= 2.0; c /= 2.0; r *= 2.0; }
            if (c + r >= 0.95 * s) continue;
            again = 1;
            d[i] *= f;
            double g = 1.0 / f;                   /* exact: f is a power of 2 */
            for (li j = 0; j < n; j++) { M[i + n * j] *= g; M[j + n * i] *= f; }
        }
    }
}

/* The eigenvalues of the 2 x 2 block [a b; c d] as dlanv2 computes them (a real pair with its
 * smaller one by the product of the two, a complex pair (wr, +-wi) with wi[0] > 0, nearly equal
 * real ones decided by a rotation to standard form). */
static void eigenvalues2(double a, double b, double c, double d, double *wr, double *wi)
{
    const double eps = 0x1p-52;
    wi[0] = wi[1] = 0.0;
    if (c == 0.0 || b == 0.0) { wr[0] = a; wr[1] = d; return; }
    if (a - d == 0.0 && (b > 0.0) != (c > 0.0)) {
        wr[0] = wr[1] = a; wi[0] = sqrt(fabs(b)) * sqrt(fabs(c)); wi[1] = -wi[0];
        return;
    }
    double p = 0.5 * (a - d), bcmax = fmax(fabs(b), fabs(c));
    double bcmis = fmin(fabs(b), fabs(c)) * copysign(1.0, b) * copysign(1.0, c);
    double sc = fmax(fabs(p), bcmax), z = p / sc * p + bcmax / sc * bcmis;
    if (z >= 4.0 * eps) {                                  /* real, distinct */
        z = p + copysign(sqrt(sc) * sqrt(z), p);
        wr[0] = d + z;
        wr[1] = d - bcmax / z * bcmis;
        return;
    }
    /* complex or nearly equal real: the rotation that makes the diagonal equal */
    double sigma = b + c, tau = hypot(sigma, 2.0 * p);
    double cs = sqrt(0.5 * (1.0 + fabs(sigma) / tau)), sn = -(p / (tau * cs)) * copysign(1.0, sigma);
    double aa = a * cs + b * sn, bb = -a * sn + b * cs, cc = c * cs + d * sn, dd = -c * sn + d * cs;
    a = aa * cs + cc * sn; b = bb * cs + dd * sn; c = -aa * sn + cc * cs; d = -bb * sn + dd * cs;
    double t = 0.5 * (a + d);
    a = d = t;
    if (c != 0.0 && b != 0.0 && (b > 0.0) != (c > 0.0)) {
        wr[0] = wr[1] = a; wi[0] = sqrt(fabs(b)) * sqrt(fabs(c)); wi[1] = -wi[0];
        return;
    }
    if (c != 0.0 && b != 0.0) {                          /* real after all: split it */
        double sab = sqrt(fabs(b)), sac = sqrt(fabs(c));
        p = copysign(sab * sac, c);
        wr[0] = a + p; wr[1] = d - p;
        return;
    }
    wr[0] = a; wr[1] = d;
}

/* The eigenvalues of the Hessenberg block lo..hi - 1 of H (column-major, n x n, destroyed) by
 * the double-shift QR iteration of LAPACK's dlahqr on the active block only (no Schur form: only
 * the eigenvalues are wanted): its deflation test (Ahues and Tisseur), its shifts (the trailing
 * 2 x 2 block's eigenvalues, the one nearer its last diagonal entry twice where both are real),
 * its exceptional shifts at iterations 10 and 20, 3 x 3 reflectors chasing the bulge; the
 * eigenvalues outside the block are H's diagonal there.  A complex pair sits at (j, j + 1) with
 * wi[j] > 0, as dhseqr's.  By hand because dhseqr's per-call set-up is most of its time for the
 * kernel's matrices.  Returns 0, or 1 where an eigenvalue took more than 30 iterations (the caller
 * then asks dhseqr). */
static int hessenberg_eigenvalues(li n, li lo, li hi, double *H, double *wr, double *wi)
{
#define h(i, j) H[(i) + n * (j)]
    const double eps = 0x1p-52, tiny = 0x1p-1000;
    for (li i = 0; i < n; i++)
        if (i < lo || i >= hi) { wr[i] = h(i, i); wi[i] = 0.0; }
    li e = hi - 1;                  /* the last row not yet deflated */
    int its = 0;
    while (e >= lo) {
        li l = e;                   /* the first row of the unreduced block ending at e */
        for (; l > lo; l--) {
            double sub = fabs(h(l, l - 1));
            if (sub <= tiny) break;
            double s = fabs(h(l - 1, l - 1)) + fabs(h(l, l));
            if (s == 0.0) {
                if (l - 2 >= lo) s += fabs(h(l - 1, l - 2));
                if (l + 1 < hi) s += fabs(h(l + 1, l));
            }
            if (sub > eps * s) continue;
            double up = fabs(h(l - 1, l)), dd = fabs(h(l - 1, l - 1) - h(l, l)), dg = fabs(h(l, l));
            double ab = fmax(sub, up), ba = fmin(sub, up), aa = fmax(dg, dd), bb = fmin(dg, dd), t = aa + ab;
            if (ba * (ab / t) <= fmax(tiny, eps * (bb * (aa / t)))) break;
        }
        if (l > lo) h(l, l - 1) = 0.0;
        if (l == e) {               /* one eigenvalue deflated */
            wr[e] = h(e, e); wi[e] = 0.0;
            e--; its = 0;
            continue;
        }
        if (l == e - 1) {           /* a 2 x 2 block */
            eigenvalues2(h(e - 1, e - 1), h(e - 1, e), h(e, e - 1), h(e, e), wr + e - 1, wi + e - 1);
            e -= 2; its = 0;
            continue;
        }
        if (its == 30) return 1;
        double h11, h12, h21, h22;
        if (its == 10) {
            double s = fabs(h(l + 1, l)) + fabs(h(l + 2, l + 1));
            h11 = 0.75 * s + h(l, l); h12 = -0.4375 * s; h21 = s; h22 = h11;
        } else if (its == 20) {
            double s = fabs(h(e, e - 1)) + fabs(h(e - 1, e - 2));
            h11 = 0.75 * s + h(e, e); h12 = -0.4375 * s; h21 = s; h22 = h11;
        } else {
            h11 = h(e - 1, e - 1); h21 = h(e, e - 1); h12 = h(e - 1, e); h22 = h(e, e);
        }
        its++;
        /* the shifts: the 2 x 2 block's eigenvalues */
        double rt1r = 0.0, rt1i = 0.0, rt2r = 0.0, rt2i = 0.0, s = fabs(h11) + fabs(h12) + fabs(h21) + fabs(h22);
        if (s != 0.0) {
            h11 /= s; h21 /= s; h12 /= s; h22 /= s;
            double tr = 0.5 * (h11 + h22), det = (h11 - tr) * (h22 - tr) - h12 * h21, rtdisc = sqrt(fabs(det));
            if (det >= 0.0) {
                rt1r = rt2r = tr * s; rt1i = rtdisc * s; rt2i = -rt1i;
            } else {
                rt1r = tr + rtdisc; rt2r = tr - rtdisc;
                rt1r = rt2r = (fabs(rt1r - h22) <= fabs(rt2r - h22) ? rt1r : rt2r) * s;
            }
        }
        /* the bulge's first column v, started at the last m where h(m, m - 1) is negligible for it */
        li m = e - 2;
        double v[3];
        for (; m >= l; m--) {
            double h21s = h(m + 1, m);
            s = fabs(h(m, m) - rt2r) + fabs(rt2i) + fabs(h21s);
            h21s /= s;
            v[0] = h21s * h(m, m + 1) + (h(m, m) - rt1r) * ((h(m, m) - rt2r) / s) - rt1i * (rt2i / s);
            v[1] = h21s * (h(m, m) + h(m + 1, m + 1) - rt1r - rt2r);
            v[2] = h21s * h(m + 2, m + 1);
            s = fabs(v[0]) + fabs(v[1]) + fabs(v[2]);
            v[0] /= s; v[1] /= s; v[2] /= s;
            if (m == l) break;
            double h00 = fabs(h(m, m - 1)) * (fabs(v[1]) + fabs(v[2]));
            double h01 = fabs(v[0]) * (fabs(h(m - 1, m - 1)) + fabs(h(m, m)) + fabs(h(m + 1, m + 1)));
            if (h00 <= eps * h01) break;
        }
        /* the bulge chased down by reflectors of 3 (2 at the last row), dlarfg's */
        for (li k = m; k < e; k++) {
            li nr = e - k + 1 < 3 ? e - k + 1 : 3;
            if (k > m)
                for (li q = 0; q < nr; q++) v[q] = h(k + q, k - 1);
            /* v is scaled to entries of order 1 here: no hypot (it took a fifth of the kernel's time) */
            double alpha = v[0], xn = v[1] * v[1] + (nr == 3 ? v[2] * v[2] : 0.0), t1 = 0.0;
            if (xn != 0.0) {
                double beta = -copysign(sqrt(alpha * alpha + xn), alpha);
                t1 = (beta - alpha) / beta;
                double f = 1.0 / (alpha - beta);
                v[1] *= f;
                if (nr == 3) v[2] *= f;
                alpha = beta;
            }
            if (k > m) {
                h(k, k - 1) = alpha; h(k + 1, k - 1) = 0.0;
                if (k < e - 1) h(k + 2, k - 1) = 0.0;
            } else if (m > l)
                h(k, k - 1) *= 1.0 - t1;
            if (t1 == 0.0) continue;
            double v2 = v[1], t2 = t1 * v2;
            if (nr == 3) {
                double v3 = v[2], t3 = t1 * v3;
                for (li j = k; j <= e; j++) {
                    double sum = h(k, j) + v2 * h(k + 1, j) + v3 * h(k + 2, j);
                    h(k, j) -= sum * t1; h(k + 1, j) -= sum * t2; h(k + 2, j) -= sum * t3;
                }
                li top = e < k + 3 ? e : k + 3;
                for (li j = l; j <= top; j++) {
                    double sum = h(j, k) + v2 * h(j, k + 1) + v3 * h(j, k + 2);
                    h(j, k) -= sum * t1; h(j, k + 1) -= sum * t2; h(j, k + 2) -= sum * t3;
                }
            } else {
                for (li j = k; j <= e; j++) {
                    double sum = h(k, j) + v2 * h(k + 1, j);
                    h(k, j) -= sum * t1; h(k + 1, j) -= sum * t2;
                }
                for (li j = l; j <= e; j++) {
                    double sum = h(j, k) + v2 * h(j, k + 1);
                    h(j, k) -= sum * t1; h(j, k + 1) -= sum * t2;
                }
            }
        }
    }
    return 0;
#undef h
}

/* hessenberg_eigenvalues for the tests: the eigenvalues of the upper Hessenberg matrix H (n x n,
 * column-major, destroyed); returns its status */
i64 tpl_hessenberg_eigenvalues(i64 n, double *H, double *wr, double *wi)
{
    return hessenberg_eigenvalues((li)n, 0, (li)n, H, wr, wi);
}

/* inverse_iteration_r / _c: an eigenvector x of the Hessenberg matrix H for the eigenvalue w (real
 * or complex) by (H - w I)^-1 from the vector of ones (LU with partial pivoting along the
 * subdiagonal, a vanishing pivot replaced by eps3, as dlaein): one step where it grows x enough
 * for a residual below 1e-10 |H| (hn its largest entry), else a second.  Returns 0 where x is not
 * finite. */
#define DEFINE_INVIT(SUF, S, ABS1)                                                                    \
static int inverse_iteration_##SUF(li n, const double *H, double hn, S w, double eps3, S *x)                     \
{                                                                                                     \
    S U[n * n], l[n];                                                                                 \
    unsigned char swap[n];                                                                            \
    for (li j = 0; j < n; j++) {                                                                      \
        li top = j + 2 < n ? j + 2 : n;                                                               \
        for (li i = 0; i < top; i++) U[i + n * j] = H[i + n * j];                                     \
        U[j + n * j] -= w;                                                                            \
    }                                                                                                 \
    for (li k = 0; k + 1 < n; k++) {            /* eliminate U[k+1, k] */                             \
        S *a = U + k, *b = U + k + 1;                                                                 \
        swap[k] = ABS1(b[n * k]) > ABS1(a[n * k]);                                                    \
        if (swap[k]) {                                                                                \
            for (li j = k; j < n; j++) { S t = a[n * j]; a[n * j] = b[n * j]; b[n * j] = t; }         \
        }                                                                                             \
        if (a[n * k] == 0.0) a[n * k] = eps3;                                                         \
        l[k] = b[n * k] / a[n * k];                                                                   \
        for (li j = k + 1; j < n; j++) b[n * j] -= l[k] * a[n * j];                                   \
    }                                                                                                 \
    if (U[n * n - 1] == 0.0) U[n * n - 1] = eps3;                                                     \
    for (li i = 0; i < n; i++) x[i] = 1.0;                                                            \
    for (int it = 0; it < 2; it++) {                                                                  \
        if (it)                       /* L^-1 x (the first step solves U x = 1 alone) */              \
            for (li k = 0; k + 1 < n; k++) {                                                          \
                if (swap[k]) { S t = x[k]; x[k] = x[k + 1]; x[k + 1] = t; }                           \
                x[k + 1] -= l[k] * x[k];                                                              \
            }                                                                                         \
        for (li i = n - 1; i >= 0; i--) {     /* U x = x by columns */                                \
            x[i] /= U[i + n * i];                                                                     \
            S v = x[i];                                                                               \
            const S *u = U + n * i;                                                                   \
            for (li r = 0; r < i; r++) x[r] -= u[r] * v;                                              \
        }                                                                                             \
        double big = 0.0;                                                                             \
        for (li i = 0; i < n; i++) big = fmax(big, ABS1(x[i]));                                       \
        if (!(big > 0.0) || !isfinite(big)) return 0;                                                 \
        for (li i = 0; i < n; i++) x[i] /= big;                                                       \
        if (big * hn >= 1e10 * n) break;  /* residual |(H - w I) x| <~ n / big: small enough */        \
    }                                                                                                 \
    return 1;                                                                                         \
}
#define ABS1_R(x) fabs(x)
#define ABS1_C(x) (fabs(creal(x)) + fabs(cimag(x)))
DEFINE_INVIT(r, double, ABS1_R)
DEFINE_INVIT(c, double complex, ABS1_C)

/* The action matrix's rows g_a b = b' (b' in B) make chains b, g_a b, g_a^2 b, ... that end in a
 * normal-form row: an eigenvector v for the eigenvalue w has v_b' = w v_b along each chain, so it is
 * v_c = w^pos[c] h_chain[c], h a null vector of the nc x nc matrix polynomial
 * P(w)[q][q'] = sum over c in chain q' of NF[end row of q][c] w^pos[c] - [q = q'] w^(len_q + 1),
 * nc the number of chains (|R|' normal-form rows in use): a few dozen flops per root in place of an
 * inverse iteration on the Hessenberg matrix and its back-transformation. */
struct chains { li nc, top; li *chn, *pos, *row, *last; };

/* chains of action_rows (per b: the index in B of g_a b, or -1 - its row of NF); 0 if they do
 * not cover B once each (then the caller uses inverse iteration) */
static int make_chains(li nb, const long long *action_rows, struct chains *C)
{
    unsigned char hit[nb];
    memset(hit, 0, nb);
    C->nc = 0; C->top = 0;
    for (li j = 0; j < nb; j++) {
        if (action_rows[j] >= nb) return 0;
        if (action_rows[j] >= 0) { if (hit[action_rows[j]]++) return 0; }
    }
    for (li j = 0; j < nb; j++) C->chn[j] = -1;
    for (li h = 0; h < nb; h++) {
        if (hit[h]) continue;
        li q = C->nc++, c = h, k = 0;
        for (;;) {
            if (C->chn[c] >= 0) return 0;
            C->chn[c] = q; C->pos[c] = k;
            if (action_rows[c] < 0) break;
            c = (li)action_rows[c]; k++;
        }
        C->row[q] = (li)(-1 - action_rows[c]);
        C->last[q] = k;
        if (k + 1 > C->top) C->top = k + 1;
    }
    for (li j = 0; j < nb; j++) if (C->chn[j] < 0) return 0;
    return 1;
}

/* v (nb entries) for the eigenvalue w from the chains: Gaussian elimination with complete pivoting
 * on P(w), the last pivot taken as zero; 0 where v is not finite */
#define DEFINE_CHAIN(SUF, S, ABS1)                                                                    \
static int chain_vector_##SUF(li nb, const struct chains *C, const double *NF, S w, S *v)                    \
{                                                                                                     \
    li nc = C->nc;                                                                                    \
    S P[nc * nc], wp[C->top + 1], h[nc];                                                             \
    li rp[nc], cp[nc];                                                                                \
    wp[0] = 1.0;                                                                                      \
    for (li k = 1; k <= C->top; k++) wp[k] = wp[k - 1] * w;                                           \
    for (li i = 0; i < nc * nc; i++) P[i] = 0.0;                                                      \
    for (li q = 0; q < nc; q++) {                                                                     \
        const double *nf = NF + nb * C->row[q];                                                       \
        for (li c = 0; c < nb; c++) P[nc * q + C->chn[c]] += nf[c] * wp[C->pos[c]];                   \
        P[nc * q + q] -= wp[C->last[q] + 1];                                                          \
    }                                                                                                 \
    for (li i = 0; i < nc; i++) { rp[i] = i; cp[i] = i; }                                             \
    for (li k = 0; k + 1 < nc; k++) {                                                                 \
        li bi = k, bj = k;                                                                            \
        double big = -1.0;                                                                            \
        for (li i = k; i < nc; i++)                                                                   \
            for (li j = k; j < nc; j++)                                                               \
                if (ABS1(P[nc * rp[i] + cp[j]]) > big) { big = ABS1(P[nc * rp[i] + cp[j]]); bi = i; bj = j; } \
        if (!(big > 0.0)) return 0;                                                                   \
        li t = rp[k]; rp[k] = rp[bi]; rp[bi] = t;                                                     \
        t = cp[k]; cp[k] = cp[bj]; cp[bj] = t;                                                        \
        S *pr = P + nc * rp[k], d = 1.0 / pr[cp[k]];                                                  \
        for (li i = k + 1; i < nc; i++) {                                                             \
            S *ri = P + nc * rp[i], l = ri[cp[k]] * d;                                                \
            if (l != 0.0)                                                                             \
                for (li j = k + 1; j < nc; j++) ri[cp[j]] -= l * pr[cp[j]];                           \
        }                                                                                             \
    }                                                                                                 \
    h[cp[nc - 1]] = 1.0;                                                                              \
    for (li k = nc - 2; k >= 0; k--) {                                                                \
        const S *pr = P + nc * rp[k];                                                                 \
        S a = 0.0;                                                                                    \
        for (li j = k + 1; j < nc; j++) a += pr[cp[j]] * h[cp[j]];                                    \
        h[cp[k]] = -a / pr[cp[k]];                                                                    \
    }                                                                                                 \
    double big = 0.0;                                                                                 \
    for (li c = 0; c < nb; c++) { v[c] = wp[C->pos[c]] * h[C->chn[c]]; big = fmax(big, ABS1(v[c])); } \
    if (!(big > 0.0) || !isfinite(big)) return 0;                                                     \
    for (li c = 0; c < nb; c++) v[c] /= big;                                                          \
    return 1;                                                                                         \
}
DEFINE_CHAIN(r, double, ABS1_R)
DEFINE_CHAIN(c, double complex, ABS1_C)

/* The eigenvectors of the near-real eigenvalues of the nb x nb matrix M (column-major, destroyed)
 * only: balancing, Hessenberg form, its eigenvalues (hessenberg_eigenvalues, no Schur vectors), then
 * for the selected ones the chains' vector (C, from the normal forms NF; chain_vector) or, where
 * there are no chains or that vector is not finite, inverse iteration on the Hessenberg matrix and
 * back to M's coordinates.  (On 2000 scenes each of four problems the chains' vectors, polished,
 * converged as often, and unpolished were as close to the polished roots.)  sel[j] = 1
 * where eigenvalue j (wr, wi) is near-real (a complex pair: both or neither); its vector is column
 * col[j] of V (a pair: the real and imaginary parts in col[j], col[j] + 1, for the eigenvalue with
 * wi > 0).  Returns 0, or dhseqr's info where the iteration by hand did not converge and dhseqr
 * failed too; a vector whose inverse iteration failed has sel[j] = 2. */
static li near_real_vectors(const struct lapack *L, li nb, double *M, double near_real, double *wr, double *wi,
                            double *H, double *V, double *work, li lwork, int *sel, li *col,
                            const struct chains *C, const double *NF)
{
    li ilo = 1, ihi = nb, info = 0, one = 1, mm = 0;
    double perm[nb], d[nb], tau[nb], VL[1], hn = 0.0;
    L->gebal("P", &nb, M, &nb, &ilo, &ihi, perm, &info, 1);
    if (info) return info;
    scale(nb, ilo - 1, ihi, M, d);
    L->gehrd(&nb, &ilo, &ihi, M, &nb, tau, work, &lwork, &info);
    if (info) return info;
    for (li j = 0; j < nb; j++)
        for (li i = 0; i < nb; i++) {
            H[i + nb * j] = i > j + 1 ? 0.0 : M[i + nb * j];
            hn = fmax(hn, fabs(H[i + nb * j]));
        }
    memcpy(V, H, sizeof(double) * nb * nb);            /* both destroy their copy */
    if (hessenberg_eigenvalues(nb, ilo - 1, ihi, V, wr, wi)) {
        memcpy(V, H, sizeof(double) * nb * nb);
        L->hseqr("E", "N", &nb, &ilo, &ihi, V, &nb, wr, wi, VL, &one, work, &lwork, &info, 1, 1);
        if (info) return info;
    }
    for (li j = 0; j < nb; j++) {
        double complex w = wr[j] + I * wi[j];
        sel[j] = fabs(wi[j]) <= near_real * (1.0 + cabs(w));
    }
    double complex x[nb];
    double eps3 = hn > 0.0 ? hn * 0x1p-52 : 0x1p-1000;
    for (li j = 0; j < nb; j++) {
        if (!sel[j]) continue;
        int pair = wi[j] != 0.0;   /* (j, j + 1): both selected, one column pair, wi[j] > 0 */
        if (pair) sel[j + 1] = 1;
        col[j] = mm;
        if (pair) col[j + 1] = mm;
        if (C && (pair ? chain_vector_c(nb, C, NF, wr[j] + I * wi[j], x) : chain_vector_r(nb, C, NF, wr[j], V + nb * mm))) {
            if (pair)   /* in M's own coordinates: no back-transformation */
                for (li i = 0; i < nb; i++) { V[i + nb * mm] = creal(x[i]); V[i + nb * (mm + 1)] = cimag(x[i]); }
            mm += pair ? 2 : 1;
            if (pair) j++;
            continue;
        }
        int ok;
        if (pair) ok = inverse_iteration_c(nb, H, hn, wr[j] + I * wi[j], eps3, x);
        else ok = inverse_iteration_r(nb, H, hn, wr[j], eps3, V + nb * mm);
        if (!ok) {
            sel[j] = 2;
            if (pair) sel[j + 1] = 2;
        } else if (pair) {
            for (li i = 0; i < nb; i++) { V[i + nb * mm] = creal(x[i]); V[i + nb * (mm + 1)] = cimag(x[i]); }
        }
        for (int part = 0; ok && part <= pair; part++) {   /* Q then D, on each real column */
            double *z = V + nb * (mm + part);
            for (li k = nb - 3; k >= 0; k--) {     /* the reflectors in reverse order */
                if (tau[k] == 0.0) continue;
                const double *v = M + (k + 1) + nb * k;
                double dot = z[k + 1];
                for (li i = 1; i < ihi - k - 1; i++) dot += v[i] * z[k + 1 + i];
                dot *= tau[k];
                z[k + 1] -= dot;
                for (li i = 1; i < ihi - k - 1; i++) z[k + 1 + i] -= dot * v[i];
            }
            for (li i = 0; i < nb; i++) z[i] *= d[i];
        }
        li nv = pair ? 2 : 1;
        if (ok) L->gebak("P", "R", &nb, &ilo, &ihi, perm, &nv, V + nb * mm, &nb, &info, 1, 1);
        if (info) return info;
        mm += nv;
        if (pair) j++;
    }
    return info;
}

/* The action matrix from the filled blocks, as kernels.h's action_matrix (same inputs, same
 * result), with the LU of the diagonal blocks and the block forward substitution by hand: the
 * blocks are small (f+E+lambda greedy: 15 of sizes 1-12), where a LAPACK call per block and a
 * gemm per pair of blocks cost more than their flops.  Partial pivoting within each block. */
static int block_action_matrix(const struct lapack *L, li nsq, li ne, li nb, long long nblk, const long long *blk_off,
                               const long long *col_pos, const long long *action_rows, double *at, double *ab,
                               double *W, double *NF, li *ipiv, double *M)
{
    li nr = nsq - ne;
    double minus1 = -1.0, zero = 0.0;
    for (long long q = 0; q < nblk; q++) {        /* LU of block q of the transpose, in place */
        li o = (li)blk_off[q], n = (li)(blk_off[q + 1] - blk_off[q]);
        for (li c = o; c < o + n; c++) {
            li piv = c;
            double big = fabs(at[c + nsq * c]);
            for (li r = c + 1; r < o + n; r++)
                if (fabs(at[r + nsq * c]) > big) { big = fabs(at[r + nsq * c]); piv = r; }
            ipiv[c] = piv;
            if (big == 0.0) return 1;
            if (piv != c)
                for (li j = o; j < o + n; j++) { double t = at[c + nsq * j]; at[c + nsq * j] = at[piv + nsq * j]; at[piv + nsq * j] = t; }
            double inv = 1.0 / at[c + nsq * c];
            for (li r = c + 1; r < o + n; r++) at[r + nsq * c] *= inv;
            for (li j = c + 1; j < o + n; j++) {
                double u = at[c + nsq * j];
                if (u != 0.0)
                    for (li r = c + 1; r < o + n; r++) at[r + nsq * j] -= at[r + nsq * c] * u;
            }
        }
    }
    memset(W, 0, sizeof(double) * nsq * nr);
    for (li j = 0; j < nr; j++) {
        /* column j of W: the unit vector at col_pos[ne + j] through the block lower triangular
         * transpose, column by column (the blocks before the one holding the 1 stay zero) */
        double *w = W + nsq * j;
        li one_at = (li)col_pos[ne + j];
        w[one_at] = 1.0;
        for (long long q = 0; q < nblk; q++) {
            li o = (li)blk_off[q], e = (li)blk_off[q + 1];
            if (e <= one_at) continue;
            for (li c = o; c < e; c++)             /* the row swaps, then L (unit), then U */
                if (ipiv[c] != c) { double t = w[c]; w[c] = w[ipiv[c]]; w[ipiv[c]] = t; }
            for (li c = o; c < e; c++) {
                double v = w[c];
                if (v != 0.0)
                    for (li r = c + 1; r < e; r++) w[r] -= at[r + nsq * c] * v;
            }
            for (li c = e - 1; c >= o; c--) {
                double v = (w[c] /= at[c + nsq * c]);
                if (v != 0.0)
                    for (li r = o; r < c; r++) w[r] -= at[r + nsq * c] * v;
            }
            for (li c = o; c < e; c++) {           /* the final part times the blocks below it */
                double v = w[c];
                if (v != 0.0)
                    for (li r = e; r < nsq; r++) w[r] -= at[r + nsq * c] * v;
            }
        }
    }
    L->gemm("N", "N", &nb, &nr, &nsq, &minus1, ab, &nb, W, &nsq, &zero, NF, &nb, 1, 1);
    memset(M, 0, sizeof(double) * nb * nb);
    for (li j = 0; j < nb; j++) {
        long long t = action_rows[j];
        if (t >= 0) M[j + nb * t] = 1.0;
        else
            for (li c = 0; c < nb; c++) M[j + nb * c] = NF[nb * (-1 - t) + c];
    }
    return 0;
}

struct rtables {
    i64 nx;                          /* entries of x per instance, the last one 1 */
    /* products, factors per product (padded with nx - 1): the first ones as one of the npre
     * distinct prefixes of dpre factors (pre), then the last one (plast); by coefficient, those
     * of coefficient t at toff[t] .. toff[t + 1] - 1 */
    i64 nprod, npre, dpre; const i64 *pre, *ppre, *plast; const double *pcoef; const i64 *toff;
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
    i64 chains;                      /* 0: inverse iteration for every eigenvector (the tests) */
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

/* The data of tpl_solve from the data matrices C (k x n per instance, row-major), as
 * driver/solvers/reduced.py's linear_forms and pencil_forms: the pivot block C_S inverted
 * (Gauss-Jordan with partial pivoting), its condition number in the 1-norm checked, R = -C_S^-1 C_W;
 * for the pencil formulation also the relation's c, d (sums of products of linear-form entries),
 * the centre z* and direction of its lines, and every coordinate's form in the monomials W.
 * ok[b] = 0 where C is not finite, C_S or the pencil's 2 x 2 system is singular for the solver. */
struct ftables {
    i64 n, k, nw, np, nv;            /* coordinates, conditions (pivots), free, parameters, |v| = nw + np + 1 */
    const i64 *pivots, *free;
    i64 pencil, nW;                  /* the pencil formulation, |W| */
    i64 nrel, drel; const i64 *rel_idx; const double *rel_coef; const i64 *rel_tgt;  /* into L (n + np + 1) x nv; c0..c2, d0..d2 */
    i64 nvmap; const i64 *vmap;      /* (v-variable, W-variable, kind of (1, z*_1, z*_2, beta_1, beta_2, alpha_1, alpha_2)) */
    double pivot_cond, pencil_cond;
};

void tpl_forms(i64 nbatch, const double *Cm, const struct ftables *T, double *x_out, unsigned char *ok)
{
    i64 n = T->n, k = T->k, nw = T->nw, nv = T->nv, ne = n + T->np + 1;
    i64 nx = T->pencil ? n * T->nW + 1 : k * nw + 1;
    for (i64 b = 0; b < nbatch; b++) {
        const double *C = Cm + k * n * b;
        double *x = x_out + nx * b;
        double A[k * k], inv[k * k], L[ne * nv];
        int good = 1;
        for (i64 i = 0; i < k * n; i++) good &= isfinite(C[i]);
        ok[b] = 0;
        if (!good) continue;
        for (i64 i = 0; i < k; i++)
            for (i64 j = 0; j < k; j++) { A[i + k * j] = C[n * i + T->pivots[j]]; inv[i + k * j] = i == j; }
        double anorm = 0.0, inorm = 0.0;
        for (i64 j = 0; j < k; j++) {
            double c = 0.0;
            for (i64 i = 0; i < k; i++) c += fabs(A[i + k * j]);
            anorm = fmax(anorm, c);
        }
        /* Gauss-Jordan with partial pivoting on [A | I] (column-major): inv = A^-1 */
        for (i64 c = 0; c < k && good; c++) {
            i64 piv = c;
            for (i64 r = c + 1; r < k; r++) if (fabs(A[r + k * c]) > fabs(A[piv + k * c])) piv = r;
            if (A[piv + k * c] == 0.0) { good = 0; break; }
            if (piv != c)
                for (i64 j = 0; j < k; j++) {
                    double t = A[c + k * j]; A[c + k * j] = A[piv + k * j]; A[piv + k * j] = t;
                    t = inv[c + k * j]; inv[c + k * j] = inv[piv + k * j]; inv[piv + k * j] = t;
                }
            double d = 1.0 / A[c + k * c];
            for (i64 j = 0; j < k; j++) { A[c + k * j] *= d; inv[c + k * j] *= d; }
            for (i64 r = 0; r < k; r++) {
                double f = A[r + k * c];
                if (r == c || f == 0.0) continue;
                for (i64 j = 0; j < k; j++) { A[r + k * j] -= f * A[c + k * j]; inv[r + k * j] -= f * inv[c + k * j]; }
            }
        }
        if (!good) continue;
        for (i64 j = 0; j < k; j++) {
            double c = 0.0;
            for (i64 i = 0; i < k; i++) c += fabs(inv[i + k * j]);
            inorm = fmax(inorm, c);
        }
        if (!(anorm * inorm < T->pivot_cond)) continue;
        /* L: the extended coordinates (m, lambda, 1) as forms in v = (m_W, lambda, 1) */
        memset(L, 0, sizeof(double) * ne * nv);
        for (i64 t = 0; t < nw; t++) L[nv * T->free[t] + t] = 1.0;
        for (i64 q = 0; q < T->np + 1; q++) L[nv * (n + q) + nw + q] = 1.0;
        for (i64 q = 0; q < k; q++)
            for (i64 t = 0; t < nw; t++) {
                double a = 0.0;
                for (i64 i = 0; i < k; i++) a += inv[q + k * i] * C[n * i + T->free[t]];
                L[nv * T->pivots[q] + t] = -a;
            }
        if (!T->pencil) {
            for (i64 q = 0; q < k; q++)
                for (i64 t = 0; t < nw; t++) x[nw * q + t] = L[nv * T->pivots[q] + t];
            x[nx - 1] = 1.0;
            ok[b] = 1;
            continue;
        }
        double cd[6] = {0, 0, 0, 0, 0, 0};
        for (i64 r = 0; r < T->nrel; r++) {
            double v = T->rel_coef[r];
            for (i64 f = 0; f < T->drel; f++) v *= L[T->rel_idx[T->drel * r + f]];
            cd[T->rel_tgt[r]] += v;
        }
        double M00 = cd[1], M01 = cd[2], M10 = cd[4], M11 = cd[5];
        double sc = fmax(fmax(fabs(M00), fabs(M01)), fmax(fabs(M10), fabs(M11)));
        if (!(sc > 0.0)) sc = 1.0;
        for (int i = 0; i < 6; i++) cd[i] /= sc;
        M00 /= sc; M01 /= sc; M10 /= sc; M11 /= sc;
        double det = M00 * M11 - M01 * M10;
        double cond = fmax(fabs(M00) + fabs(M10), fabs(M01) + fabs(M11))
                      * fmax(fabs(M11) + fabs(M10), fabs(M01) + fabs(M00)) / fabs(det);
        if (!(cond < T->pencil_cond)) continue;
        double z1 = -(M11 * cd[0] - M01 * cd[3]) / det, z2 = -(-M10 * cd[0] + M00 * cd[3]) / det;
        double vals[7] = {1.0, z1, z2, -cd[5], cd[4], -cd[2], cd[1]};
        i64 nW = T->nW;
        double V[nv * nW];
        memset(V, 0, sizeof(V));
        for (i64 e = 0; e < T->nvmap; e++) V[nW * T->vmap[3 * e] + T->vmap[3 * e + 1]] = vals[T->vmap[3 * e + 2]];
        for (i64 f = 0; f < n; f++)
            for (i64 w = 0; w < nW; w++) {
                double a = 0.0;
                for (i64 t = 0; t < nv; t++) a += L[nv * f + t] * V[nW * t + w];
                x[nW * f + w] = a;
            }
        x[nx - 1] = 1.0;
        int fin = 1;
        for (i64 i = 0; i < nx; i++) fin &= isfinite(x[i]);
        ok[b] = (unsigned char)fin;
    }
}

/* status: 0 ok, 1 singular template, 2 eig did not converge, 3 out of memory (y NaN then).
 * With root_idx (compact output) only the roots computed are written, one after the other: m,
 * res and ref of root p to m_out[n p], res_out[p], ref_out[p], its instance times |B| plus its
 * index to root_idx[p], their number to *count; cf_out and y_out are then not written (may be
 * NULL).  The clearly complex roots left out are those of residual 0 (not judged) in the full
 * output. */
void tpl_solve(i64 k, const double *x, const struct rtables *T, const struct lapack *L, double near_real,
               i64 refine_all, double *cf_out, double complex *y_out, double complex *m_out, double *res_out,
               unsigned char *ref_out, i64 *status, i64 *root_idx, i64 *count)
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
    double *pv = malloc(sizeof(double) * (T->npre > 0 ? T->npre : 1));
    li *col = malloc(sizeof(li) * nb);
    int *sel = malloc(sizeof(int) * nb);
    li *cbuf = malloc(sizeof(li) * 4 * nb);
    double *cfb = malloc(sizeof(double) * (T->ncoef > 0 ? T->ncoef : 1));
    double complex *yb = malloc(sizeof(double complex) * nb * s);
    i64 P = 0;
    int oom = !at || !ab || !W || !M || !NF || !VR || !wr || !wi || !ipiv || !work || !H
              || !col || !sel || !pv || !cbuf || !cfb || !yb;
    struct chains chains = {0, 0, cbuf, cbuf + nb, cbuf + 2 * nb, cbuf + 3 * nb};
    const struct chains *ch = !oom && T->chains && make_chains(nb, T->action_rows, &chains) ? &chains : NULL;
    for (i64 b = 0; b < k; b++) {
        const double *xb = x + T->nx * b;
        double *cf = root_idx ? cfb : cf_out + T->ncoef * b;
        double complex *y = root_idx ? yb : y_out + nb * s * b;
        status[b] = oom ? 3 : 0;
        if (!oom) {
            /* 1. coefficients: each a sum in four partial sums (one running sum, or adds into
             * memory, wait on each add in turn) */
            for (i64 q = 0; q < T->npre; q++) {
                const i64 *f = T->pre + T->dpre * q;
                double v = 1.0;
                for (i64 c = 0; c < T->dpre; c++) v *= xb[f[c]];
                pv[q] = v;
            }
            for (i64 t = 0; t < T->ncoef; t++) {
                const i64 *pp = T->ppre, *pl = T->plast;
                const double *pc = T->pcoef;
                double a0 = 0.0, a1 = 0.0, a2 = 0.0, a3 = 0.0;
                i64 p = T->toff[t], e = T->toff[t + 1];
                for (; p + 4 <= e; p += 4) {
                    a0 += pc[p] * pv[pp[p]] * xb[pl[p]];
                    a1 += pc[p + 1] * pv[pp[p + 1]] * xb[pl[p + 1]];
                    a2 += pc[p + 2] * pv[pp[p + 2]] * xb[pl[p + 2]];
                    a3 += pc[p + 3] * pv[pp[p + 3]] * xb[pl[p + 3]];
                }
                for (; p < e; p++) a0 += pc[p] * pv[pp[p]] * xb[pl[p]];
                cf[t] = (a0 + a1) + (a2 + a3);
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
            status[b] = block_action_matrix(L, nsq, (li)T->ne, nb, T->nblk, T->blk_off, T->col_pos, T->action_rows, at, ab,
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
            } else if (near_real_vectors(L, nb, M, near_real, wr, wi, H, VR, work, lwork, sel, col, ch, NF))
                status[b] = 2;
        }
        for (li j = 0; j < nb; j++) {
            i64 at = root_idx ? P : nb * b + j;
            double complex *m = m_out + T->n * at;
            double *res = res_out + at;
            unsigned char *ref = ref_out + at;
            if (root_idx && (status[b] || sel[j] == 0)) continue;    /* a failed instance: none */
            if (root_idx) root_idx[P++] = nb * b + j;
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
    free(H); free(col); free(sel); free(pv); free(cbuf); free(cfb); free(yb);
    if (count) *count = P;
}

/* The generators of X_[u] in m, for polish_points: term t is coef[t] * m[fac[dmax t]] * ... (the
 * index n meaning the factor 1), those of generator g at gen_off[g] .. gen_off[g + 1] - 1; scale[g] is
 * g's sum of |coefficients|. */
#define POLISH_DMAX 8   /* the most factors of a term (kernel.py checks) */
#define POLISH_QMAX 8   /* J's rows in registers up to this null-space dimension */
struct ptables { i64 n, ngen, nterm, dmax; const i64 *fac; const double *coef; const i64 *gen_off; const double *scale; };

#define DEFINE_POLISH(SUF, S, ABS2, CONJ)                                                             \
/* the generators at m (n + 1 entries, m[n] = 1) and, if D is given, their gradients (ngen x (n+1));  \
 * the terms come by generator (gen_off), each generator's value summed in a register */             \
static void eval_##SUF(const struct ptables *T, const S *m, S *f, S *D)                               \
{                                                                                                     \
    i64 n1 = T->n + 1, d = T->dmax;                                                                   \
    if (D) memset(D, 0, sizeof(S) * T->ngen * n1);                                                    \
    for (i64 g = 0; g < T->ngen; g++) {                                                               \
        S acc = 0;                                                                                    \
        S *row = D ? D + n1 * g : NULL;                                                               \
        for (i64 t = T->gen_off[g]; t < T->gen_off[g + 1]; t++) {                                     \
            const i64 *a = T->fac + d * t;                                                            \
            S pre[POLISH_DMAX + 1], suf = T->coef[t];                                                 \
            pre[0] = 1.0;                                                                             \
            for (i64 q = 0; q < d; q++) pre[q + 1] = pre[q] * m[a[q]];                                \
            acc += T->coef[t] * pre[d];                                                               \
            if (row)                                                                                  \
                for (i64 q = d - 1; q >= 0; q--) { row[a[q]] += pre[q] * suf; suf *= m[a[q]]; }       \
        }                                                                                             \
        f[g] = acc;                                                                                   \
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
 * not finite not taken, none after a step below 1e-8 of |g~| (converging quadratically, the next  \
 * would be at the rounding level: on 3000 scenes each of f+E+lambda and F+lambda the same errors \
 * to the 99th percentile as with 1e-14); then m and the residual.  The products with N and J     \
 * accumulate a row at a time (qv independent sums: no chain of dependent adds per entry). */     \
static double polish_##SUF(const struct ptables *T, i64 qv, const double *N, S *m, i64 steps)         \
{                                                                                                     \
    i64 n = T->n, G = T->ngen, n1 = n + 1;                                                            \
    S g[qv], g0[qv], mm[n1], f[G + 1], D[G * n1], J[(G + 1) * qv], H[qv * qv], r[qv];                 \
    double nrm = 0, Np[qv <= POLISH_QMAX ? n * POLISH_QMAX : 1];  /* N, rows padded with zeros */     \
    if (qv <= POLISH_QMAX)                                                                            \
        for (i64 i = 0; i < n; i++)                                                                   \
            for (i64 c = 0; c < POLISH_QMAX; c++) Np[POLISH_QMAX * i + c] = c < qv ? N[qv * i + c] : 0.0; \
    for (i64 c = 0; c < qv; c++) g[c] = 0;                                                            \
    for (i64 i = 0; i < n; i++)                                                                       \
        for (i64 c = 0; c < qv; c++) g[c] += N[qv * i + c] * m[i];                                    \
    for (i64 c = 0; c < qv; c++) nrm += ABS2(g[c]);                                                   \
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
        for (i64 e = 0; e < G; e++) {                                                                 \
            S *Je = J + qv * e;                                                                       \
            if (qv <= POLISH_QMAX) {          /* a row of J in registers */                           \
                S acc[POLISH_QMAX] = {0};                                                             \
                for (i64 i = 0; i < n; i++) {                                                         \
                    S v = D[n1 * e + i];                                                              \
                    if (v != 0)                                                                       \
                        for (i64 c = 0; c < POLISH_QMAX; c++) acc[c] += v * Np[POLISH_QMAX * i + c];  \
                }                                                                                     \
                for (i64 c = 0; c < qv; c++) Je[c] = acc[c];                                          \
                continue;                                                                             \
            }                                                                                         \
            for (i64 c = 0; c < qv; c++) Je[c] = 0;                                                   \
            for (i64 i = 0; i < n; i++) {                                                             \
                S v = D[n1 * e + i];                                                                  \
                if (v != 0)                                                                           \
                    for (i64 c = 0; c < qv; c++) Je[c] += v * N[qv * i + c];                          \
            }                                                                                         \
        }                                                                                             \
        for (i64 c = 0; c < qv; c++) J[qv * G + c] = g0[c];                                           \
        for (i64 c = 0; c < qv * qv; c++) H[c] = 0;                                                   \
        for (i64 c = 0; c < qv; c++) r[c] = 0;                                                        \
        for (i64 e = 0; e <= G; e++) {                                                                \
            const S *Je = J + qv * e;                                                                 \
            for (i64 c = 0; c < qv; c++) {                                                            \
                S a = CONJ(Je[c]);                                                                    \
                r[c] -= a * f[e];                                                                     \
                for (i64 c2 = 0; c2 < qv; c2++) H[qv * c + c2] += a * Je[c2];                         \
            }                                                                                         \
        }                                                                                             \
        double tr = 0;                                                                                \
        for (i64 c = 0; c < qv; c++) tr += creal(H[qv * c + c]);                                      \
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
        if (step <= 1e-16 * size) break;      /* squares: a step below 1e-8 of |g~| */                \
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

/* P points m (P x n, in place) with their null-space bases N (n x qv, orthonormal columns; that of
 * point p at N + n qv inst[p], or without inst the p-th): `steps` steps each (in real arithmetic
 * where m is real), residuals to res (P) */
void polish_points(i64 P, i64 qv, const struct ptables *T, const double *N, const i64 *inst, double complex *m,
                   i64 steps, double *res)
{
    i64 n = T->n;
    for (i64 p = 0; p < P; p++) {
        double complex *mp = m + n * p;
        const double *Np = N + n * qv * (inst ? inst[p] : p);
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

/* The real solutions from points m (P x n, polished): m / |m| with its entry of largest modulus
 * (the first) turned real and positive, real where every imaginary part is below imag_tol; then
 * x (3 x 3) from the coordinates with xpos[k] >= 0 (position 3 i + j), the parameter par[k] >= 0
 * by least squares over its coordinates m_k = lambda x_base[k], F = x / |x|_F, and with focal 1
 * (f on the left, model G'') or 2 (on the right, G') f from Lemma 5.1's formula (27): w = f^2 the
 * double root of d(w) = 2 tr(N^2) - tr(N)^2, N(w) = x^T K1^2 x K2^2 (driver/solvers/recover.py's
 * focal_length, which also does both sides).  Non-real points: real[p] = 0, the rest not written;
 * f NaN where w <= 0 or not finite. */
void finish_points(i64 P, i64 n, const double complex *m, const i64 *xpos, const i64 *par, const i64 *base, i64 np,
                   i64 focal, double imag_tol, unsigned char *real, double *F, double *params, double *f)
{
    for (i64 p = 0; p < P; p++) {
        const double complex *mp = m + n * p;
        double nrm = 0.0, big = -1.0;
        i64 kb = 0;
        for (i64 k = 0; k < n; k++) {
            double a = cabs(mp[k]);
            nrm += a * a;
            if (a > big) { big = a; kb = k; }
        }
        nrm = sqrt(nrm);
        double complex ph = big > 0.0 ? (big / mp[kb]) / nrm : 0.0;
        double u[n], worst = 0.0;
        for (i64 k = 0; k < n; k++) {
            double complex v = mp[k] * ph;
            u[k] = creal(v);
            worst = fmax(worst, fabs(cimag(v)));
        }
        real[p] = worst < imag_tol && isfinite(nrm) && big > 0.0;
        if (!real[p]) continue;
        double X[9] = {0}, num[np > 0 ? np : 1], den[np > 0 ? np : 1];
        for (i64 q = 0; q < np; q++) num[q] = den[q] = 0.0;
        for (i64 k = 0; k < n; k++)
            if (xpos[k] >= 0) X[xpos[k]] = u[k];
        for (i64 k = 0; k < n; k++)
            if (par[k] >= 0) { double x = u[base[k]]; num[par[k]] += x * u[k]; den[par[k]] += x * x; }
        double xn = 0.0;
        for (int i = 0; i < 9; i++) xn += X[i] * X[i];
        xn = sqrt(xn);
        double *Fp = F + 9 * p;
        for (int i = 0; i < 9; i++) Fp[i] = X[i] / xn;
        for (i64 q = 0; q < np; q++) params[np * p + q] = num[q] / den[q];
        if (!focal) continue;
        /* N(w) = N0 + w N1: left f, N_a = F^T D_a F with D_0 = diag(0, 0, 1), D_1 = diag(1, 1, 0);
         * right f, N_a = F^T F D_a.  d1 = 4 tr(N0 N1) - 2 tr N0 tr N1, d2 = 2 tr(N1^2) - (tr N1)^2 */
        double A[9] = {0}, N0[9], N1[9];
        if (focal == 2)
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    for (int r = 0; r < 3; r++) A[3 * i + j] += Fp[3 * r + i] * Fp[3 * r + j];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                if (focal == 1) {
                    N0[3 * i + j] = Fp[6 + i] * Fp[6 + j];
                    N1[3 * i + j] = Fp[i] * Fp[j] + Fp[3 + i] * Fp[3 + j];
                } else {
                    N0[3 * i + j] = j == 2 ? A[3 * i + j] : 0.0;
                    N1[3 * i + j] = j == 2 ? 0.0 : A[3 * i + j];
                }
            }
        double t0 = N0[0] + N0[4] + N0[8], t1 = N1[0] + N1[4] + N1[8], t01 = 0.0, t11 = 0.0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) { t01 += N0[3 * i + j] * N1[3 * j + i]; t11 += N1[3 * i + j] * N1[3 * j + i]; }
        double w = -(4.0 * t01 - 2.0 * t0 * t1) / (2.0 * (2.0 * t11 - t1 * t1));
        f[p] = isfinite(w) && w > 0.0 ? sqrt(w) : NAN;
    }
}
