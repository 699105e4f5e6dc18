/*
 * C tests of the IvP solver: worked examples with known answers, argument checking, and
 * randomised comparison against a brute-force oracle (both methods, many cell widths,
 * with and without seeds, exact ties with integer coefficients).
 */
#include "ivp_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

#define CHECK(cond, ...)                                                                           \
    do {                                                                                           \
        checks++;                                                                                  \
        if (!(cond)) {                                                                             \
            failures++;                                                                            \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond);               \
            fprintf(stderr, __VA_ARGS__);                                                          \
            fprintf(stderr, "\n");                                                                 \
        }                                                                                          \
    } while (0)

/* deterministic generator (no global state in the library; the tests may have some) */
static unsigned long long rng_state = 88172645463325252ULL;
static unsigned long long rng(void) {
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}
static int rnd(int lo, int hi) { return lo + (int)(rng() % (unsigned long long)(hi - lo + 1)); }
static double rndf(double lo, double hi) { return lo + (hi - lo) * (double)(rng() % 1000003ULL) / 1000003.0; }

static int solve_with(const ivp_problem *p, const int32_t *seed, const ivp_options *opt, ivp_result *r) {
    size_t n = ivp_workspace_size(p, opt);
    void *ws = malloc(n ? n : 1);
    int rc = ivp_solve(p, seed, opt, ws, n, r);
    free(ws);
    return rc;
}

/* ---------------------------------------------------------------- worked example */

static void test_worked_example(void) {
    /* shared/notes/ipf-format.md §5.2: two functions, x:-5:5:11, y:0:2.5:6. Piece C's
     * exclusive low bound X4 is index 5 inclusive. Upstream optimum (0,5), 1634.375. */
    ivp_var vars[2] = {{"x", -5, 5, 11}, {"y", 0, 2.5, 6}};
    int32_t lo1[] = {0, 0, 5, 0, 5, 3}, hi1[] = {4, 5, 10, 2, 10, 5};
    double c1[] = {1.5, -0.25, 12, -2.1235, 0, 40, 0, 3, -7.5};
    int32_t lo2[] = {0, 0}, hi2[] = {10, 5};
    double c2[] = {-1, 2, 5};
    ivp_function f[2] = {{3, 1, 12.5, lo1, hi1, c1, NULL}, {1, 1, 100, lo2, hi2, c2, NULL}};
    ivp_problem p = {2, vars, 2, f};
    for (int m = 0; m < 3; m++) {
        ivp_options opt;
        memset(&opt, 0, sizeof opt);
        opt.method = (ivp_method)m;
        ivp_result r;
        CHECK(solve_with(&p, NULL, &opt, &r) == IVP_OK, "method %d", m);
        CHECK(r.found && r.index[0] == 0 && r.index[1] == 5, "method %d: point (%d,%d)", m, r.index[0], r.index[1]);
        CHECK(fabs(r.value - 1634.375) < 1e-9, "method %d: value %.17g", m, r.value);
    }
    CHECK(fabs(ivp_var_value(&vars[1], 5) - 2.5) < 1e-12, "value of y[5]");
    double mn, mx;
    CHECK(ivp_function_range(&f[1], 2, &mn, &mx) == IVP_OK && mn == -5 && mx == 15, "plane range %g..%g", mn, mx);
    /* A: 10.75..18, B: 18.765..29.3825, C (x 5..10, y 3..5): 1.5..7.5 */
    CHECK(ivp_function_range(&f[0], 2, &mn, &mx) == IVP_OK && fabs(mx - 29.3825) < 1e-12 && fabs(mn - 1.5) < 1e-12,
          "3-piece range %g..%g", mn, mx);
    ivp_function none = {0, 1, 1, lo2, hi2, c2, NULL};
    CHECK(ivp_function_range(&none, 2, &mn, &mx) == IVP_ERR_ARGUMENT, "no pieces, no range");
}

static void test_zero_slope_takes_high_end(void) {
    ivp_var vars[1] = {{"speed", 0, 4, 21}};
    int32_t lo[] = {0, 6}, hi[] = {5, 20};
    double c[] = {0, 100, 0, 100};
    ivp_function f[1] = {{2, 1, 1, lo, hi, c, NULL}};
    ivp_problem p = {1, vars, 1, f};
    for (int m = 0; m < 3; m++) {
        ivp_options opt;
        memset(&opt, 0, sizeof opt);
        opt.method = (ivp_method)m;
        ivp_result r;
        CHECK(solve_with(&p, NULL, &opt, &r) == IVP_OK, "solve");
        CHECK(r.found && r.index[0] == 20 && r.value == 100.0, "method %d: tie -> greatest index, got %d", m, r.index[0]);
    }
}

static void test_infeasible_and_empty(void) {
    ivp_var vars[1] = {{"x", 0, 9, 10}};
    int32_t lo1[] = {0}, hi1[] = {3}, lo2[] = {5}, hi2[] = {9};
    double c[] = {1, 0};
    ivp_function f[2] = {{1, 1, 1, lo1, hi1, c, NULL}, {1, 1, 1, lo2, hi2, c, NULL}};
    ivp_problem p = {1, vars, 2, f};
    for (int m = 0; m < 3; m++) {
        ivp_options opt;
        memset(&opt, 0, sizeof opt);
        opt.method = (ivp_method)m;
        ivp_result r;
        CHECK(solve_with(&p, NULL, &opt, &r) == IVP_OK && r.found == 0, "disjoint functions: no solution");
    }
    ivp_problem none = {1, vars, 0, NULL};
    ivp_result r;
    CHECK(solve_with(&none, NULL, NULL, &r) == IVP_OK && r.found == 0, "no functions: no solution");
}

static void test_argument_errors(void) {
    ivp_var vars[1] = {{"x", 0, 9, 10}};
    int32_t lo[] = {0}, hi[] = {10};
    double c[] = {1, 0};
    ivp_function f[1] = {{1, 1, 1, lo, hi, c, NULL}};
    ivp_problem p = {1, vars, 1, f};
    CHECK(ivp_validate(&p) == IVP_ERR_PIECE_BOUNDS, "hi beyond the domain");
    hi[0] = 9;
    CHECK(ivp_validate(&p) == IVP_OK, "valid");
    f[0].degree = 2;
    CHECK(ivp_validate(&p) == IVP_ERR_DEGREE, "degree 2");
    f[0].degree = 1;
    c[0] = NAN;
    CHECK(ivp_validate(&p) == IVP_ERR_NUMBER, "NaN slope");
    c[0] = 1;
    p.dim = 0;
    CHECK(ivp_validate(&p) == IVP_ERR_DIM, "dim 0");
    CHECK(ivp_workspace_size(&p, NULL) == 0, "no workspace size for an invalid problem");
    p.dim = 1;
    ivp_result r;
    char small[8];
    CHECK(ivp_solve(&p, NULL, NULL, small, sizeof small, &r) == IVP_ERR_WORKSPACE, "small workspace");
    int32_t seed[1] = {10};
    size_t n = ivp_workspace_size(&p, NULL);
    void *ws = malloc(n);
    CHECK(ivp_solve(&p, seed, NULL, ws, n, &r) == IVP_ERR_SEED, "seed outside");
    seed[0] = 3;
    CHECK(ivp_solve(&p, seed, NULL, ws, n, &r) == IVP_OK && r.index[0] == 9, "seed inside");
    /* a NaN coefficient is refused by every method, not silently solved around */
    ivp_function two[2] = {f[0], f[0]};
    ivp_problem p2 = {1, vars, 2, two};
    c[1] = NAN;
    for (int m = 0; m < 3; m++) {
        ivp_options opt;
        memset(&opt, 0, sizeof opt);
        opt.method = (ivp_method)m;
        CHECK(ivp_solve(&p, NULL, &opt, ws, n, &r) == IVP_ERR_NUMBER && r.found == 0, "NaN, k=1, method %d", m);
        size_t n2 = ivp_workspace_size(&p2, &opt);
        void *ws2 = malloc(n2);
        CHECK(ivp_solve(&p2, NULL, &opt, ws2, n2, &r) == IVP_ERR_NUMBER, "NaN, k=2, method %d", m);
        free(ws2);
    }
    c[1] = 0;
    free(ws);
    CHECK(ivp_validate(NULL) == IVP_ERR_ARGUMENT, "NULL problem");
    CHECK(strlen(ivp_strerror(IVP_ERR_SEED)) > 0, "message");
}

/* ---------------------------------------------------------------- random vs brute force */

#define MAXP 400
#define MAXF 6

typedef struct {
    int dim, k;
    ivp_var vars[IVP_MAX_DIM];
    int32_t lo[MAXF][MAXP * 4], hi[MAXF][MAXP * 4];
    double coef[MAXF][MAXP * 5];
    ivp_function f[MAXF];
    ivp_problem p;
} rproblem;

/* guillotine partition of the box into pieces */
static void split(rproblem *rp, int f, const int32_t *lo, const int32_t *hi, int depth) {
    const int dim = rp->dim;
    ivp_function *fn = &rp->f[f];
    int d = rnd(0, dim - 1);
    if (depth > 0 && hi[d] > lo[d] && fn->npieces + 2 < MAXP && rnd(0, 5) != 0) {
        int cut = rnd(lo[d], hi[d] - 1);
        int32_t a_hi[IVP_MAX_DIM], b_lo[IVP_MAX_DIM];
        memcpy(a_hi, hi, sizeof(int32_t) * (size_t)dim);
        memcpy(b_lo, lo, sizeof(int32_t) * (size_t)dim);
        a_hi[d] = cut;
        b_lo[d] = cut + 1;
        split(rp, f, lo, a_hi, depth - 1);
        split(rp, f, b_lo, hi, depth - 1);
        return;
    }
    int i = fn->npieces++;
    memcpy(&rp->lo[f][i * dim], lo, sizeof(int32_t) * (size_t)dim);
    memcpy(&rp->hi[f][i * dim], hi, sizeof(int32_t) * (size_t)dim);
}

static void random_problem(rproblem *rp, int integer, int dim, int k) {
    memset(rp, 0, sizeof *rp);
    rp->dim = dim;
    rp->k = k;
    for (int d = 0; d < dim; d++) {
        rp->vars[d].name = "v";
        rp->vars[d].points = rnd(1, dim == 1 ? 60 : dim == 2 ? 25 : 9);
        rp->vars[d].low = 0;
        rp->vars[d].high = rp->vars[d].points - 1;
    }
    for (int f = 0; f < k; f++) {
        ivp_function *fn = &rp->f[f];
        fn->degree = rnd(0, 4) == 0 ? 0 : 1;
        fn->weight = integer ? rnd(1, 4) : rndf(0.1, 100);
        fn->lo = rp->lo[f];
        fn->hi = rp->hi[f];
        fn->coef = rp->coef[f];
        int32_t lo[IVP_MAX_DIM], hi[IVP_MAX_DIM];
        for (int d = 0; d < dim; d++) {
            lo[d] = 0;
            hi[d] = rp->vars[d].points - 1;
        }
        split(rp, f, lo, hi, rnd(0, 7));
        /* sometimes drop a piece (uncovered points) or add an overlapping one */
        if (rnd(0, 6) == 0 && fn->npieces > 1) {
            int drop = rnd(0, fn->npieces - 1);
            int last = fn->npieces - 1;
            memcpy(&rp->lo[f][drop * dim], &rp->lo[f][last * dim], sizeof(int32_t) * (size_t)dim);
            memcpy(&rp->hi[f][drop * dim], &rp->hi[f][last * dim], sizeof(int32_t) * (size_t)dim);
            fn->npieces--;
        }
        if (rnd(0, 6) == 0) {
            int i = fn->npieces++;
            for (int d = 0; d < dim; d++) {
                int a = rnd(0, rp->vars[d].points - 1), b = rnd(0, rp->vars[d].points - 1);
                rp->lo[f][i * dim + d] = a < b ? a : b;
                rp->hi[f][i * dim + d] = a < b ? b : a;
            }
        }
        const int wtc = fn->degree * dim + 1;
        for (int i = 0; i < fn->npieces; i++)
            for (int c = 0; c < wtc; c++) {
                /* plateaus are common in real functions: many zero slopes */
                int zero = c < wtc - 1 && rnd(0, 2) == 0;
                rp->coef[f][i * wtc + c] = zero ? 0.0 : integer ? (double)rnd(-6, 6) : rndf(-50, 50);
            }
    }
    rp->p.dim = dim;
    rp->p.vars = rp->vars;
    rp->p.nfuncs = k;
    rp->p.funcs = rp->f;
}

typedef struct {
    int found;
    int32_t index[IVP_MAX_DIM];
    double value;
} brute_t;

static double brute_value(const rproblem *rp, const int32_t *pt, int *covered) {
    const int dim = rp->dim;
    double total = 0;
    *covered = 1;
    for (int f = 0; f < rp->k; f++) {
        const ivp_function *fn = &rp->f[f];
        const int wtc = fn->degree * dim + 1;
        double best = -INFINITY;
        for (int i = 0; i < fn->npieces; i++) {
            int in = 1;
            for (int d = 0; d < dim; d++)
                in = in && fn->lo[i * dim + d] <= pt[d] && pt[d] <= fn->hi[i * dim + d];
            if (!in) continue;
            double v = fn->weight * fn->coef[i * wtc + wtc - 1];
            if (fn->degree == 1)
                for (int d = 0; d < dim; d++) v += fn->weight * fn->coef[i * wtc + d] * pt[d];
            if (v > best) best = v;
        }
        if (best == -INFINITY) {
            *covered = 0;
            return 0;
        }
        total += best;
    }
    return total;
}

static brute_t brute(const rproblem *rp) {
    brute_t b = {0, {0}, 0};
    const int dim = rp->dim;
    int32_t pt[IVP_MAX_DIM] = {0};
    for (;;) {
        int covered;
        double v = brute_value(rp, pt, &covered);
        if (covered && (!b.found || v >= b.value)) { /* lexicographic order: ">=" keeps the greatest */
            b.found = 1;
            b.value = v;
            memcpy(b.index, pt, sizeof(int32_t) * (size_t)dim);
        }
        int d = dim - 1;
        while (d >= 0) {
            if (++pt[d] < rp->vars[d].points) break;
            pt[d] = 0;
            d--;
        }
        if (d < 0) break;
    }
    return b;
}

/* The options of one variant of a random round (variants from 3 on: random cell widths) and a
 * random seed point. */
static void variant_setup(const rproblem *rp, int variant, ivp_method method, ivp_tie tie, ivp_options *opt,
                          int32_t *seed) {
    memset(opt, 0, sizeof *opt);
    opt->method = method;
    opt->tie = tie;
    if (variant >= 3)
        for (int d = 0; d < rp->dim; d++) opt->cell_width[d] = rnd(1, rp->vars[d].points);
    for (int d = 0; d < rp->dim; d++) seed[d] = rnd(0, rp->vars[d].points - 1);
}

static void test_random_against_brute_force(int integer, int rounds) {
    static rproblem rp;
    for (int round = 0; round < rounds; round++) {
        int dim = rnd(1, 3), k = rnd(1, MAXF);
        random_problem(&rp, integer, dim, k);
        brute_t b = brute(&rp);
        for (int variant = 0; variant < 6; variant++) {
            ivp_options opt;
            int32_t seed[IVP_MAX_DIM];
            variant_setup(&rp, variant, variant == 0 ? IVP_AUTO : variant == 1 ? IVP_DENSE : IVP_BNB, IVP_TIE_LEX, &opt,
                          seed);
            ivp_result r;
            int rc = solve_with(&rp.p, variant % 2 ? seed : NULL, &opt, &r);
            CHECK(rc == IVP_OK, "round %d variant %d: rc %d", round, variant, rc);
            CHECK(r.found == b.found, "round %d variant %d: found %d vs %d", round, variant, r.found, b.found);
            if (!r.found || !b.found) continue;
            double tol = integer ? 0.0 : 1e-9 * fmax(1.0, fabs(b.value));
            CHECK(fabs(r.value - b.value) <= tol, "round %d variant %d: value %.17g vs %.17g", round, variant,
                  r.value, b.value);
            int covered;
            double at = brute_value(&rp, r.index, &covered);
            CHECK(covered && fabs(at - r.value) <= fmax(tol, 1e-9 * fabs(at)), "round %d: reported value is the point's value", round);
            if (integer) {
                int same = memcmp(r.index, b.index, sizeof(int32_t) * (size_t)dim) == 0;
                CHECK(same, "round %d variant %d (dim %d k %d): tie rule: got (%d,%d,%d) want (%d,%d,%d)", round,
                      variant, dim, k, r.index[0], dim > 1 ? r.index[1] : -1, dim > 2 ? r.index[2] : -1,
                      b.index[0], dim > 1 ? b.index[1] : -1, dim > 2 ? b.index[2] : -1);
            }
        }
    }
}

/* ---------------------------------------------------------------- the upstream tie rule */

/* A brute force of upstream's IvPProblem::solve written as upstream runs it, without pruning:
 * depth-first over function 0's pieces in order, then for each next function the pieces its
 * IvPGrid lists for the node box (cells of grid[d]+1 points, at least 2; cells marched from
 * the highest down with the last dimension fastest; pieces in order within a cell, each piece
 * listed once, in the first cell it is met), node coefficients summed node + piece; a leaf's
 * value is its maximum on the box (intercept, then d = 0..), and a later leaf replaces the
 * best only when strictly greater. */
typedef struct {
    const rproblem *rp;
    int32_t grid[MAXF][IVP_MAX_DIM];
    int has_grid[MAXF];
    int found;
    double best;
    int32_t pt[IVP_MAX_DIM];
} upstream_brute_t;

static int32_t up_width(const upstream_brute_t *u, int f, int d) {
    int32_t pts = u->rp->vars[d].points;
    int64_t w = u->has_grid[f] ? (int64_t)u->grid[f][d] + 1 : pts;
    if (w < 2) w = 2;
    if (w > pts) w = pts;
    return (int32_t)w;
}

static void up_weighted(const rproblem *rp, int f, int i, double *out) {
    const ivp_function *fn = &rp->f[f];
    const int dim = rp->dim, wtc = fn->degree * dim + 1;
    for (int d = 0; d < dim; d++) out[d] = fn->degree == 1 ? fn->weight * fn->coef[i * wtc + d] : 0.0;
    out[dim] = fn->weight * fn->coef[i * wtc + wtc - 1];
}

static void up_dfs(upstream_brute_t *u, int level, const int32_t *lo, const int32_t *hi, const double *cf) {
    const rproblem *rp = u->rp;
    const int dim = rp->dim;
    if (level == rp->k) {
        double v = cf[dim];
        int32_t pt[IVP_MAX_DIM];
        for (int d = 0; d < dim; d++) {
            pt[d] = cf[d] < 0 ? lo[d] : hi[d];
            v += cf[d] * (double)pt[d];
        }
        if (!u->found || v > u->best) {
            u->found = 1;
            u->best = v;
            memcpy(u->pt, pt, sizeof(int32_t) * (size_t)dim);
        }
        return;
    }
    const ivp_function *fn = &rp->f[level];
    int list[MAXP], n = 0;
    if (level == 0) {
        for (int i = 0; i < fn->npieces; i++) list[n++] = i;
    } else {
        /* the cells the node box overlaps, marched from the high corner */
        int32_t clo[IVP_MAX_DIM], chi[IVP_MAX_DIM], ix[IVP_MAX_DIM];
        for (int d = 0; d < dim; d++) {
            clo[d] = lo[d] / up_width(u, level, d);
            chi[d] = hi[d] / up_width(u, level, d);
            ix[d] = chi[d];
        }
        for (;;) {
            for (int i = 0; i < fn->npieces; i++) {
                int in_cell = 1, meets = 1;
                for (int d = 0; d < dim; d++) {
                    int32_t w = up_width(u, level, d);
                    int32_t a = fn->lo[i * dim + d] / w, b = fn->hi[i * dim + d] / w;
                    in_cell = in_cell && a <= ix[d] && ix[d] <= b;
                    meets = meets && fn->lo[i * dim + d] <= hi[d] && lo[d] <= fn->hi[i * dim + d];
                }
                int listed = 0;
                for (int j = 0; j < n && !listed; j++) listed = list[j] == i;
                if (in_cell && meets && !listed) list[n++] = i;
            }
            int more = 0;
            for (int d = dim - 1; d >= 0 && !more; d--) {
                if (ix[d] > clo[d]) {
                    ix[d]--;
                    more = 1;
                } else
                    ix[d] = chi[d];
            }
            if (!more) break;
        }
    }
    for (int j = 0; j < n; j++) {
        const int i = list[j];
        int32_t nlo[IVP_MAX_DIM], nhi[IVP_MAX_DIM];
        double w[IVP_MAX_DIM + 1], ncf[IVP_MAX_DIM + 1];
        int meets = 1;
        for (int d = 0; d < dim; d++) {
            nlo[d] = level == 0 || fn->lo[i * dim + d] > lo[d] ? fn->lo[i * dim + d] : lo[d];
            nhi[d] = level == 0 || fn->hi[i * dim + d] < hi[d] ? fn->hi[i * dim + d] : hi[d];
            meets = meets && nlo[d] <= nhi[d];
        }
        if (!meets) continue;
        up_weighted(rp, level, i, w);
        for (int d = 0; d <= dim; d++) ncf[d] = level == 0 ? w[d] : cf[d] + w[d];
        up_dfs(u, level + 1, nlo, nhi, ncf);
    }
}

static void test_upstream_rule_against_brute_force(int integer, int rounds) {
    static rproblem rp;
    static upstream_brute_t u;
    for (int round = 0; round < rounds; round++) {
        int dim = rnd(1, 3), k = rnd(1, 4);
        random_problem(&rp, integer, dim, k);
        memset(&u, 0, sizeof u);
        u.rp = &rp;
        for (int f = 0; f < k; f++) {
            u.has_grid[f] = rnd(0, 2) != 0;
            for (int d = 0; d < dim; d++) u.grid[f][d] = rnd(-1, rp.vars[d].points);
            rp.f[f].grid = u.has_grid[f] ? u.grid[f] : NULL;
        }
        int32_t none[IVP_MAX_DIM] = {0};
        double zero[IVP_MAX_DIM + 1] = {0};
        up_dfs(&u, 0, none, none, zero);
        for (int variant = 0; variant < 5; variant++) {
            ivp_options opt;
            int32_t seed[IVP_MAX_DIM];
            variant_setup(&rp, variant, variant == 0 ? IVP_AUTO : IVP_BNB, IVP_TIE_UPSTREAM, &opt, seed);
            ivp_result r;
            int rc = solve_with(&rp.p, variant % 2 ? seed : NULL, &opt, &r);
            CHECK(rc == IVP_OK, "upstream round %d variant %d: rc %d", round, variant, rc);
            CHECK(r.found == u.found, "upstream round %d variant %d: found %d vs %d", round, variant, r.found,
                  u.found);
            if (!r.found || !u.found) continue;
            /* the same arithmetic as upstream: the very same bits, and the same point */
            CHECK(r.value == u.best, "upstream round %d variant %d: value %.17g vs %.17g", round, variant, r.value,
                  u.best);
            CHECK(memcmp(r.index, u.pt, sizeof(int32_t) * (size_t)dim) == 0,
                  "upstream round %d variant %d (dim %d k %d): got (%d,%d,%d) want (%d,%d,%d)", round, variant, dim,
                  k, r.index[0], dim > 1 ? r.index[1] : -1, dim > 2 ? r.index[2] : -1, u.pt[0],
                  dim > 1 ? u.pt[1] : -1, dim > 2 ? u.pt[2] : -1);
        }
        for (int f = 0; f < k; f++) rp.f[f].grid = NULL;
    }
    /* dense evaluation works on points, so it cannot follow the upstream rule */
    ivp_options dense;
    memset(&dense, 0, sizeof dense);
    dense.tie = IVP_TIE_UPSTREAM;
    dense.method = IVP_DENSE;
    CHECK(ivp_workspace_size(&rp.p, &dense) == 0, "dense + upstream tie rule is refused");
}

static void test_upstream_tie_takes_the_first_piece(void) {
    /* the helm's speed ZAIC around a summit between two grid points: equal maxima in two
     * pieces; upstream keeps the first piece's corner, the lexicographic rule the higher one */
    ivp_var vars[1] = {{"speed", 0, 4, 21}};
    int32_t lo[] = {4, 7}, hi[] = {6, 9};
    double c[] = {1, 94, -1, 107}; /* 100 at index 6 and at index 7 */
    ivp_function f[1] = {{2, 1, 1, lo, hi, c, NULL}};
    ivp_function g[2] = {{2, 1, 1, lo, hi, c, NULL}, {2, 1, 1, lo, hi, c, NULL}};
    ivp_problem one = {1, vars, 1, f}, two = {1, vars, 2, g};
    ivp_options opt;
    memset(&opt, 0, sizeof opt);
    ivp_result r;
    CHECK(solve_with(&one, NULL, &opt, &r) == IVP_OK && r.index[0] == 7, "lex rule: index 7, got %d", r.index[0]);
    opt.tie = IVP_TIE_UPSTREAM;
    CHECK(solve_with(&one, NULL, &opt, &r) == IVP_OK && r.index[0] == 6, "upstream: index 6, got %d", r.index[0]);
    CHECK(solve_with(&two, NULL, &opt, &r) == IVP_OK && r.index[0] == 6 && r.value == 200.0,
          "upstream, two functions: index 6, got %d", r.index[0]);
    opt.tie = (ivp_tie)7;
    CHECK(ivp_workspace_size(&one, &opt) == 0, "an unknown tie rule is refused");
}

static void test_workspace_reuse(void) {
    /* one buffer sized for the larger problem serves a smaller one */
    static rproblem big, small;
    random_problem(&big, 1, 2, 5);
    random_problem(&small, 1, 2, 2);
    size_t nb = ivp_workspace_size(&big.p, NULL), ns = ivp_workspace_size(&small.p, NULL);
    size_t n = nb > ns ? nb : ns;
    void *ws = malloc(n);
    ivp_result r1, r2;
    CHECK(ivp_solve(&big.p, NULL, NULL, ws, n, &r1) == IVP_OK, "big");
    CHECK(ivp_solve(&small.p, NULL, NULL, ws, n, &r2) == IVP_OK, "small");
    ivp_result again;
    CHECK(ivp_solve(&big.p, NULL, NULL, ws, n, &again) == IVP_OK && again.value == r1.value &&
              memcmp(again.index, r1.index, sizeof r1.index) == 0,
          "same answer from a reused workspace");
    free(ws);
}

int main(void) {
    test_worked_example();
    test_zero_slope_takes_high_end();
    test_infeasible_and_empty();
    test_argument_errors();
    test_workspace_reuse();
    test_random_against_brute_force(1, 1500);
    test_random_against_brute_force(0, 500);
    test_upstream_tie_takes_the_first_piece();
    test_upstream_rule_against_brute_force(1, 1500);
    test_upstream_rule_against_brute_force(0, 500);
    printf("solver tests: %d checks, %d failures\n", checks, failures);
    return failures ? 1 : 0;
}
