/* elsa procrustes: generalised Procrustes analysis as R shapes procGPA,
 * iterated on the cross products of the configurations (see gpa.h). */
#include "procrustes/gpa.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <string.h>

#include "procrustes/procrustes_internal.h"

elsa_procrustes_gpa_options elsa_procrustes_gpa_options_default(void)
{
    elsa_procrustes_gpa_options o;
    memset(&o, 0, sizeof o);
    o.scale = 1;
    o.reflect = 0;
    o.tol1 = 1e-5;
    o.tol2 = 1e-5;
    o.tangent = ELSA_PROCRUSTES_TANGENT_RESIDUAL;
    o.n_modes = 0;
    o.max_sweeps = 10000;
    return o;
}

void elsa_procrustes_gpa_free(elsa_procrustes_gpa **pg)
{
    if (!pg || !*pg)
        return;
    elsa_procrustes_gpa *g = *pg;
    elsa_free(g->mean);
    elsa_free(g->scale);
    elsa_free(g->rotation);
    elsa_free(g->rho);
    elsa_free(g->size);
    elsa_free(g->sdev);
    elsa_free(g->percent);
    elsa_free(g->scores);
    elsa_free(g->loadings);
    elsa_free(g);
    *pg = NULL;
}

/* The iteration state: Y_i = b_i X_i Q_i. */
typedef struct gpa_state {
    const elsa_procrustes_set *s;
    int64_t n;
    int m;
    double *b, *Q;  /* n, n m m */
    double *T;      /* n x n: tr(Y_i^T Y_j) */
    double *work;   /* n x n scratch */
} gpa_state;

/* tr(Q_i^T C_ij Q_j) = sum_ab C[a][b] (Q_i Q_j^T)[a][b]. */
static double trace_pair(const gpa_state *st, int64_t i, int64_t j)
{
    const int m = st->m;
    const int64_t ld = st->n * m;
    const double *Qi = st->Q + i * m * m, *Qj = st->Q + j * m * m;
    const double *G = st->s->gram;
    double t = 0;
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++) {
            double qq = 0;
            for (int c = 0; c < m; c++)
                qq += Qi[a * m + c] * Qj[b * m + c];
            t += G[(i * m + a) * ld + j * m + b] * qq;
        }
    return t;
}

static void traces(gpa_state *st)
{
    const int64_t n = st->n;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = i; j < n; j++)
            st->T[i * n + j] = st->T[j * n + i] = st->b[i] * st->b[j] * trace_pair(st, i, j);
}

/* R's dif: sum_i ||Y_i - Ybar||^2 / (n S(Ybar)^2) = n sum_i tr P_ii / sum_ij tr P_ij - 1. */
static int objective(elsa_context *ctx, gpa_state *st, double *dif)
{
    traces(st);
    const int64_t n = st->n;
    double all = 0, diag = 0;
    for (int64_t i = 0; i < n; i++) {
        diag += st->T[i * n + i];
        for (int64_t j = 0; j < n; j++)
            all += st->T[i * n + j];
    }
    if (!(all > 1e-300 * diag))
        return elsa_error(ctx, ELSA_ENUMERIC,
                          "GPA: the mean configuration collapsed to a point (the shapes cancel)");
    *dif = (double)n * diag / all - 1.0;
    return ELSA_OK;
}

/* One rgpa sweep: each Y_i in turn rotated onto the mean of the others. */
static int sweep(elsa_context *ctx, gpa_state *st, int reflect)
{
    const int m = st->m;
    const int64_t n = st->n, ld = n * m;
    const double *G = st->s->gram;
    for (int64_t i = 0; i < n; i++) {
        /* S = sum_{j != i} b_j Q_j^T C_ji;  M = b_i S Q_i / (n - 1) = A^T Y_i. */
        double S[9] = {0}, M[9], R[9], Qn[9];
        for (int64_t j = 0; j < n; j++) {
            if (j == i)
                continue;
            const double *Qj = st->Q + j * m * m;
            for (int a = 0; a < m; a++)
                for (int b = 0; b < m; b++) {
                    double t = 0;
                    for (int c = 0; c < m; c++)
                        t += Qj[c * m + a] * G[(j * m + c) * ld + i * m + b];
                    S[a * m + b] += st->b[j] * t;
                }
        }
        double *Qi = st->Q + i * m * m;
        elsa_procrustes_mul(m, S, Qi, M);
        for (int c = 0; c < m * m; c++)
            M[c] *= st->b[i] / (double)(n - 1);
        int rc = elsa_procrustes_rotation_fit(ctx, m, M, reflect, R);
        if (rc)
            return elsa_error_prefix(ctx, "GPA: row %lld: ", (long long)i);
        elsa_procrustes_mul(m, Qi, R, Qn);
        memcpy(Qi, Qn, (size_t)(m * m) * sizeof *Qn);
    }
    return ELSA_OK;
}

/* rgpa: sweeps until dif decreases by no more than tol1 (none when dif <=
 * tol1 at the start).  *budget counts the sweeps left. */
static int rotations(elsa_context *ctx, gpa_state *st, const elsa_procrustes_gpa_options *o,
                     int *sweeps, int *budget, double *dif)
{
    double d1 = 1e12, d2 = 0;
    int rc = objective(ctx, st, &d2);
    if (rc)
        return rc;
    if (d2 > o->tol1)
        while (d1 - d2 > o->tol1) {
            if (*budget <= 0)
                break;
            (*budget)--;
            (*sweeps)++;
            d1 = d2;
            if ((rc = sweep(ctx, st, o->reflect)) || (rc = objective(ctx, st, &d2)))
                return rc;
        }
    *dif = d2;
    return ELSA_OK;
}

/* sgpa/bgpa: Ten Berge's scale factors from the leading eigenvector of the
 * correlation matrix of the vectorised configurations. */
static int scaling(elsa_context *ctx, gpa_state *st)
{
    traces(st);
    const int64_t n = st->n;
    double total = 0;
    for (int64_t i = 0; i < n; i++)
        total += st->T[i * n + i];
    double *cor = st->work;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < n; j++)
            cor[i * n + j] = st->T[i * n + j] / sqrt(st->T[i * n + i] * st->T[j * n + j]);
    double w, *phi = elsa_malloc(ctx, (size_t)n, sizeof *phi);
    lapack_int *isuppz = elsa_malloc(ctx, 2, sizeof *isuppz), found = 0;
    if (!phi || !isuppz) {
        elsa_free(phi);
        elsa_free(isuppz);
        return ELSA_ENOMEM;
    }
    lapack_int info = LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'I', 'U', (lapack_int)n, cor,
                                     (lapack_int)n, 0, 0, (lapack_int)n, (lapack_int)n, 0,
                                     &found, &w, phi, 1, isuppz);
    int rc = ELSA_OK;
    if (info != 0 || found != 1)
        rc = elsa_error(ctx, ELSA_ENUMERIC, "GPA scaling: eigensolver failed (LAPACK info %d)",
                        (int)info);
    else
        for (int64_t i = 0; i < n; i++)
            st->b[i] *= sqrt(total / st->T[i * n + i]) * fabs(phi[i]);
    elsa_free(phi);
    elsa_free(isuppz);
    return rc;
}

static int result_alloc(elsa_context *ctx, int64_t n, int32_t k, int m, int32_t n_pc,
                        int32_t n_modes, elsa_procrustes_gpa **out)
{
    elsa_procrustes_gpa *g = elsa_malloc(ctx, 1, sizeof *g);
    if (!g)
        return ELSA_ENOMEM;
    g->n = n;
    g->k = k;
    g->m = m;
    g->n_pc = n_pc;
    g->n_modes = n_modes;
    size_t km = (size_t)k * (size_t)m;
    if (!(g->mean = elsa_malloc(ctx, km, sizeof(double))) ||
        !(g->scale = elsa_malloc(ctx, (size_t)n, sizeof(double))) ||
        !(g->rotation = elsa_malloc(ctx, (size_t)n * (size_t)(m * m), sizeof(double))) ||
        !(g->rho = elsa_malloc(ctx, (size_t)n, sizeof(double))) ||
        !(g->size = elsa_malloc(ctx, (size_t)n, sizeof(double))) ||
        !(g->sdev = elsa_malloc(ctx, (size_t)n_pc, sizeof(double))) ||
        !(g->percent = elsa_malloc(ctx, (size_t)n_pc, sizeof(double))) ||
        !(g->scores = elsa_malloc(ctx, (size_t)n * (size_t)n_pc, sizeof(double))) ||
        !(g->loadings = elsa_malloc(ctx, (size_t)n_modes * km, sizeof(double)))) {
        elsa_procrustes_gpa_free(&g);
        return ELSA_ENOMEM;
    }
    *out = g;
    return ELSA_OK;
}

/* The workspace of the summary (n shapes, k points in m dimensions). */
typedef struct gpa_summary {
    double *W;      /* max(modes, 1) m x n m: coefficients of a product with the data */
    double *meanT;  /* m x k: the mean, transposed */
    double *K;      /* n m x m: K_i = X_i^T mean */
    double *Gt;     /* n x n: the tangent vectors' Gram matrix */
    double *lam, *U; /* n, n x n: its eigenpairs */
    double *al, *be; /* n: t_i = al_i Y_i + be_i mean */
    double *y;      /* n: Y_i . mean */
    lapack_int *isuppz;
    double mu, mu2; /* |mean|, |mean|^2 */
} gpa_summary;

static void summary_free(gpa_summary *w)
{
    elsa_free(w->W);
    elsa_free(w->meanT);
    elsa_free(w->K);
    elsa_free(w->Gt);
    elsa_free(w->lam);
    elsa_free(w->U);
    elsa_free(w->al);
    elsa_free(w->be);
    elsa_free(w->y);
    elsa_free(w->isuppz);
}

static int summary_alloc(elsa_context *ctx, const gpa_state *st, int32_t n_modes, gpa_summary *w)
{
    const int64_t n = st->n, nm = n * st->m;
    const int m = st->m;
    const size_t km = (size_t)st->s->k * (size_t)m;
    w->W = elsa_malloc(ctx, (size_t)(n_modes > 1 ? n_modes : 1) * (size_t)m,
                       (size_t)nm * sizeof(double));
    w->meanT = elsa_malloc(ctx, km, sizeof(double));
    w->K = elsa_malloc(ctx, (size_t)nm, (size_t)m * sizeof(double));
    w->Gt = elsa_malloc(ctx, (size_t)n * (size_t)n, sizeof(double));
    w->lam = elsa_malloc(ctx, (size_t)n, sizeof(double));
    w->U = elsa_malloc(ctx, (size_t)n * (size_t)n, sizeof(double));
    w->al = elsa_malloc(ctx, (size_t)n, sizeof(double));
    w->be = elsa_malloc(ctx, (size_t)n, sizeof(double));
    w->y = elsa_malloc(ctx, (size_t)n, sizeof(double));
    w->isuppz = elsa_malloc(ctx, 2 * (size_t)n, sizeof(lapack_int));
    return w->W && w->meanT && w->K && w->Gt && w->lam && w->U && w->al && w->be && w->y &&
                   w->isuppz ? ELSA_OK : ELSA_ENOMEM;
}

/* mean^T (m x k) = (1/n) sum_i b_i Q_i^T D_i, and its norm. */
static int gpa_mean(elsa_context *ctx, const gpa_state *st, gpa_summary *w)
{
    const elsa_procrustes_set *s = st->s;
    const int64_t n = st->n, nm = n * st->m;
    const int m = st->m;
    const int32_t k = s->k;
    for (int a = 0; a < m; a++)
        for (int64_t i = 0; i < n; i++)
            for (int c = 0; c < m; c++)
                w->W[a * nm + i * m + c] = st->b[i] * st->Q[(i * m + c) * m + a] / (double)n;
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, k, (int)nm, 1.0, w->W, (int)nm,
                s->data, k, 0.0, w->meanT, k);
    w->mu2 = 0;
    for (size_t q = 0; q < (size_t)k * (size_t)m; q++)
        w->mu2 += w->meanT[q] * w->meanT[q];
    w->mu = sqrt(w->mu2);
    if (!(w->mu > 0))
        return elsa_error(ctx, ELSA_ENUMERIC, "GPA: the mean configuration is a point");
    return ELSA_OK;
}

/* The Riemannian distance rho of shape i to the mean, from the singular
 * values of M = K_i / (size_i |mean|). */
static int shape_rho(elsa_context *ctx, const gpa_state *st, const gpa_summary *w, int64_t i,
                     const double *M, double *rho)
{
    const elsa_procrustes_set *s = st->s;
    const int m = st->m;
    const int32_t k = s->k;
    const size_t km = (size_t)k * (size_t)m;
    double sigma;
    int rc = elsa_procrustes_sv_sum(ctx, m, M, 0, &sigma);
    if (rc)
        return rc;
    *rho = acos(fmin(sigma, 1.0));
    if (!(*rho < 1e-3))
        return ELSA_OK;
    /* recompute through the residual (distance.h) */
    double R[9], ss = 0;
    if ((rc = elsa_procrustes_rotation_fit(ctx, m, M, 0, R)))
        return rc;
    const double *D = s->data + (size_t)i * km;
    const double si = s->size[i];
    for (int32_t p = 0; p < k; p++)
        for (int bb = 0; bb < m; bb++) {
            double t = 0;
            for (int a = 0; a < m; a++)
                t += w->meanT[(size_t)a * k + p] * R[a * m + bb];
            double d = D[(size_t)bb * k + p] / si - t / w->mu;
            ss += d * d;
        }
    *rho = 2 * asin(fmin(1.0, 0.5 * sqrt(ss)));
    return ELSA_OK;
}

/* rho, size and y_i = Y_i . mean of every shape, and the RMS of rho. */
static int gpa_distances(elsa_context *ctx, gpa_state *st, gpa_summary *w,
                         elsa_procrustes_gpa *g)
{
    const elsa_procrustes_set *s = st->s;
    const int64_t n = st->n, nm = n * st->m;
    const int m = st->m;
    const int32_t k = s->k;
    /* K_i = X_i^T mean (m x m) for every i: (n m x k) (k x m). */
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)nm, m, k, 1.0, s->data, k,
                w->meanT, k, 0.0, w->K, m);
    traces(st);
    double r2 = 0, sr2 = 0;
    for (int64_t i = 0; i < n; i++) {
        double M[9], Ki[9], rho;
        const double si = s->size[i];
        memcpy(Ki, w->K + i * m * m, (size_t)(m * m) * sizeof *Ki);
        for (int c = 0; c < m * m; c++)
            M[c] = Ki[c] / (si * w->mu);
        int rc = shape_rho(ctx, st, w, i, M, &rho);
        if (rc)
            return rc;
        g->rho[i] = rho;
        g->size[i] = si;
        r2 += rho * rho;
        sr2 += sin(rho) * sin(rho);
        /* y_i = Y_i . mean = b_i tr(Q_i^T K_i) */
        const double *Qi = st->Q + i * m * m;
        double t = 0;
        for (int a = 0; a < m; a++)
            for (int c = 0; c < m; c++)
                t += Qi[a * m + c] * Ki[a * m + c];
        w->y[i] = st->b[i] * t;
    }
    g->rmsrho = sqrt(r2 / (double)n);
    g->rmsd1 = sqrt(sr2 / (double)n);
    return ELSA_OK;
}

/* Tangent vectors t_i = al_i Y_i + be_i mean and their Gram matrix Gt,
 * double-centred (prcomp centres the columns of the n x (k m) matrix). */
static void tangent_gram(const gpa_state *st, elsa_procrustes_tangent tan,
                         const elsa_procrustes_gpa *g, gpa_summary *w)
{
    const int64_t n = st->n;
    const double mu = w->mu;
    for (int64_t i = 0; i < n; i++) {
        if (tan == ELSA_PROCRUSTES_TANGENT_RESIDUAL) {
            w->al[i] = 1;
            w->be[i] = -1;
        } else {
            double yn = sqrt(st->T[i * n + i]), gz = w->y[i] / (yn * mu);
            w->al[i] = 1 / yn;
            w->be[i] = -gz / mu;
            if (tan == ELSA_PROCRUSTES_TANGENT_EXPOMAP) {
                double tn = sqrt(fmax(0.0, 1 - gz * gz));
                double f = tn > 0 ? g->rho[i] / tn : 0.0;
                w->al[i] *= f;
                w->be[i] *= f;
            }
        }
    }
    const double *al = w->al, *be = w->be, *y = w->y;
    double *Gt = w->Gt;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < n; j++)
            Gt[i * n + j] = al[i] * al[j] * st->T[i * n + j] + al[i] * be[j] * y[i] +
                            be[i] * al[j] * y[j] + be[i] * be[j] * w->mu2;
    double *rm = w->lam, all = 0; /* lam as scratch for row means */
    for (int64_t i = 0; i < n; i++) {
        double t = 0;
        for (int64_t j = 0; j < n; j++)
            t += Gt[i * n + j];
        rm[i] = t / (double)n;
        all += t;
    }
    all /= (double)n * (double)n;
    for (int64_t i = 0; i < n; i++)
        for (int64_t j = 0; j < n; j++)
            Gt[i * n + j] += all - rm[i] - rm[j];
}

/* The tangent PCA: eigenpairs of Gt, standard deviations, percentages and
 * scores of the components. */
static int tangent_pca(elsa_context *ctx, int64_t n, gpa_summary *w, elsa_procrustes_gpa *g)
{
    lapack_int found = 0;
    lapack_int info = LAPACKE_dsyevr(LAPACK_ROW_MAJOR, 'V', 'A', 'U', (lapack_int)n, w->Gt,
                                     (lapack_int)n, 0, 0, 0, 0, 0, &found, w->lam, w->U,
                                     (lapack_int)n, w->isuppz);
    if (info != 0 || found != n)
        return elsa_error(ctx, ELSA_ENUMERIC, "GPA: PCA eigensolver failed (LAPACK info %d)",
                          (int)info);
    /* Eigenvalues ascending: component c is column n - 1 - c. */
    const double *lam = w->lam;
    double sum = 0;
    for (int32_t c = 0; c < g->n_pc; c++)
        sum += fmax(lam[n - 1 - c], 0.0);
    g->GSS = sum;
    for (int32_t c = 0; c < g->n_pc; c++) {
        double l = fmax(lam[n - 1 - c], 0.0);
        g->sdev[c] = sqrt(l / (double)(n - 1));
        g->percent[c] = sum > 0 ? 100 * l / sum : 0.0;
        for (int64_t i = 0; i < n; i++)
            g->scores[i * g->n_pc + c] = w->U[i * n + (n - 1 - c)] * sqrt(l);
    }
    return ELSA_OK;
}

/* Loadings L_c = (1/d_c) sum_i u_ic t_i: one (modes m x n m) (n m x k) product. */
static int tangent_loadings(elsa_context *ctx, const gpa_state *st, gpa_summary *w,
                            elsa_procrustes_gpa *g)
{
    const elsa_procrustes_set *s = st->s;
    const int64_t n = st->n, nm = n * st->m;
    const int m = st->m;
    const int32_t k = s->k;
    const size_t km = (size_t)k * (size_t)m;
    double *L = elsa_malloc(ctx, (size_t)g->n_modes * km, sizeof(double));
    if (!L)
        return ELSA_ENOMEM;
    double *cm = w->y; /* reuse: coefficient of the mean per mode */
    for (int32_t c = 0; c < g->n_modes; c++) {
        double d = sqrt(fmax(w->lam[n - 1 - c], 0.0));
        double inv = d > 0 ? 1 / d : 0.0, t = 0;
        for (int64_t i = 0; i < n; i++) {
            double u = w->U[i * n + (n - 1 - c)];
            t += u * w->be[i];
            for (int a = 0; a < m; a++)
                for (int cc = 0; cc < m; cc++)
                    w->W[(c * m + a) * nm + i * m + cc] =
                        inv * u * w->al[i] * st->b[i] * st->Q[(i * m + cc) * m + a];
        }
        cm[c] = inv * t;
    }
    cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, g->n_modes * m, k, (int)nm, 1.0,
                w->W, (int)nm, s->data, k, 0.0, L, k);
    for (int32_t c = 0; c < g->n_modes; c++)
        for (int32_t p = 0; p < k; p++)
            for (int a = 0; a < m; a++)
                g->loadings[(size_t)c * km + (size_t)p * m + a] =
                    L[((size_t)c * m + a) * k + p] + cm[c] * w->meanT[(size_t)a * k + p];
    elsa_free(L);
    return ELSA_OK;
}

/* Mean, rho, tangent PCA and loadings once the iteration has stopped. */
static int summarise(elsa_context *ctx, gpa_state *st, const elsa_procrustes_gpa_options *o,
                     elsa_procrustes_gpa *g)
{
    const int64_t n = st->n;
    const int m = st->m;
    const int32_t k = st->s->k;
    const elsa_procrustes_tangent tan = o->scale ? o->tangent : ELSA_PROCRUSTES_TANGENT_RESIDUAL;
    gpa_summary w = {0};
    int rc = summary_alloc(ctx, st, o->n_modes, &w);
    if (!rc)
        rc = gpa_mean(ctx, st, &w);
    if (!rc)
        rc = gpa_distances(ctx, st, &w, g);
    if (!rc) {
        tangent_gram(st, tan, g, &w);
        rc = tangent_pca(ctx, n, &w, g);
    }
    if (!rc && g->n_modes > 0)
        rc = tangent_loadings(ctx, st, &w, g);
    if (!rc) {
        g->unit_size = o->scale && tan != ELSA_PROCRUSTES_TANGENT_RESIDUAL;
        for (int32_t p = 0; p < k; p++)
            for (int a = 0; a < m; a++)
                g->mean[(size_t)p * m + a] =
                    w.meanT[(size_t)a * k + p] / (g->unit_size ? w.mu : 1.0);
        memcpy(g->scale, st->b, (size_t)n * sizeof(double));
        memcpy(g->rotation, st->Q, (size_t)n * (size_t)(m * m) * sizeof(double));
    }
    summary_free(&w);
    return rc;
}

int elsa_procrustes_gpa_run(elsa_context *ctx, elsa_procrustes_set *s,
                            const elsa_procrustes_gpa_options *opts, elsa_procrustes_gpa **out)
{
    *out = NULL;
    elsa_procrustes_gpa_options o = opts ? *opts : elsa_procrustes_gpa_options_default();
    if (!(o.tol1 >= 0) || !(o.tol2 >= 0) || o.max_sweeps < 1 || o.n_modes < 0 ||
        o.tangent < ELSA_PROCRUSTES_TANGENT_RESIDUAL || o.tangent > ELSA_PROCRUSTES_TANGENT_EXPOMAP)
        return elsa_error(ctx, ELSA_EUSAGE, "GPA: invalid options (tolerances must be >= 0, "
                                            "max_sweeps >= 1, modes >= 0)");
    if (s->n < 2)
        return elsa_error(ctx, ELSA_EINPUT, "GPA needs at least 2 shapes (got %lld)",
                          (long long)s->n);
    int rc = elsa_procrustes_set_gram(ctx, s);
    if (rc)
        return rc;
    const int64_t n = s->n;
    const int m = s->m;
    const int64_t km = (int64_t)s->k * m;
    const int32_t n_pc = (int32_t)(n < km ? n : km);
    if (o.n_modes > n_pc)
        o.n_modes = n_pc;
    gpa_state st = {.s = s, .n = n, .m = m};
    st.b = elsa_malloc(ctx, (size_t)n, sizeof(double));
    st.Q = elsa_malloc(ctx, (size_t)n * (size_t)(m * m), sizeof(double));
    st.T = elsa_malloc(ctx, (size_t)n * (size_t)n, sizeof(double));
    st.work = elsa_malloc(ctx, (size_t)n * (size_t)n, sizeof(double));
    elsa_procrustes_gpa *g = NULL;
    if (!st.b || !st.Q || !st.T || !st.work) {
        rc = ELSA_ENOMEM;
        goto fail;
    }
    for (int64_t i = 0; i < n; i++) {
        st.b[i] = 1;
        for (int a = 0; a < m; a++)
            for (int c = 0; c < m; c++)
                st.Q[(i * m + a) * m + c] = a == c;
    }
    if ((rc = result_alloc(ctx, n, s->k, m, n_pc, o.n_modes, &g)))
        goto fail;
    int budget = o.max_sweeps, sweeps = 0, rounds = 0;
    double x1, x2;
    if ((rc = objective(ctx, &st, &g->objective0)) ||
        (rc = rotations(ctx, &st, &o, &sweeps, &budget, &x2)))
        goto fail;
    if (o.scale) {
        double drop;
        do {
            x1 = x2;
            rounds++;
            if ((rc = scaling(ctx, &st)) || (rc = rotations(ctx, &st, &o, &sweeps, &budget, &x2)))
                goto fail;
            drop = x1 - x2;
        } while (drop > o.tol2 && budget > 0 && rounds < o.max_sweeps);
    }
    g->objective = x2;
    g->sweeps = sweeps;
    g->rounds = rounds;
    g->converged = budget > 0 && rounds < o.max_sweeps;
    if ((rc = summarise(ctx, &st, &o, g)))
        goto fail;
    elsa_free(st.b);
    elsa_free(st.Q);
    elsa_free(st.T);
    elsa_free(st.work);
    *out = g;
    if (!g->converged)
        return elsa_error(ctx, ELSA_ENUMERIC,
                          "GPA did not converge in %d rotation sweeps (objective %.6g); the "
                          "result is the last iterate",
                          o.max_sweeps, g->objective);
    return ELSA_OK;
fail:
    elsa_free(st.b);
    elsa_free(st.Q);
    elsa_free(st.T);
    elsa_free(st.work);
    elsa_procrustes_gpa_free(&g);
    return rc;
}

void elsa_procrustes_gpa_fitted(const elsa_procrustes_gpa *g, const elsa_procrustes_set *s,
                                int64_t i, double *out)
{
    const int m = s->m;
    const size_t k = (size_t)s->k;
    const double *D = s->data + (size_t)i * m * k, *Q = g->rotation + i * m * m;
    double f = g->scale[i], ss = 0;
    for (size_t p = 0; p < k; p++)
        for (int b = 0; b < m; b++) {
            double t = 0;
            for (int a = 0; a < m; a++)
                t += D[a * k + p] * Q[a * m + b];
            out[p * m + b] = f * t;
            ss += f * t * f * t;
        }
    if (g->unit_size && ss > 0)
        for (size_t q = 0; q < k * m; q++)
            out[q] /= sqrt(ss);
}
