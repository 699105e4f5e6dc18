/*
 * run_problems: solve dumped problems (text, one per file) with every method and several
 * seeds, and compare with the expected optimum recorded in the file. Used to run the shared
 * problem set under the sanitizers and valgrind (`make test-problems DUMP=dir`), and with
 * `-t N` to time N solves per problem (for profiling the library alone).
 *
 * Dump format (written by benchmarks/solver.py --dump DIR), whitespace separated:
 *   dim k  points[dim]
 *   per function: npieces weight, then per piece lo[dim] hi[dim] coef[dim+1]
 *   nexpected value... (any of these optimum values is accepted)
 *   unique(0/1) index[dim]
 */
#include "ivp_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
    ivp_var vars[IVP_MAX_DIM];
    ivp_function *funcs;
    int32_t *lo, *hi;
    double *coef;
    ivp_problem p;
    int nexpected;
    double expected[4];
    int unique;
    int32_t index[IVP_MAX_DIM];
} loaded_t;

static int load(const char *path, loaded_t *L) {
    FILE *fp = fopen(path, "r");
    if (!fp) return -1;
    memset(L, 0, sizeof *L);
    int dim, k;
    if (fscanf(fp, "%d %d", &dim, &k) != 2 || dim < 1 || dim > IVP_MAX_DIM || k < 0) goto bad;
    for (int d = 0; d < dim; d++) {
        if (fscanf(fp, "%d", &L->vars[d].points) != 1) goto bad;
        L->vars[d].name = "";
        L->vars[d].high = L->vars[d].points - 1;
    }
    /* two passes would be tidier; a generous growable buffer is simpler */
    size_t cap = 1024, used = 0;
    L->lo = malloc(cap * (size_t)dim * sizeof(int32_t));
    L->hi = malloc(cap * (size_t)dim * sizeof(int32_t));
    L->coef = malloc(cap * (size_t)(dim + 1) * sizeof(double));
    L->funcs = calloc((size_t)(k ? k : 1), sizeof(ivp_function));
    int32_t *counts = calloc((size_t)(k ? k : 1), sizeof(int32_t));
    for (int f = 0; f < k; f++) {
        if (fscanf(fp, "%d %lf", &counts[f], &L->funcs[f].weight) != 2) goto bad_counts;
        for (int i = 0; i < counts[f]; i++) {
            if (used == cap) {
                cap *= 2;
                L->lo = realloc(L->lo, cap * (size_t)dim * sizeof(int32_t));
                L->hi = realloc(L->hi, cap * (size_t)dim * sizeof(int32_t));
                L->coef = realloc(L->coef, cap * (size_t)(dim + 1) * sizeof(double));
            }
            for (int d = 0; d < dim; d++)
                if (fscanf(fp, "%d", &L->lo[used * (size_t)dim + (size_t)d]) != 1) goto bad_counts;
            for (int d = 0; d < dim; d++)
                if (fscanf(fp, "%d", &L->hi[used * (size_t)dim + (size_t)d]) != 1) goto bad_counts;
            for (int c = 0; c <= dim; c++)
                if (fscanf(fp, "%lf", &L->coef[used * (size_t)(dim + 1) + (size_t)c]) != 1) goto bad_counts;
            used++;
        }
    }
    if (fscanf(fp, "%d", &L->nexpected) != 1 || L->nexpected < 1 || L->nexpected > 4) goto bad_counts;
    for (int e = 0; e < L->nexpected; e++)
        if (fscanf(fp, "%lf", &L->expected[e]) != 1) goto bad_counts;
    if (fscanf(fp, "%d", &L->unique) != 1) goto bad_counts;
    for (int d = 0; d < dim; d++)
        if (fscanf(fp, "%d", &L->index[d]) != 1) goto bad_counts;
    size_t at = 0;
    for (int f = 0; f < k; f++) {
        L->funcs[f].npieces = counts[f];
        L->funcs[f].degree = 1;
        L->funcs[f].lo = L->lo + at * (size_t)dim;
        L->funcs[f].hi = L->hi + at * (size_t)dim;
        L->funcs[f].coef = L->coef + at * (size_t)(dim + 1);
        at += (size_t)counts[f];
    }
    free(counts);
    fclose(fp);
    L->p.dim = dim;
    L->p.vars = L->vars;
    L->p.nfuncs = k;
    L->p.funcs = L->funcs;
    return 0;
bad_counts:
    free(counts);
bad:
    fclose(fp);
    return -2;
}

static void unload(loaded_t *L) {
    free(L->lo);
    free(L->hi);
    free(L->coef);
    free(L->funcs);
}

static double now_us(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e6 + (double)t.tv_nsec / 1e3;
}

int main(int argc, char **argv) {
    int reps = 0, first = 1;
    if (argc > 2 && strcmp(argv[1], "-t") == 0) {
        reps = atoi(argv[2]);
        first = 3;
    }
    int bad = 0, total = 0;
    for (int a = first; a < argc; a++) {
        loaded_t L;
        if (load(argv[a], &L) != 0) {
            fprintf(stderr, "%s: cannot read the dump\n", argv[a]);
            bad++;
            continue;
        }
        total++;
        if (reps > 0) {
            size_t n = ivp_workspace_size(&L.p, NULL);
            void *ws = malloc(n);
            ivp_result r;
            double t0 = now_us();
            for (int i = 0; i < reps; i++) ivp_solve(&L.p, NULL, NULL, ws, n, &r);
            printf("%s: %.2f us per solve, value %.17g\n", argv[a], (now_us() - t0) / reps, r.value);
            free(ws);
            unload(&L);
            continue;
        }
        int32_t seeds[3][IVP_MAX_DIM];
        for (int d = 0; d < L.p.dim; d++) {
            seeds[0][d] = 0;
            seeds[1][d] = L.vars[d].points - 1;
            seeds[2][d] = L.index[d];
        }
        for (int m = 0; m < 3; m++) {
            int64_t points = 1;
            for (int d = 0; d < L.p.dim; d++) points *= L.vars[d].points;
            if (m == IVP_DENSE && points > 2000000) continue;
            for (int s = -1; s < 3; s++) {
                ivp_options opt;
                memset(&opt, 0, sizeof opt);
                opt.method = (ivp_method)m;
                size_t n = ivp_workspace_size(&L.p, &opt);
                void *ws = malloc(n);
                ivp_result r;
                int rc = ivp_solve(&L.p, s < 0 ? NULL : seeds[s], &opt, ws, n, &r);
                free(ws);
                int ok = rc == IVP_OK && r.found;
                int value_ok = 0;
                for (int e = 0; ok && e < L.nexpected; e++)
                    value_ok |= fabs(r.value - L.expected[e]) <= 1e-9 * fmax(1.0, fabs(L.expected[e]));
                ok = ok && value_ok;
                if (ok && L.unique && L.nexpected == 1)
                    ok = memcmp(r.index, L.index, sizeof(int32_t) * (size_t)L.p.dim) == 0;
                if (!ok) {
                    bad++;
                    fprintf(stderr, "%s: method %d seed %d: rc %d value %.17g (expected %.17g)\n", argv[a], m, s, rc,
                            r.value, L.expected[0]);
                }
            }
        }
        unload(&L);
    }
    if (reps == 0) printf("run_problems: %d problem(s), %d mismatch(es)\n", total, bad);
    return bad ? 1 : 0;
}
