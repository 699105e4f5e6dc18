/*
 * ivp_solver.c — exact maximisation of a weighted sum of piecewise-linear IvP functions.
 *
 * Two methods, one answer (see ivp_solver.h for the two tie rules; the upstream one is
 * decided per leaf in offer_upstream and is served by branch and bound only):
 *
 *  - Branch and bound over piece intersections, localised by a cell partition. The grid is
 *    cut into equal power-of-two cells; for every function and cell we record the pieces
 *    overlapping the cell, each with its maximum clipped to the cell, and an upper bound of
 *    the function on the cell (the best of those). The sum of a cell's per-function bounds
 *    bounds the whole problem on that cell, which is far tighter than the sum of global
 *    maxima the upstream helm uses. The seed and the best cell open the search so the
 *    incumbent is strong early; the other cells follow in decreasing (lexicographic) order
 *    and most are pruned by their bound. Inside a cell, candidate lists are sorted by their
 *    cell maximum (lazily, only for searched cells), functions with a single overlapping
 *    piece are folded into the root box, the others are branched on in order of increasing
 *    candidate count, every node is bounded by the exact maximum of the summed linear
 *    function on its box plus the remaining functions' cell bounds, and a scan stops at the
 *    first candidate whose cell maximum cannot lift the node to the incumbent.
 *
 *  - Dense evaluation: paint every function onto the grid and scan. Chosen by IVP_AUTO when
 *    the grid is small compared with the number of pieces (e.g. 1-D problems with thousands
 *    of tiny pieces), where painting costs less than building the cell tables.
 *
 * Everything lives in the caller's workspace; the layout is computed by plan_layout() from
 * the problem alone, so ivp_workspace_size() and ivp_solve() agree byte for byte.
 */
#include "ivp_solver.h"

#include <math.h>
#include <string.h>

#define ALIGNMENT 16
#define SLACK_RELATIVE 1e-12
/* The cell table costs memory k * cells; cap it (it only shapes work, not the answer). */
#define MAX_CELLS_PER_PIECE 4
#define CELLS_PER_K2 2
#define PIECES_PER_CELL 32
#define MAX_CELLS (1 << 20)
/* Dense evaluation is chosen when k * points <= DENSE_PER_PIECE * pieces + DENSE_BASE. */
#define DENSE_PER_PIECE 6
#define DENSE_BASE 4096
#define MAX_DENSE_POINTS (1 << 22)

/* A candidate piece of a function in a cell, with its maximum on the cell. */
typedef struct {
    double bound;
    int32_t cand;
} scored_t;

typedef struct {
    int32_t dim;
    int32_t k;
    int32_t pts[IVP_MAX_DIM];
    int64_t npoints;
    int64_t total_pieces;
    int method;
    int upstream; /* IVP_TIE_UPSTREAM */
    /* branch and bound */
    int32_t shift[IVP_MAX_DIM]; /* cells are 2^shift points wide: index >> shift = cell */
    int32_t width[IVP_MAX_DIM];
    int32_t ncell[IVP_MAX_DIM];
    int64_t cstride[IVP_MAX_DIM];
    int64_t ncells;
    int64_t overlaps;
    /* workspace layout: byte offsets */
    size_t off_scoef, off_pbase, off_ub, off_coff, off_cursor, off_cand, off_total;
    size_t off_box, off_cf, off_order, off_sub;
    size_t off_chosen, off_key; /* upstream tie rule: the piece chosen per function; two keys */
    size_t off_acc, off_scratch;
    size_t bytes;
} plan_t;

/* ------------------------------------------------------------------------------------ */

const char *ivp_strerror(int code) {
    switch (code) {
    case IVP_OK: return "ok";
    case IVP_ERR_DIM: return "the domain must have 1 to 16 variables";
    case IVP_ERR_POINTS: return "a domain variable has fewer than 1 point";
    case IVP_ERR_PIECE_BOUNDS: return "a piece interval is empty or outside the domain";
    case IVP_ERR_DEGREE: return "a function degree is not 0 or 1";
    case IVP_ERR_NUMBER: return "a weight or coefficient is not a finite number";
    case IVP_ERR_WORKSPACE: return "the workspace is smaller than ivp_workspace_size()";
    case IVP_ERR_ARGUMENT: return "a required pointer is NULL or a count is negative";
    case IVP_ERR_SEED: return "the seed point is outside the domain";
    case IVP_ERR_TOO_LARGE: return "the problem is too large for the solver's index types";
    case IVP_ERR_OPTIONS: return "unknown tie rule, or dense evaluation asked for with the upstream tie rule";
    default: return "unknown error";
    }
}

int ivp_function_range(const ivp_function *fn, int32_t dim, double *min_value, double *max_value) {
    if (fn == NULL || min_value == NULL || max_value == NULL || fn->npieces < 1 || dim < 1 || dim > IVP_MAX_DIM ||
        fn->lo == NULL || fn->hi == NULL || fn->coef == NULL)
        return IVP_ERR_ARGUMENT;
    if (fn->degree != 0 && fn->degree != 1) return IVP_ERR_DEGREE;
    const int32_t wtc = fn->degree * dim + 1;
    double lowest = INFINITY, highest = -INFINITY;
    for (int32_t i = 0; i < fn->npieces; i++) {
        const double *c = fn->coef + (int64_t)i * wtc;
        const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
        double top = c[wtc - 1], bottom = c[wtc - 1];
        for (int32_t d = 0; d < dim && fn->degree == 1; d++) {
            top += c[d] * (double)(c[d] < 0.0 ? lo[d] : hi[d]);
            bottom += c[d] * (double)(c[d] > 0.0 ? lo[d] : hi[d]);
        }
        if (!isfinite(top) || !isfinite(bottom)) return IVP_ERR_NUMBER;
        if (top > highest) highest = top;
        if (bottom < lowest) lowest = bottom;
    }
    *min_value = lowest;
    *max_value = highest;
    return IVP_OK;
}

double ivp_var_value(const ivp_var *var, int32_t index) {
    if (var->points <= 1) return var->low;
    return var->low + (double)index * ((var->high - var->low) / (double)(var->points - 1));
}

/* The O(k) part of validation: shape, pointers, degrees, weights. Piece bounds are checked
 * by the planning pass over the pieces and coefficients by the weighting pass, so a solve
 * reads every piece as few times as possible. */
static int check_shape(const ivp_problem *p) {
    if (p == NULL) return IVP_ERR_ARGUMENT;
    if (p->dim < 1 || p->dim > IVP_MAX_DIM) return IVP_ERR_DIM;
    if (p->vars == NULL || p->nfuncs < 0 || (p->nfuncs > 0 && p->funcs == NULL)) return IVP_ERR_ARGUMENT;
    for (int32_t d = 0; d < p->dim; d++)
        if (p->vars[d].points < 1) return IVP_ERR_POINTS;
    int64_t total = 0;
    for (int32_t f = 0; f < p->nfuncs; f++) {
        const ivp_function *fn = &p->funcs[f];
        if (fn->npieces < 0) return IVP_ERR_ARGUMENT;
        if (fn->degree != 0 && fn->degree != 1) return IVP_ERR_DEGREE;
        if (!isfinite(fn->weight)) return IVP_ERR_NUMBER;
        if (fn->npieces > 0 && (fn->lo == NULL || fn->hi == NULL || fn->coef == NULL)) return IVP_ERR_ARGUMENT;
        total += fn->npieces;
        if (total > INT32_MAX / (IVP_MAX_DIM + 1)) return IVP_ERR_TOO_LARGE;
    }
    return IVP_OK;
}

static int check_bounds(const ivp_problem *p) {
    const int32_t dim = p->dim;
    for (int32_t f = 0; f < p->nfuncs; f++) {
        const ivp_function *fn = &p->funcs[f];
        const int32_t *lo = fn->lo, *hi = fn->hi;
        for (int32_t i = 0; i < fn->npieces; i++, lo += dim, hi += dim)
            for (int32_t d = 0; d < dim; d++)
                if (lo[d] < 0 || lo[d] > hi[d] || hi[d] >= p->vars[d].points) return IVP_ERR_PIECE_BOUNDS;
    }
    return IVP_OK;
}

int ivp_validate(const ivp_problem *p) {
    int rc = check_shape(p);
    if (rc == IVP_OK) rc = check_bounds(p);
    if (rc != IVP_OK) return rc;
    for (int32_t f = 0; f < p->nfuncs; f++) {
        const ivp_function *fn = &p->funcs[f];
        const int64_t n = (int64_t)fn->npieces * (fn->degree * p->dim + 1);
        for (int64_t c = 0; c < n; c++)
            if (!isfinite(fn->coef[c])) return IVP_ERR_NUMBER;
    }
    return IVP_OK;
}

/* ------------------------------------------------------------------------------------ */
/* Planning: method, cell widths and workspace layout, all from the problem alone.       */

static size_t take(size_t *cursor, size_t bytes) {
    size_t at = (*cursor + (ALIGNMENT - 1)) & ~(size_t)(ALIGNMENT - 1);
    *cursor = at + bytes;
    return at;
}

/* Cells are powers of two wide, so a cell coordinate is a shift, not a division. */
static int32_t shift_for(int64_t width) {
    int32_t sh = 0;
    while (sh < 30 && ((int64_t)1 << (sh + 1)) <= width) sh++;
    return sh;
}

/* Initial cell width per dimension: the harmonic-mean piece width (it follows the small
 * pieces, which are the ones that make branching wide), rounded up to a power of two. */
static void auto_shifts(const ivp_problem *p, plan_t *pl) {
    const int32_t dim = pl->dim;
    double inv_sum[IVP_MAX_DIM] = {0};
    for (int32_t f = 0; f < p->nfuncs; f++) {
        const ivp_function *fn = &p->funcs[f];
        for (int32_t i = 0; i < fn->npieces; i++)
            for (int32_t d = 0; d < dim; d++)
                inv_sum[d] += 1.0 / (double)(fn->hi[(int64_t)i * dim + d] - fn->lo[(int64_t)i * dim + d] + 1);
    }
    for (int32_t d = 0; d < dim; d++) {
        double mean_width = inv_sum[d] > 0.0 ? (double)pl->total_pieces / inv_sum[d] : (double)pl->pts[d];
        pl->shift[d] = shift_for((int64_t)mean_width);
        if (((int64_t)1 << pl->shift[d]) < (int64_t)mean_width) pl->shift[d]++;
    }
}

static int64_t count_cells(plan_t *pl) {
    int64_t n = 1;
    for (int32_t d = 0; d < pl->dim; d++) {
        const int64_t w = (int64_t)1 << pl->shift[d];
        pl->width[d] = (int32_t)(w > pl->pts[d] ? pl->pts[d] : w);
        pl->ncell[d] = ((pl->pts[d] - 1) >> pl->shift[d]) + 1;
        n *= pl->ncell[d];
        if (n > ((int64_t)1 << 40)) n = (int64_t)1 << 40; /* saturate; capped below */
    }
    return n;
}

static int plan_layout(const ivp_problem *p, const ivp_options *opt, plan_t *pl) {
    int rc = check_shape(p);
    if (rc == IVP_OK) rc = check_bounds(p);
    if (rc != IVP_OK) return rc;
    memset(pl, 0, sizeof *pl);
    const int32_t dim = p->dim;
    pl->dim = dim;
    pl->k = p->nfuncs;
    pl->npoints = 1;
    for (int32_t d = 0; d < dim; d++) {
        pl->pts[d] = p->vars[d].points;
        pl->npoints *= pl->pts[d];
        if (pl->npoints > ((int64_t)1 << 50)) pl->npoints = (int64_t)1 << 50;
    }
    for (int32_t f = 0; f < p->nfuncs; f++) pl->total_pieces += p->funcs[f].npieces;

    ivp_method method = opt ? opt->method : IVP_AUTO;
    const ivp_tie tie = opt ? opt->tie : IVP_TIE_LEX;
    if (tie != IVP_TIE_LEX && tie != IVP_TIE_UPSTREAM) return IVP_ERR_OPTIONS;
    pl->upstream = tie == IVP_TIE_UPSTREAM;
    if (pl->upstream && method == IVP_DENSE) return IVP_ERR_OPTIONS; /* points, not leaves */
    if (pl->upstream && method == IVP_AUTO) method = IVP_BNB;
    if (method == IVP_AUTO) {
        double dense_work = (double)pl->k * (double)pl->npoints;
        double limit = (double)DENSE_PER_PIECE * (double)pl->total_pieces + DENSE_BASE;
        method = (pl->k > 1 && pl->npoints <= MAX_DENSE_POINTS && dense_work <= limit) ? IVP_DENSE : IVP_BNB;
    }
    if (method == IVP_DENSE && pl->npoints > MAX_DENSE_POINTS) return IVP_ERR_TOO_LARGE;
    if (method != IVP_DENSE && method != IVP_BNB) return IVP_ERR_ARGUMENT;
    pl->method = method;

    size_t cur = 0;
    const size_t stride = (size_t)dim + 1;
    pl->off_scoef = take(&cur, (size_t)pl->total_pieces * stride * sizeof(double));
    pl->off_pbase = take(&cur, ((size_t)pl->k + 1) * sizeof(int32_t));
    if (method == IVP_DENSE) {
        pl->off_acc = take(&cur, (size_t)pl->npoints * sizeof(double));
        pl->off_scratch = take(&cur, (size_t)pl->npoints * sizeof(double));
        pl->bytes = cur + ALIGNMENT;
        return IVP_OK;
    }

    int user_widths = 0;
    for (int32_t d = 0; d < dim; d++) {
        if (opt && opt->cell_width[d] < 0) return IVP_ERR_ARGUMENT;
        if (opt && opt->cell_width[d] > 0) user_widths = 1;
    }
    int64_t ncells;
    if (user_widths) {
        for (int32_t d = 0; d < dim; d++) {
            int32_t w = opt->cell_width[d] > 0 ? opt->cell_width[d] : pl->pts[d];
            int32_t sh = shift_for(w);
            if (((int64_t)1 << sh) < w) sh++; /* round up to a power of two */
            pl->shift[d] = sh;
        }
        ncells = count_cells(pl);
        if (ncells > MAX_CELLS) return IVP_ERR_TOO_LARGE;
    } else {
        /* Finer cells give tighter bounds but cost table work per function; the sweet spot
         * measured on helm problems grows like k^2 cells, and functions with very many small
         * pieces (long candidate lists) want at least one cell per PIECES_PER_CELL pieces. */
        int64_t cap = CELLS_PER_K2 * (int64_t)pl->k * pl->k;
        if (cap < pl->total_pieces / PIECES_PER_CELL) cap = pl->total_pieces / PIECES_PER_CELL;
        if (cap > MAX_CELLS_PER_PIECE * pl->total_pieces) cap = MAX_CELLS_PER_PIECE * pl->total_pieces;
        if (cap > MAX_CELLS) cap = MAX_CELLS;
        if (cap < 1 || pl->k <= 1) cap = 1;
        if (cap == 1)
            for (int32_t d = 0; d < dim; d++) pl->shift[d] = shift_for(pl->pts[d]) + 1;
        else
            auto_shifts(p, pl);
        ncells = count_cells(pl);
        while (ncells > cap) {
            /* Coarsen the dimension with the most cells: deterministic, keeps cells boxy. */
            int32_t widest = 0;
            for (int32_t d = 1; d < dim; d++)
                if (pl->ncell[d] > pl->ncell[widest]) widest = d;
            pl->shift[widest]++;
            ncells = count_cells(pl);
        }
    }
    pl->ncells = ncells;
    pl->cstride[dim - 1] = 1;
    for (int32_t d = dim - 2; d >= 0; d--) pl->cstride[d] = pl->cstride[d + 1] * pl->ncell[d + 1];

    int64_t overlaps = ncells == 1 ? pl->total_pieces : 0;
    for (int32_t f = 0; f < p->nfuncs && ncells > 1; f++) {
        const ivp_function *fn = &p->funcs[f];
        for (int32_t i = 0; i < fn->npieces; i++) {
            int64_t n = 1;
            for (int32_t d = 0; d < dim; d++) {
                const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
                n *= (hi[d] >> pl->shift[d]) - (lo[d] >> pl->shift[d]) + 1;
            }
            overlaps += n;
            if (overlaps > INT32_MAX) return IVP_ERR_TOO_LARGE;
        }
    }
    pl->overlaps = overlaps;
    const size_t kc = (size_t)pl->k * (size_t)ncells;
    if ((int64_t)kc + 1 > INT32_MAX) return IVP_ERR_TOO_LARGE;
    pl->off_ub = take(&cur, kc * sizeof(double));
    pl->off_coff = take(&cur, (kc + 1) * sizeof(int32_t));
    pl->off_cursor = take(&cur, kc * sizeof(int32_t));
    pl->off_cand = take(&cur, (size_t)overlaps * sizeof(scored_t));
    pl->off_total = take(&cur, (size_t)ncells * sizeof(double));
    pl->off_box = take(&cur, ((size_t)pl->k + 1) * 2 * (size_t)dim * sizeof(int32_t));
    pl->off_cf = take(&cur, ((size_t)pl->k + 1) * stride * sizeof(double));
    pl->off_order = take(&cur, ((size_t)pl->k + 1) * sizeof(int32_t));
    pl->off_sub = take(&cur, ((size_t)pl->k + 1) * sizeof(double));
    pl->off_chosen = take(&cur, ((size_t)pl->k + 1) * sizeof(int32_t));
    pl->off_key = take(&cur, 2 * ((size_t)pl->k + 1) * stride * sizeof(int32_t));
    pl->bytes = cur + ALIGNMENT;
    return IVP_OK;
}

size_t ivp_workspace_size(const ivp_problem *problem, const ivp_options *options) {
    plan_t pl;
    if (plan_layout(problem, options, &pl) != IVP_OK) return 0;
    return pl.bytes;
}

/* ------------------------------------------------------------------------------------ */
/* Shared helpers                                                                         */

/* a > b in lexicographic order, dimension 0 most significant. */
static int lex_greater(const int32_t *a, const int32_t *b, int32_t dim) {
    for (int32_t d = 0; d < dim; d++)
        if (a[d] != b[d]) return a[d] > b[d];
    return 0;
}

/* Weighted coefficients in one layout (dim slopes + intercept) whatever the degree; also
 * each function's global maximum (the bound of a single-cell plan, in fmax[f]) and the value
 * scale used for the pruning slack. IVP_ERR_NUMBER if a product is not finite. */
static int scale_coefficients(const ivp_problem *p, const plan_t *pl, double *scoef, int32_t *pbase,
                              double *fmax, double *scale_out) {
    const int32_t dim = pl->dim;
    const int64_t stride = dim + 1;
    int32_t base = 0;
    double scale = 0.0;
    for (int32_t f = 0; f < p->nfuncs; f++) {
        const ivp_function *fn = &p->funcs[f];
        pbase[f] = base;
        double best = -INFINITY, magnitude = 0.0;
        for (int32_t i = 0; i < fn->npieces; i++) {
            double *out = scoef + (int64_t)(base + i) * stride;
            const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
            if (fn->degree == 1) {
                const double *in = fn->coef + (int64_t)i * stride;
                for (int32_t c = 0; c <= dim; c++) out[c] = fn->weight * in[c];
            } else {
                for (int32_t d = 0; d < dim; d++) out[d] = 0.0;
                out[dim] = fn->weight * fn->coef[i];
            }
            double top = out[dim], size = fabs(out[dim]);
            for (int32_t d = 0; d < dim; d++) {
                top += out[d] * (double)(out[d] < 0.0 ? lo[d] : hi[d]);
                size += fabs(out[d]) * (double)(pl->pts[d] - 1);
            }
            if (!isfinite(size)) return IVP_ERR_NUMBER; /* NaN or inf in, or overflow */
            if (top > best) best = top;
            if (size > magnitude) magnitude = size;
        }
        if (fmax) fmax[f] = best;
        scale += magnitude;
        base += fn->npieces;
    }
    pbase[p->nfuncs] = base;
    if (scale_out) *scale_out = scale;
    return IVP_OK;
}

/* Maximum of c + sum s_d x_d over the box, and the lexicographically greatest point
 * attaining it (zero slope -> high end). Summation order: intercept, then d = 0.. . */
static double box_max(const double *cf, const int32_t *lo, const int32_t *hi, int32_t dim, int32_t *pt) {
    double v = cf[dim];
    for (int32_t d = 0; d < dim; d++) {
        const int32_t x = cf[d] < 0.0 ? lo[d] : hi[d];
        if (pt) pt[d] = x;
        v += cf[d] * (double)x;
    }
    return v;
}

typedef struct {
    int have;
    double best;
    double slack;
    int32_t inc[IVP_MAX_DIM];
    int64_t nodes, leaves, cells_searched;
    /* IVP_TIE_UPSTREAM: the incumbent leaf's search key and room for a candidate's, keylen
     * entries each (see offer_upstream) */
    int upstream;
    int32_t keylen;
    int32_t *key, *cand_key;
} incumbent_t;

/* Could a region with this upper bound and this lexicographically greatest point hold
 * something the tie rule prefers to the incumbent? Under the upstream rule a region within
 * the slack is always explored: its leaves' values are compared exactly, as upstream does. */
static int worth_exploring(const incumbent_t *inc, double bound, const int32_t *region_max, int32_t dim) {
    if (!inc->have) return 1;
    if (bound > inc->best + inc->slack) return 1;
    if (bound < inc->best - inc->slack) return 0;
    return inc->upstream || lex_greater(region_max, inc->inc, dim);
}

static void offer(incumbent_t *inc, double v, const int32_t *pt, int32_t dim) {
    inc->leaves++;
    if (!inc->have || v > inc->best || (v == inc->best && lex_greater(pt, inc->inc, dim))) {
        inc->have = 1;
        inc->best = v;
        memcpy(inc->inc, pt, (size_t)dim * sizeof(int32_t));
    }
}

/* A candidate leaf under the upstream rule: a greater value wins; an equal value wins only
 * with a smaller key (met earlier by upstream's depth-first search). */
static void offer_keyed(incumbent_t *inc, double v, const int32_t *pt, int32_t dim) {
    inc->leaves++;
    int wins = !inc->have || v > inc->best;
    if (!wins && v == inc->best) {
        for (int32_t i = 0; i < inc->keylen; i++)
            if (inc->cand_key[i] != inc->key[i]) {
                wins = inc->cand_key[i] < inc->key[i];
                break;
            }
    }
    if (wins) {
        inc->have = 1;
        inc->best = v;
        memcpy(inc->inc, pt, (size_t)dim * sizeof(int32_t));
        memcpy(inc->key, inc->cand_key, (size_t)inc->keylen * sizeof(int32_t));
    }
}

/* ------------------------------------------------------------------------------------ */
/* Dense evaluation                                                                       */

static void paint_max(double *grid, const plan_t *pl, const int32_t *lo, const int32_t *hi, const double *cf) {
    const int32_t dim = pl->dim;
    int64_t stride[IVP_MAX_DIM];
    stride[dim - 1] = 1;
    for (int32_t d = dim - 2; d >= 0; d--) stride[d] = stride[d + 1] * pl->pts[d + 1];
    int32_t ix[IVP_MAX_DIM];
    for (int32_t d = 0; d < dim; d++) ix[d] = lo[d];
    const int32_t last = dim - 1;
    const double s_last = cf[last];
    for (;;) {
        double base = cf[dim];
        int64_t at = 0;
        for (int32_t d = 0; d < last; d++) {
            base += cf[d] * (double)ix[d];
            at += ix[d] * stride[d];
        }
        double *row = grid + at;
        for (int32_t j = lo[last]; j <= hi[last]; j++) {
            const double v = base + s_last * (double)j;
            if (v > row[j]) row[j] = v;
        }
        int32_t d = last - 1;
        while (d >= 0) {
            if (++ix[d] <= hi[d]) break;
            ix[d] = lo[d];
            d--;
        }
        if (d < 0) break;
    }
}

static int solve_dense(const ivp_problem *p, const plan_t *pl, unsigned char *ws, ivp_result *out) {
    double *scoef = (double *)(ws + pl->off_scoef);
    int32_t *pbase = (int32_t *)(ws + pl->off_pbase);
    double *acc = (double *)(ws + pl->off_acc);
    double *scratch = (double *)(ws + pl->off_scratch);
    const int32_t dim = pl->dim;
    const int64_t n = pl->npoints;
    int rc = scale_coefficients(p, pl, scoef, pbase, NULL, NULL);
    if (rc != IVP_OK) return rc;
    for (int32_t f = 0; f < pl->k; f++) {
        double *target = f == 0 ? acc : scratch;
        for (int64_t i = 0; i < n; i++) target[i] = -INFINITY;
        for (int32_t i = 0; i < p->funcs[f].npieces; i++)
            paint_max(target, pl, p->funcs[f].lo + (int64_t)i * dim, p->funcs[f].hi + (int64_t)i * dim,
                      scoef + (int64_t)(pbase[f] + i) * (dim + 1));
        if (f > 0)
            for (int64_t i = 0; i < n; i++) acc[i] += scratch[i];
    }
    /* Row-major order is lexicographic order, so ">=" keeps the greatest of equal maxima. */
    int64_t at = -1;
    double best = -INFINITY;
    for (int64_t i = 0; i < n; i++)
        if (acc[i] >= best && acc[i] > -INFINITY) {
            best = acc[i];
            at = i;
        }
    out->method = IVP_DENSE;
    out->leaves = n;
    out->cells = n;
    if (at >= 0) {
        out->found = 1;
        out->value = best;
        for (int32_t d = dim - 1; d >= 0; d--) {
            out->index[d] = (int32_t)(at % pl->pts[d]);
            at /= pl->pts[d];
        }
    }
    return IVP_OK;
}

/* ------------------------------------------------------------------------------------ */
/* Branch and bound over piece intersections, cell by cell                                */

typedef struct {
    const ivp_problem *p;
    const plan_t *pl;
    const double *scoef;
    const int32_t *pbase;
    const double *ub;     /* k * ncells */
    const int32_t *coff;  /* k * ncells + 1 */
    scored_t *cand;       /* per (function, cell): local piece index and its max on the cell */
    int32_t *box;         /* (k+1) levels of lo[dim], hi[dim] */
    double *cf;           /* (k+1) levels of dim+1 summed coefficients */
    int32_t *order;       /* functions branched on, by level */
    double *sub;          /* sub[L] = sum of cell bounds of order[L..] */
    int32_t *chosen;      /* upstream rule: the piece of every function in the current leaf */
    int64_t cell;
    int32_t nlev;
    incumbent_t inc;
} bnb_t;

/* Intersects the node box with piece i of function f into nbox and sums the coefficients
 * into ncf; 0 when they do not meet. */
static int child(const bnb_t *s, const int32_t *box, const double *cf, int32_t f, int32_t i, int32_t *nbox,
                 double *ncf) {
    const int32_t dim = s->pl->dim;
    const ivp_function *fn = &s->p->funcs[f];
    const int32_t *plo = fn->lo + (int64_t)i * dim, *phi = fn->hi + (int64_t)i * dim;
    for (int32_t d = 0; d < dim; d++) {
        const int32_t lo = box[d] > plo[d] ? box[d] : plo[d];
        const int32_t hi = box[dim + d] < phi[d] ? box[dim + d] : phi[d];
        if (lo > hi) return 0;
        nbox[d] = lo;
        nbox[dim + d] = hi;
    }
    const double *pc = s->scoef + (int64_t)(s->pbase[f] + i) * (dim + 1);
    for (int32_t d = 0; d <= dim; d++) ncf[d] = cf[d] + pc[d];
    return 1;
}

/* Descending bound, then ascending candidate: a deterministic best-first order (the answer
 * never depends on it, only the amount of pruning does). Shell sort: no recursion, no
 * allocation, fast on the short lists cells produce. */
static void sort_candidates(scored_t *a, int32_t n) {
    static const int32_t gaps[] = {701, 301, 132, 57, 23, 10, 4, 1};
    for (size_t g = 0; g < sizeof gaps / sizeof gaps[0]; g++) {
        const int32_t gap = gaps[g];
        for (int32_t i = gap; i < n; i++) {
            scored_t x = a[i];
            int32_t j = i;
            while (j >= gap && (a[j - gap].bound < x.bound || (a[j - gap].bound == x.bound && a[j - gap].cand > x.cand))) {
                a[j] = a[j - gap];
                j -= gap;
            }
            a[j] = x;
        }
    }
}

/* Cell width of function f's upstream grid in dimension d (IvPGrid: the gel box's high
 * index + 1, at least 2, at most the points; no grid: one cell). */
static int32_t gel_width(const bnb_t *s, int32_t f, int32_t d) {
    const int32_t pts = s->pl->pts[d];
    const int32_t *grid = s->p->funcs[f].grid;
    int64_t w = grid ? (int64_t)grid[d] + 1 : pts;
    if (w < 2) w = 2;
    if (w > pts) w = pts;
    return (int32_t)w;
}

/* The leaf of s->chosen as upstream's IvPProblem meets it: the node box grows from function
 * 0's piece by intersecting the next function's piece, the coefficients are summed in that
 * order (node + piece), and the leaf's value is the maximum of the sum on the box. The key
 * orders leaves as the depth-first search does: function 0's piece index; then per function
 * the grid cell the piece is listed in first for the node box (cells are visited from the
 * highest down, so that is the greatest cell both overlap: the intersection's high corner's
 * cell; stored negated, so smaller keys come first) and the piece index. */
static void offer_upstream(bnb_t *s) {
    const int32_t dim = s->pl->dim, k = s->pl->k;
    int32_t lo[IVP_MAX_DIM], hi[IVP_MAX_DIM], pt[IVP_MAX_DIM];
    double cf[IVP_MAX_DIM + 1];
    int32_t *key = s->inc.cand_key;
    for (int32_t f = 0; f < k; f++) {
        const int32_t i = s->chosen[f];
        const ivp_function *fn = &s->p->funcs[f];
        const int32_t *plo = fn->lo + (int64_t)i * dim, *phi = fn->hi + (int64_t)i * dim;
        const double *pc = s->scoef + (int64_t)(s->pbase[f] + i) * (dim + 1);
        int32_t *fkey = key + (int64_t)f * (dim + 1);
        if (f == 0) {
            for (int32_t d = 0; d < dim; d++) {
                lo[d] = plo[d];
                hi[d] = phi[d];
                fkey[d] = 0;
            }
            for (int32_t d = 0; d <= dim; d++) cf[d] = pc[d];
        } else {
            for (int32_t d = 0; d < dim; d++) {
                if (plo[d] > lo[d]) lo[d] = plo[d];
                if (phi[d] < hi[d]) hi[d] = phi[d];
                if (lo[d] > hi[d]) return; /* cannot happen: the search only offers meeting pieces */
                fkey[d] = -(hi[d] / gel_width(s, f, d));
            }
            for (int32_t d = 0; d <= dim; d++) cf[d] = cf[d] + pc[d];
        }
        fkey[dim] = i;
    }
    offer_keyed(&s->inc, box_max(cf, lo, hi, dim, pt), pt, dim);
}

static void dfs(bnb_t *s, int32_t level) {
    const int32_t dim = s->pl->dim;
    const int32_t stride = dim + 1;
    int32_t *box = s->box + (int64_t)level * 2 * dim;
    double *cf = s->cf + (int64_t)level * stride;
    int32_t pt[IVP_MAX_DIM];
    if (level == s->nlev) {
        if (s->inc.upstream)
            offer_upstream(s);
        else
            offer(&s->inc, box_max(cf, box, box + dim, dim, pt), pt, dim);
        return;
    }
    s->inc.nodes++;
    const int32_t f = s->order[level];
    const int64_t slot = (int64_t)f * s->pl->ncells + s->cell;
    int32_t *nbox = box + 2 * dim;
    double *ncf = cf + stride;
    /* The candidates are sorted by their maximum on the cell, so partial-sum-on-this-box plus
     * that maximum plus the remaining cell bounds bounds every later child too: the scan stops
     * at the first candidate that cannot reach the incumbent. */
    const double rest = box_max(cf, box, box + dim, dim, NULL) + s->sub[level + 1];
    const int leaves = level == s->nlev - 1;
    for (int32_t c = s->coff[slot]; c < s->coff[slot + 1]; c++) {
        if (s->inc.have && rest + s->cand[c].bound < s->inc.best - s->inc.slack) break;
        if (!child(s, box, cf, f, s->cand[c].cand, nbox, ncf)) continue;
        s->chosen[f] = s->cand[c].cand;
        if (leaves) {
            if (s->inc.upstream)
                offer_upstream(s);
            else
                offer(&s->inc, box_max(ncf, nbox, nbox + dim, dim, pt), pt, dim);
            continue;
        }
        const double bound = box_max(ncf, nbox, nbox + dim, dim, NULL) + s->sub[level + 1];
        if (worth_exploring(&s->inc, bound, nbox + dim, dim)) dfs(s, level + 1);
    }
}

static void cell_box(const plan_t *pl, int64_t cell, int32_t *lo, int32_t *hi) {
    for (int32_t d = 0; d < pl->dim; d++) {
        const int32_t c = (int32_t)((cell / pl->cstride[d]) % pl->ncell[d]);
        lo[d] = c * pl->width[d];
        hi[d] = lo[d] + pl->width[d] - 1;
        if (hi[d] >= pl->pts[d]) hi[d] = pl->pts[d] - 1;
    }
}

static void search_cell(bnb_t *s, int64_t cell) {
    const plan_t *pl = s->pl;
    const int32_t dim = pl->dim, k = pl->k;
    s->cell = cell;
    s->inc.cells_searched++;
    int32_t *box = s->box;
    double *cf = s->cf;
    cell_box(pl, cell, box, box + dim);
    for (int32_t d = 0; d <= dim; d++) cf[d] = 0.0;
    int32_t nlev = 0;
    for (int32_t f = 0; f < k; f++) {
        const int64_t slot = (int64_t)f * pl->ncells + cell;
        const int32_t n = s->coff[slot + 1] - s->coff[slot];
        if (n == 0) return; /* this function covers nothing here */
        /* Best candidates first (a node stops scanning at the first hopeless one). Sorted here,
         * lazily: most cells are pruned and never pay for it; a cell is searched once. */
        sort_candidates(s->cand + s->coff[slot], n);
        if (n > 1) {
            /* insertion by candidate count, stable: fewest alternatives branch first */
            int32_t at = nlev++;
            while (at > 0) {
                const int32_t g = s->order[at - 1];
                const int64_t gslot = (int64_t)g * pl->ncells + cell;
                if (s->coff[gslot + 1] - s->coff[gslot] <= n) break;
                s->order[at] = g;
                at--;
            }
            s->order[at] = f;
            continue;
        }
        const int32_t i = s->cand[s->coff[slot]].cand;
        s->chosen[f] = i;
        const ivp_function *fn = &s->p->funcs[f];
        for (int32_t d = 0; d < dim; d++) {
            const int32_t plo = fn->lo[(int64_t)i * dim + d], phi = fn->hi[(int64_t)i * dim + d];
            if (plo > box[d]) box[d] = plo;
            if (phi < box[dim + d]) box[dim + d] = phi;
            if (box[d] > box[dim + d]) return; /* two single pieces do not meet */
        }
        const double *pc = s->scoef + (int64_t)(s->pbase[f] + i) * (dim + 1);
        for (int32_t d = 0; d <= dim; d++) cf[d] += pc[d];
    }
    s->nlev = nlev;
    s->sub[nlev] = 0.0;
    for (int32_t L = nlev - 1; L >= 0; L--) s->sub[L] = s->sub[L + 1] + s->ub[(int64_t)s->order[L] * pl->ncells + cell];
    const double bound = box_max(cf, box, box + dim, dim, NULL) + s->sub[0];
    if (worth_exploring(&s->inc, bound, box + dim, dim)) dfs(s, 0);
}

/* The value of the seed point, if every function covers it (best piece per function). */
static void offer_seed(bnb_t *s, const int32_t *seed) {
    const plan_t *pl = s->pl;
    const int32_t dim = pl->dim;
    int64_t cell = 0;
    for (int32_t d = 0; d < dim; d++) cell += (seed[d] >> pl->shift[d]) * pl->cstride[d];
    double total = 0.0;
    for (int32_t f = 0; f < pl->k; f++) {
        const ivp_function *fn = &s->p->funcs[f];
        const int64_t slot = (int64_t)f * pl->ncells + cell;
        double fbest = -INFINITY;
        for (int32_t c = s->coff[slot]; c < s->coff[slot + 1]; c++) {
            const int32_t i = s->cand[c].cand;
            int inside = 1;
            for (int32_t d = 0; d < dim && inside; d++)
                inside = fn->lo[(int64_t)i * dim + d] <= seed[d] && seed[d] <= fn->hi[(int64_t)i * dim + d];
            if (!inside) continue;
            const double *pc = s->scoef + (int64_t)(s->pbase[f] + i) * (dim + 1);
            double v = pc[dim];
            for (int32_t d = 0; d < dim; d++) v += pc[d] * (double)seed[d];
            if (v > fbest) {
                fbest = v;
                s->chosen[f] = i;
            }
        }
        if (fbest == -INFINITY) return;
        total += fbest;
    }
    if (s->inc.upstream)
        offer_upstream(s); /* the seed's leaf (its pieces all contain the seed, so they meet) */
    else
        offer(&s->inc, total, seed, dim);
    s->inc.leaves--; /* the seed is not a search leaf */
    (void)cell;
}

static void build_cell_tables(const ivp_problem *p, const plan_t *pl, unsigned char *ws) {
    const int32_t dim = pl->dim;
    const int64_t C = pl->ncells;
    const double *scoef = (const double *)(ws + pl->off_scoef);
    const int32_t *pbase = (const int32_t *)(ws + pl->off_pbase);
    double *ub = (double *)(ws + pl->off_ub);
    int32_t *coff = (int32_t *)(ws + pl->off_coff);
    int32_t *cursor = (int32_t *)(ws + pl->off_cursor);
    scored_t *cand = (scored_t *)(ws + pl->off_cand);
    double *total = (double *)(ws + pl->off_total);
    const int64_t kc = (int64_t)pl->k * C;

    if (C == 1) {
        /* One cell: every piece is a candidate and ub already holds the global maxima. */
        total[0] = 0.0;
        for (int32_t f = 0; f < pl->k; f++) {
            coff[f] = pbase[f];
            for (int32_t i = 0; i < p->funcs[f].npieces; i++) {
                const int64_t at = (int64_t)dim * i;
                cand[pbase[f] + i].cand = i;
                cand[pbase[f] + i].bound = box_max(scoef + (int64_t)(pbase[f] + i) * (dim + 1), p->funcs[f].lo + at,
                                                   p->funcs[f].hi + at, dim, NULL);
            }
            total[0] += ub[f];
        }
        coff[pl->k] = pbase[pl->k];
        return;
    }
    memset(coff, 0, (size_t)(kc + 1) * sizeof(int32_t));
    for (int64_t i = 0; i < kc; i++) ub[i] = -INFINITY;
    /* pass 1: counts */
    for (int32_t f = 0; f < pl->k; f++) {
        const ivp_function *fn = &p->funcs[f];
        for (int32_t i = 0; i < fn->npieces; i++) {
            const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
            int32_t a[IVP_MAX_DIM], b[IVP_MAX_DIM], ix[IVP_MAX_DIM];
            for (int32_t d = 0; d < dim; d++) {
                a[d] = lo[d] >> pl->shift[d];
                b[d] = hi[d] >> pl->shift[d];
                ix[d] = a[d];
            }
            for (;;) {
                int64_t cell = 0;
                for (int32_t d = 0; d < dim; d++) cell += ix[d] * pl->cstride[d];
                coff[(int64_t)f * C + cell + 1]++;
                int32_t d = dim - 1;
                while (d >= 0) {
                    if (++ix[d] <= b[d]) break;
                    ix[d] = a[d];
                    d--;
                }
                if (d < 0) break;
            }
        }
    }
    for (int64_t i = 0; i < kc; i++) coff[i + 1] += coff[i];
    memcpy(cursor, coff, (size_t)kc * sizeof(int32_t));
    /* pass 2: candidate lists in piece order, and clipped maxima */
    for (int32_t f = 0; f < pl->k; f++) {
        const ivp_function *fn = &p->funcs[f];
        for (int32_t i = 0; i < fn->npieces; i++) {
            const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
            const double *cf = scoef + (int64_t)(pbase[f] + i) * (dim + 1);
            int32_t a[IVP_MAX_DIM], b[IVP_MAX_DIM], ix[IVP_MAX_DIM];
            for (int32_t d = 0; d < dim; d++) {
                a[d] = lo[d] >> pl->shift[d];
                b[d] = hi[d] >> pl->shift[d];
                ix[d] = a[d];
            }
            for (;;) {
                int64_t cell = 0;
                double v = cf[dim];
                for (int32_t d = 0; d < dim; d++) {
                    cell += ix[d] * pl->cstride[d];
                    int32_t x;
                    if (cf[d] < 0.0) {
                        x = ix[d] * pl->width[d];
                        if (x < lo[d]) x = lo[d];
                    } else {
                        x = ix[d] * pl->width[d] + pl->width[d] - 1;
                        if (x > hi[d]) x = hi[d];
                    }
                    v += cf[d] * (double)x;
                }
                const int64_t slot = (int64_t)f * C + cell;
                cand[cursor[slot]].cand = i;
                cand[cursor[slot]++].bound = v;
                if (v > ub[slot]) ub[slot] = v;
                int32_t d = dim - 1;
                while (d >= 0) {
                    if (++ix[d] <= b[d]) break;
                    ix[d] = a[d];
                    d--;
                }
                if (d < 0) break;
            }
        }
    }
    for (int64_t c = 0; c < C; c++) total[c] = 0.0;
    for (int32_t f = 0; f < pl->k; f++) {
        const double *row = ub + (int64_t)f * C;
        for (int64_t c = 0; c < C; c++) total[c] += row[c];
    }
}

/* One function: the optimum is the best piece maximum; no tables, no workspace. The weighted
 * coefficients are formed exactly as scale_coefficients() forms them. */
static int solve_single(const ivp_function *fn, const plan_t *pl, ivp_result *out) {
    const int32_t dim = pl->dim;
    const int32_t wtc = fn->degree * dim + 1;
    incumbent_t inc;
    memset(&inc, 0, sizeof inc);
    for (int32_t i = 0; i < fn->npieces; i++) {
        const int32_t *lo = fn->lo + (int64_t)i * dim, *hi = fn->hi + (int64_t)i * dim;
        const double *in = fn->coef + (int64_t)i * wtc;
        int32_t pt[IVP_MAX_DIM];
        double v = fn->weight * in[wtc - 1], size = fabs(v);
        for (int32_t d = 0; d < dim; d++) {
            const double slope = fn->degree == 1 ? fn->weight * in[d] : 0.0;
            pt[d] = slope < 0.0 ? lo[d] : hi[d];
            v += slope * (double)pt[d];
            size += fabs(slope);
        }
        if (!isfinite(size)) return IVP_ERR_NUMBER;
        if (!pl->upstream)
            offer(&inc, v, pt, dim);
        else {
            /* upstream: the first piece of the greatest maximum (later equal ones lose) */
            inc.leaves++;
            if (!inc.have || v > inc.best) {
                inc.have = 1;
                inc.best = v;
                memcpy(inc.inc, pt, (size_t)dim * sizeof(int32_t));
            }
        }
    }
    out->method = IVP_BNB;
    out->leaves = inc.leaves;
    out->cells = 1;
    out->cells_searched = 1;
    if (inc.have) {
        out->found = 1;
        out->value = inc.best;
        memcpy(out->index, inc.inc, (size_t)dim * sizeof(int32_t));
    }
    return IVP_OK;
}

static int solve_bnb(const ivp_problem *p, const plan_t *pl, unsigned char *ws, const int32_t *seed,
                     ivp_result *out) {
    const int32_t dim = pl->dim;
    if (pl->k == 1) return solve_single(&p->funcs[0], pl, out);
    double *scoef = (double *)(ws + pl->off_scoef);
    int32_t *pbase = (int32_t *)(ws + pl->off_pbase);
    double scale;
    int rc = scale_coefficients(p, pl, scoef, pbase, pl->ncells == 1 ? (double *)(ws + pl->off_ub) : NULL, &scale);
    if (rc != IVP_OK) return rc;
    build_cell_tables(p, pl, ws);

    bnb_t s;
    memset(&s, 0, sizeof s);
    s.p = p;
    s.pl = pl;
    s.scoef = scoef;
    s.pbase = pbase;
    s.ub = (const double *)(ws + pl->off_ub);
    s.coff = (const int32_t *)(ws + pl->off_coff);
    s.cand = (scored_t *)(ws + pl->off_cand);
    s.box = (int32_t *)(ws + pl->off_box);
    s.cf = (double *)(ws + pl->off_cf);
    s.order = (int32_t *)(ws + pl->off_order);
    s.sub = (double *)(ws + pl->off_sub);
    s.chosen = (int32_t *)(ws + pl->off_chosen);
    s.inc.slack = SLACK_RELATIVE * scale;
    s.inc.upstream = pl->upstream;
    s.inc.keylen = pl->k * (dim + 1);
    s.inc.key = (int32_t *)(ws + pl->off_key);
    s.inc.cand_key = s.inc.key + s.inc.keylen;
    const double *total = (const double *)(ws + pl->off_total);
    const int64_t C = pl->ncells;

    if (seed) offer_seed(&s, seed);
    /* Open with the best-bound cell so the incumbent is strong before the sweep (the last of
     * equal ones), then sweep downwards: cell order follows lexicographic order, so under ties
     * the lexicographically greater cells come first and the rest are pruned. */
    int64_t top = -1;
    for (int64_t c = 0; c < C; c++)
        if (total[c] > -INFINITY && (top < 0 || total[c] >= total[top])) top = c;
    if (top >= 0) {
        int32_t lo[IVP_MAX_DIM], hi[IVP_MAX_DIM];
        search_cell(&s, top);
        for (int64_t c = C - 1; c >= 0; c--) {
            if (c == top || total[c] == -INFINITY) continue;
            cell_box(pl, c, lo, hi);
            if (worth_exploring(&s.inc, total[c], hi, dim)) search_cell(&s, c);
        }
    }
    out->method = IVP_BNB;
    out->nodes = s.inc.nodes;
    out->leaves = s.inc.leaves;
    out->cells = C;
    out->cells_searched = s.inc.cells_searched;
    if (s.inc.have) {
        out->found = 1;
        out->value = s.inc.best;
        memcpy(out->index, s.inc.inc, (size_t)dim * sizeof(int32_t));
    }
    return IVP_OK;
}

int ivp_solve(const ivp_problem *problem, const int32_t *seed, const ivp_options *options, void *workspace,
              size_t workspace_size, ivp_result *result) {
    if (result == NULL) return IVP_ERR_ARGUMENT;
    memset(result, 0, sizeof *result);
    plan_t pl;
    int rc = plan_layout(problem, options, &pl);
    if (rc != IVP_OK) return rc;
    if (workspace == NULL || workspace_size < pl.bytes) return IVP_ERR_WORKSPACE;
    if (seed)
        for (int32_t d = 0; d < pl.dim; d++)
            if (seed[d] < 0 || seed[d] >= pl.pts[d]) return IVP_ERR_SEED;
    unsigned char *ws = (unsigned char *)workspace;
    ws += (ALIGNMENT - ((uintptr_t)ws % ALIGNMENT)) % ALIGNMENT;
    result->method = pl.method;
    if (pl.k == 0 || pl.total_pieces == 0) return IVP_OK; /* nothing covers any point */
    rc = pl.method == IVP_DENSE ? solve_dense(problem, &pl, ws, result) : solve_bnb(problem, &pl, ws, seed, result);
    if (rc != IVP_OK) {
        memset(result, 0, sizeof *result);
        result->method = pl.method;
    }
    return rc;
}
