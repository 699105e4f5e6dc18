/*
 * ivp_solver.h — an exact solver for IvP problems (interval programming, MOOS-IvP style).
 *
 * A problem is a set of k piecewise-linear objective functions over a common integer grid
 * (the domain). Each function is a list of pieces; a piece is a box of inclusive index
 * intervals, one per dimension, with a linear function of the indices plus a constant.
 * The solver returns a grid point maximising the weighted sum of the functions, where a
 * function's value at a point is the best value of the pieces that contain the point
 * (normally exactly one piece does) and a point not covered by every function is infeasible.
 *
 * Tie rule (ivp_options.tie):
 *  - IVP_TIE_LEX (the default): among the maximisers, the one that is greatest in
 *    lexicographic index order (dimension 0 most significant). Values are compared as
 *    computed in double precision; bounds are pruned with a relative slack of 1e-12 of the
 *    problem's value scale, so two optima closer than that are treated as tied.
 *  - IVP_TIE_UPSTREAM: the answer of the MOOS-IvP helm's IvPProblem::solve. A leaf is a
 *    choice of one piece per function whose boxes meet; its value is computed as upstream
 *    computes it (the weighted coefficients summed in function order, then the maximum of
 *    that linear function on the intersection box: intercept first, then d = 0..) and its
 *    point is that maximum's corner (zero summed slope -> high end). The greatest value wins,
 *    compared exactly; equal values go to the leaf upstream's depth-first search meets first:
 *    function 0's pieces in order, then, for each next function, the pieces its grid lists
 *    for the node box (grid cells from the highest down, dimension dim-1 fastest; pieces in
 *    order inside a cell; a piece in the first such cell it overlaps). The grid is the
 *    function's gel box (ivp_function.grid); NULL is one cell, every piece in order.
 * Inside a piece intersection both rules take upstream's corner (zero summed slope -> high end).
 *
 * Memory: the library has no global state and never allocates. The caller owns the problem
 * arrays (read-only to the solver) and a workspace buffer of ivp_workspace_size() bytes,
 * reusable across solves of problems of the same shape or smaller.
 */
#ifndef IVP_SOLVER_H
#define IVP_SOLVER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define IVP_MAX_DIM 16

/* Error codes (ivp_solve / ivp_validate return them; IVP_OK is 0). */
enum {
    IVP_OK = 0,
    IVP_ERR_DIM = 1,          /* dim outside 1..IVP_MAX_DIM */
    IVP_ERR_POINTS = 2,       /* a domain variable with points < 1 */
    IVP_ERR_PIECE_BOUNDS = 3, /* a piece interval with lo > hi or outside 0..points-1 */
    IVP_ERR_DEGREE = 4,       /* a function degree other than 0 or 1 */
    IVP_ERR_NUMBER = 5,       /* a weight or coefficient that is NaN or infinite */
    IVP_ERR_WORKSPACE = 6,    /* workspace smaller than ivp_workspace_size() */
    IVP_ERR_ARGUMENT = 7,     /* a NULL pointer or negative count */
    IVP_ERR_SEED = 8,         /* a seed index outside the domain */
    IVP_ERR_TOO_LARGE = 9,    /* sizes overflow the solver's index types */
    IVP_ERR_OPTIONS = 10      /* an unknown tie rule, or dense evaluation with IVP_TIE_UPSTREAM */
};

/* Method selection. AUTO picks dense evaluation when the grid is small compared with the
 * pieces, otherwise branch and bound; both return the same optimum under the tie rule.
 * Dense evaluation works on points, not on leaves, so IVP_TIE_UPSTREAM always branches and
 * bounds (AUTO picks it; DENSE with IVP_TIE_UPSTREAM is IVP_ERR_OPTIONS). */
typedef enum { IVP_AUTO = 0, IVP_BNB = 1, IVP_DENSE = 2 } ivp_method;

typedef enum { IVP_TIE_LEX = 0, IVP_TIE_UPSTREAM = 1 } ivp_tie;

/* One domain variable: value(j) = low + j * (high - low) / (points - 1). Only `points` is
 * used by the solver; name/low/high are carried for callers (see ivp_var_value). */
typedef struct {
    const char *name;
    double low;
    double high;
    int32_t points;
} ivp_var;

/* One IvP function over the problem's full domain.
 * lo/hi: npieces * dim inclusive index bounds, piece-major.
 * coef:  npieces * (degree * dim + 1) doubles, piece-major: for degree 1 the dim slopes (per
 *        index step) then the intercept; for degree 0 the constant.
 * weight multiplies every coefficient (the priority weight). Under IVP_TIE_LEX the piece
 * order only affects work, never the answer; under IVP_TIE_UPSTREAM it decides ties.
 * grid: NULL, or dim entries: the high index of the function's gel box per dimension (the
 *       `G` fields of a BHV_IPF string; a cell is grid[d] + 1 points wide, at least 2, at
 *       most the points). Read only by IVP_TIE_UPSTREAM. */
typedef struct {
    int32_t npieces;
    int32_t degree;
    double weight;
    const int32_t *lo;
    const int32_t *hi;
    const double *coef;
    const int32_t *grid;
} ivp_function;

typedef struct {
    int32_t dim;
    const ivp_var *vars; /* dim entries */
    int32_t nfuncs;
    const ivp_function *funcs;
} ivp_problem;

/* Tuning knobs; zero-initialise for defaults. */
typedef struct {
    ivp_method method;
    /* Branch and bound partitions the grid into cells of this many points per dimension;
     * 0 = choose from the piece sizes. Any positive width gives the same optimum. */
    int32_t cell_width[IVP_MAX_DIM];
    ivp_tie tie;
} ivp_options;

typedef struct {
    int32_t found;               /* 0: no point is covered by every function */
    int32_t index[IVP_MAX_DIM];  /* the optimum's grid indices (dim entries) */
    double value;                /* the weighted sum at the optimum */
    int32_t method;              /* IVP_BNB or IVP_DENSE: what ran */
    int64_t nodes;               /* branch-and-bound nodes expanded (0 for dense) */
    int64_t leaves;              /* leaves evaluated (points for dense) */
    int64_t cells;               /* cells in the partition (points for dense) */
    int64_t cells_searched;      /* cells whose bound did not prune them */
} ivp_result;

/* Checks the problem's shape and numbers. */
int ivp_validate(const ivp_problem *problem);

/* Bytes of workspace ivp_solve needs for this problem and these options (0 when the problem
 * is invalid). Options may be NULL. */
size_t ivp_workspace_size(const ivp_problem *problem, const ivp_options *options);

/* Solves the problem. seed (may be NULL) is a grid point believed to be good, typically the
 * previous decision: it only speeds up pruning, the answer does not depend on it. */
int ivp_solve(const ivp_problem *problem, const int32_t *seed, const ivp_options *options,
              void *workspace, size_t workspace_size, ivp_result *result);

/* The least and the greatest value of an (unweighted) function over its pieces: each piece's
 * minimum and maximum over its box, intercept first then d = 0.. (upstream's minVal/maxVal,
 * which the helm's normalization uses). IVP_ERR_ARGUMENT for a function without pieces. */
int ivp_function_range(const ivp_function *function, int32_t dim, double *min_value, double *max_value);

/* low + j * delta, delta = (high - low) / (points - 1), or low when points == 1. */
double ivp_var_value(const ivp_var *var, int32_t index);

const char *ivp_strerror(int code);

#ifdef __cplusplus
}
#endif

#endif /* IVP_SOLVER_H */
