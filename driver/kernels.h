/* What the compiled kernels (driver/fel_kernel.c, driver/solvers/kernel.c) share: LAPACK, called
 * through the pointers of the library numpy itself uses (found by driver/felkernel.py), the
 * action matrix from a template's blocks, and the scalar helpers of their real and complex
 * Gauss-Newton code.  LAPACK_INT is LAPACK's integer (int
 * or 64-bit), set when a kernel is compiled; character arguments get their hidden lengths
 * appended (gfortran's convention; ignored by C routines). */
#ifndef ALGVISION_KERNELS_H
#define ALGVISION_KERNELS_H
#include <complex.h>
#include <stddef.h>
#include <string.h>

#ifndef LAPACK_INT
#define LAPACK_INT int
#endif
typedef LAPACK_INT li;
typedef void (*getrf_t)(li *, li *, double *, li *, li *, li *);
typedef void (*getrs_t)(char *, li *, li *, double *, li *, li *, double *, li *, li *, size_t);
typedef void (*geev_t)(char *, char *, li *, double *, li *, double *, double *, double *, li *, double *, li *,
                       double *, li *, li *, size_t, size_t);
typedef void (*gemm_t)(char *, char *, li *, li *, li *, double *, double *, li *, double *, li *, double *,
                       double *, li *, size_t, size_t);
typedef void (*gebal_t)(char *, li *, double *, li *, li *, li *, double *, li *, size_t);
typedef void (*gehrd_t)(li *, li *, li *, double *, li *, double *, double *, li *, li *);
typedef void (*hseqr_t)(char *, char *, li *, li *, li *, double *, li *, double *, double *, double *, li *,
                        double *, li *, li *, size_t, size_t);
typedef void (*hsein_t)(char *, char *, char *, li *, li *, double *, li *, double *, double *, double *, li *,
                        double *, li *, li *, li *, double *, li *, li *, li *, size_t, size_t, size_t);
typedef void (*ormhr_t)(char *, char *, li *, li *, li *, li *, double *, li *, double *, double *, li *,
                        double *, li *, li *, size_t, size_t);
typedef void (*gebak_t)(char *, char *, li *, li *, li *, double *, li *, double *, li *, li *, size_t, size_t);
/* in the order of driver/felkernel.py's ROUTINES */
struct lapack { getrf_t getrf; getrs_t getrs; geev_t geev; gemm_t gemm; gebal_t gebal; gehrd_t gehrd;
                hseqr_t hseqr; hsein_t hsein; ormhr_t ormhr; gebak_t gebak; };

/* |x|^2 and the conjugate, for the real (_R) and complex (_C) instances of the Newton code */
#define ABS2_R(x) ((x) * (x))
#define CONJ_R(x) (x)
#define ABS2_C(x) (creal(x) * creal(x) + cimag(x) * cimag(x))
#define CONJ_C(x) conj(x)

/* The action matrix M (nb x nb, column-major) of a filled template: at is the transpose of its
 * square block E | R (nsq x nsq, column-major) and ab its block over B (nsq x nb, row-major), rows
 * and columns in block triangular order (the square block is block upper triangular there, its
 * transpose block lower triangular: blocks blk_off[0] = 0 < ... < blk_off[nblk] = nsq; col_pos the
 * position of each column of E | R).  LU of each diagonal block of the transpose alone — partial
 * pivoting over the template's columns, as numpy's solve of the transposed system — then forward
 * substitution by blocks for the |R| = nsq - ne unit vectors W, the normal forms NF = -W^T A_B (nr
 * x nb, row-major: the column-major nb x nr matrix -A_B^T W) and M: row j is e_t where
 * action_rows[j] = t >= 0, else the normal form NF[-1 - t].  Returns 1 where a diagonal block is
 * singular (M is then not written), else 0. */
static int action_matrix(const struct lapack *L, li nsq, li ne, li nb, long long nblk, const long long *blk_off,
                         const long long *col_pos, const long long *action_rows, double *at, double *ab,
                         double *W, double *NF, li *ipiv, double *M)
{
    li nr = nsq - ne, info = 0;
    double minus1 = -1.0, one1 = 1.0, zero = 0.0;
    for (long long q = 0; q < nblk; q++) {
        li o = (li)blk_off[q], n = (li)(blk_off[q + 1] - blk_off[q]);
        L->getrf(&n, &n, at + o + nsq * o, &nsq, ipiv + o, &info);
        if (info != 0) return 1;
    }
    memset(W, 0, sizeof(double) * nsq * nr);
    for (li j = 0; j < nr; j++) W[col_pos[ne + j] + nsq * j] = 1.0;
    for (long long q = 0; q < nblk; q++) {
        li o = (li)blk_off[q], n = (li)(blk_off[q + 1] - blk_off[q]);
        for (long long p = 0; p < q; p++) {   /* minus block (q, p) of the transpose times part p */
            li op = (li)blk_off[p], np_ = (li)(blk_off[p + 1] - blk_off[p]);
            L->gemm("N", "N", &n, &nr, &np_, &minus1, at + o + nsq * op, &nsq, W + op, &nsq, &one1, W + o, &nsq, 1, 1);
        }
        L->getrs("N", &n, &nr, at + o + nsq * o, &nsq, ipiv + o, W + o, &nsq, &info, 1);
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
#endif
