/*
 * api_test_precision.h: the tests of one precision's API, included twice
 * by api_test.c: once with the f32 names (intent_*), once with the f64
 * names (intent64_*). Before each inclusion api_test.c defines
 *
 *   REAL     float or double
 *   N(x)     intent_##x or intent64_##x (types and functions)
 *   F(x)     x##_f32 or x##_f64 (this file's own function names)
 *   PREC     "f32" or "f64"
 *   CTRL     the W member that holds this precision's live controller
 *   OUTS     the W.outs member with this precision's output structs
 *
 * and the helpers of api_test.c (check, EXPECT_OK, REJECT, W, MIS ...).
 */

/* ------------------------------------------------------------ fixtures */

/* An R2 pose. */
static struct N(pose) F(r2)(REAL x, REAL y)
{
    struct N(pose) p;
    memset(&p, 0, sizeof p);
    p.space = INTENT_SPACE_R2;
    p.position[0] = x;
    p.position[1] = y;
    return p;
}

/* An SE(3) pose with the identity rotation. */
static struct N(pose) F(se3)(REAL x, REAL y, REAL z)
{
    struct N(pose) p;
    int i;
    memset(&p, 0, sizeof p);
    p.space = INTENT_SPACE_SE3;
    p.position[0] = x;
    p.position[1] = y;
    p.position[2] = z;
    for (i = 0; i < 3; i++) {
        p.rotation[i][i] = (REAL)1;
    }
    return p;
}

/* The R2 task of core-nostd's Controller doc test: goals (0.5, 0.3) and
 * (0.5, -0.3), modes {x} and {y}, start at the origin in mode 0. */
static struct N(pose) F(goals2)[2];
#ifndef API_TEST_SHARED_FIXTURES
static const uint8_t modes_r2[2] = {1u << 0, 1u << 1};
#endif
static struct N(pose) F(origin);

/* The MICO task: three SE(3) goals, the six single-dimension modes, the
 * host-sim study's home configuration (deg 275, 167, 57, 241, 83, 75). */
static struct N(pose) F(goals_se3)[3];
#ifndef API_TEST_SHARED_FIXTURES
#define API_TEST_SHARED_FIXTURES
static const uint8_t modes6[6] = {1, 2, 4, 8, 16, 32};
#endif
static REAL F(home)[6];

static void F(fixtures)(void)
{
    static const double home_deg[6] = {275.0, 167.0, 57.0, 241.0, 83.0, 75.0};
    int i;
    F(goals2)[0] = F(r2)((REAL)0.5, (REAL)0.3);
    F(goals2)[1] = F(r2)((REAL)0.5, (REAL)-0.3);
    F(origin) = F(r2)((REAL)0, (REAL)0);
    F(goals_se3)[0] = F(se3)((REAL)0.3, (REAL)-0.4, (REAL)0.2);
    F(goals_se3)[1] = F(se3)((REAL)0.1, (REAL)-0.5, (REAL)0.3);
    F(goals_se3)[2] = F(se3)((REAL)-0.2, (REAL)-0.4, (REAL)0.4);
    for (i = 0; i < 6; i++) {
        F(home)[i] = (REAL)(home_deg[i] * 3.14159265358979323846 / 180.0);
    }
}

/* The paper configuration with the recursive-Bayes inference. */
static struct N(config) F(bayes_config)(void)
{
    struct N(config) c = N(config_default)();
    c.inference.kind = INTENT_INFERENCE_KIND_BAYES;
    return c;
}

/* A start message of the R2 task (zeros where nothing counts). */
static struct N(start) F(r2_start)(const struct N(config) *config)
{
    struct N(start) s;
    memset(&s, 0, sizeof s);
    s.id = 7;
    s.robot = INTENT_ROBOT_R2;
    s.config = *config;
    s.n_goals = 2;
    s.goals[0] = F(goals2)[0];
    s.goals[1] = F(goals2)[1];
    s.n_dims = 2;
    s.n_modes = 2;
    s.modes[0] = modes_r2[0];
    s.modes[1] = modes_r2[1];
    s.initial_mode = 0;
    s.start.kind = INTENT_STATE_KIND_POSE;
    s.start.pose = F(origin);
    s.ticks = 0;
    return s;
}

static struct N(state) F(pose_state)(struct N(pose) p)
{
    struct N(state) s;
    memset(&s, 0, sizeof s);
    s.kind = INTENT_STATE_KIND_POSE;
    s.pose = p;
    return s;
}

static struct N(state) F(joint_state)(const REAL *q)
{
    struct N(state) s;
    int i;
    memset(&s, 0, sizeof s);
    s.kind = INTENT_STATE_KIND_JOINTS;
    s.pose = F(r2)((REAL)0, (REAL)0);
    for (i = 0; i < 6; i++) {
        s.joints[i] = q[i];
    }
    return s;
}

static struct intent_controller *F(ctrl)(void)
{
    return (struct intent_controller *)W.CTRL.b;
}

/* Builds the R2 task's controller (Bayes, KL) in this precision's live
 * controller memory. */
static void F(build_r2)(void)
{
    struct N(config) c = F(bayes_config)();
    EXPECT_OK(N(init_point)(F(ctrl)(), N(controller_size)(), &c, F(goals2), 2, modes_r2, 2, 0,
                            &F(origin)));
}

static void F(zero_user)(REAL *u)
{
    int i;
    for (i = 0; i < INTENT_MAX_DIMS; i++) {
        u[i] = (REAL)0;
    }
}

/* Bitwise equality of two REALs (the outputs of a deterministic core). */
static int F(same)(REAL a, REAL b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static int F(same_output)(const struct N(output) *a, const struct N(output) *b)
{
    int i;
    for (i = 0; i < INTENT_MAX_DIMS; i++) {
        if (!F(same)(a->command[i], b->command[i])) {
            return 0;
        }
    }
    if (a->mode != b->mode || a->mode_changed != b->mode_changed || a->goal != b->goal ||
        a->n_goals != b->n_goals || !F(same)(a->alpha, b->alpha)) {
        return 0;
    }
    for (i = 0; i < INTENT_MAX_GOALS; i++) {
        if (!F(same)(a->distribution[i], b->distribution[i])) {
            return 0;
        }
    }
    return 1;
}

static int F(same_pose)(const struct N(pose) *a, const struct N(pose) *b)
{
    int i, j;
    if (a->space != b->space || !F(same)(a->heading, b->heading)) {
        return 0;
    }
    for (i = 0; i < 3; i++) {
        if (!F(same)(a->position[i], b->position[i])) {
            return 0;
        }
        for (j = 0; j < 3; j++) {
            if (!F(same)(a->rotation[i][j], b->rotation[i][j])) {
                return 0;
            }
        }
    }
    return 1;
}

static int F(same_state)(const struct N(state) *a, const struct N(state) *b)
{
    int i;
    if (a->kind != b->kind || !F(same_pose)(&a->pose, &b->pose)) {
        return 0;
    }
    for (i = 0; i < 6; i++) {
        if (!F(same)(a->joints[i], b->joints[i])) {
            return 0;
        }
    }
    return 1;
}

/* Every field of two configurations (the canonical form the decoder
 * gives: unused parameters hold their defaults). */
static const char *F(config_difference)(const struct N(config) *a, const struct N(config) *b)
{
#define SAMEF(f)                \
    if (!F(same)(a->f, b->f)) { \
        return #f;              \
    }
#define SAMEI(f)         \
    if (a->f != b->f) {  \
        return #f;       \
    }
    SAMEF(dt)
    SAMEI(inference.kind)
    SAMEF(inference.proximity_radius)
    SAMEI(inference.likelihood)
    SAMEF(inference.likelihood_parameter)
    SAMEF(inference.mix_uniform)
    SAMEF(inference.tau_moving)
    SAMEF(inference.tau_idle)
    SAMEF(inference.lambda)
    SAMEI(inference.dnf_proximity)
    SAMEF(inference.dnf_proximity_radius)
    SAMEI(scheme)
    SAMEF(selection.v_lim)
    SAMEI(selection.horizon_steps)
    SAMEI(selection.heuristic_long_steps)
    SAMEF(selection.heuristic_weight)
    SAMEF(selection.tie_tolerance)
    SAMEI(selection.greedy_normalised)
    SAMEI(selection.projection)
    SAMEF(selection.kappa)
    SAMEI(selection.samples_per_goal)
    SAMEI(selection.sampled_horizon_steps)
    SAMEI(selection.adaptive_metric)
    SAMEF(selection.adaptive_confidence)
    SAMEI(selection.stall_aware)
    SAMEF(selection.settle_steps)
    SAMEF(selection.release_steps)
    SAMEF(selection.minor_share)
    SAMEI(select_every)
    SAMEI(selection_budget)
    SAMEI(repellers)
    SAMEF(repeller_mu)
    SAMEF(autonomy_speed_cap)
    SAMEF(rho1_ng)
    SAMEF(rho2_ng)
    SAMEF(rho3)
    SAMEF(user_limit)
    SAMEF(rotation_length)
    SAMEI(sampling_seed)
#undef SAMEF
#undef SAMEI
    return NULL;
}

static const char *F(start_difference)(const struct N(start) *a, const struct N(start) *b)
{
    int i;
    const char *c;
    if (a->id != b->id) {
        return "id";
    }
    if (a->robot != b->robot) {
        return "robot";
    }
    if ((c = F(config_difference)(&a->config, &b->config)) != NULL) {
        return c;
    }
    if (a->n_goals != b->n_goals) {
        return "n_goals";
    }
    for (i = 0; i < INTENT_MAX_GOALS; i++) {
        if (!F(same_pose)(&a->goals[i], &b->goals[i])) {
            return "goals";
        }
    }
    if (a->n_dims != b->n_dims) {
        return "n_dims";
    }
    if (a->n_modes != b->n_modes) {
        return "n_modes";
    }
    for (i = 0; i < INTENT_MAX_MODES; i++) {
        if (a->modes[i] != b->modes[i]) {
            return "modes";
        }
    }
    if (a->initial_mode != b->initial_mode) {
        return "initial_mode";
    }
    if (!F(same_state)(&a->start, &b->start)) {
        return "start";
    }
    if (a->ticks != b->ticks) {
        return "ticks";
    }
    return NULL;
}

/* ------------------------------------------- configuration validation */

/*
 * Configuration case i: the default (Bayes) configuration with one field
 * made invalid, and the status the core gives for it. NULL past the last.
 */
static const char *F(config_case)(int i, struct N(config) *c, enum intent_status *want)
{
    const REAL nan = (REAL)NAN, inf = (REAL)INFINITY;
    *c = F(bayes_config)();
#define CASE(k, stmt, status)  \
    case k:                    \
        stmt;                  \
        *want = status;        \
        return #stmt;
    switch (i) {
        CASE(0, c->dt = (REAL)0, INTENT_STATUS_CONFIG_BAD_TIME_STEP)
        CASE(1, c->dt = (REAL)-0.1, INTENT_STATUS_CONFIG_BAD_TIME_STEP)
        CASE(2, c->dt = nan, INTENT_STATUS_CONFIG_BAD_TIME_STEP)
        CASE(3, c->dt = inf, INTENT_STATUS_CONFIG_BAD_TIME_STEP)
        CASE(4, c->user_limit = (REAL)0, INTENT_STATUS_CONFIG_BAD_USER_LIMIT)
        CASE(5, c->user_limit = nan, INTENT_STATUS_CONFIG_BAD_USER_LIMIT)
        CASE(6, c->rotation_length = (REAL)0, INTENT_STATUS_CONFIG_BAD_ROTATION_LENGTH)
        CASE(7, c->rotation_length = inf, INTENT_STATUS_CONFIG_BAD_ROTATION_LENGTH)
        /* inference */
        CASE(8, c->inference.likelihood_parameter = nan,
             INTENT_STATUS_CONFIG_INFERENCE_NON_FINITE)
        CASE(9, c->inference.mix_uniform = inf, INTENT_STATUS_CONFIG_INFERENCE_NON_FINITE)
        CASE(10, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.tau_moving = nan),
             INTENT_STATUS_CONFIG_INFERENCE_NON_FINITE)
        CASE(11, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.lambda = inf),
             INTENT_STATUS_CONFIG_INFERENCE_NON_FINITE)
        CASE(12, c->inference.likelihood_parameter = (REAL)0,
             INTENT_STATUS_CONFIG_INFERENCE_NOT_POSITIVE)
        CASE(13, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.tau_idle = (REAL)0),
             INTENT_STATUS_CONFIG_INFERENCE_NOT_POSITIVE)
        CASE(14, (c->inference.kind = INTENT_INFERENCE_KIND_PROXIMITY,
                  c->inference.proximity_radius = (REAL)-1),
             INTENT_STATUS_CONFIG_INFERENCE_NOT_POSITIVE)
        CASE(15, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.dnf_proximity = 1,
                  c->inference.dnf_proximity_radius = (REAL)0),
             INTENT_STATUS_CONFIG_INFERENCE_NOT_POSITIVE)
        CASE(16, c->inference.mix_uniform = (REAL)1, INTENT_STATUS_CONFIG_INFERENCE_OUT_OF_RANGE)
        CASE(17, c->inference.mix_uniform = (REAL)-0.01,
             INTENT_STATUS_CONFIG_INFERENCE_OUT_OF_RANGE)
        CASE(18, (c->inference.likelihood = INTENT_LIKELIHOOD_BOLTZMANN,
                  c->inference.likelihood_parameter = (REAL)701),
             INTENT_STATUS_CONFIG_INFERENCE_OUT_OF_RANGE)
        CASE(19, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.lambda = (REAL)-1),
             INTENT_STATUS_CONFIG_INFERENCE_OUT_OF_RANGE)
        /* selection */
        CASE(20, c->selection.v_lim = nan, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(21, c->selection.heuristic_weight = inf, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(22, c->selection.tie_tolerance = nan, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(23, c->selection.adaptive_confidence = -inf,
             INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(24, c->selection.v_lim = (REAL)0, INTENT_STATUS_CONFIG_SELECTION_BAD_SPEED)
        CASE(25, c->selection.v_lim = (REAL)-0.2, INTENT_STATUS_CONFIG_SELECTION_BAD_SPEED)
        CASE(26, c->selection.horizon_steps = 0, INTENT_STATUS_CONFIG_SELECTION_BAD_HORIZON)
        CASE(27, c->selection.heuristic_long_steps = 9,
             INTENT_STATUS_CONFIG_SELECTION_BAD_HORIZON)
        CASE(28, c->selection.heuristic_long_steps = 1001,
             INTENT_STATUS_CONFIG_SELECTION_BAD_HORIZON)
        CASE(29, c->selection.heuristic_weight = (REAL)1.5,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
        CASE(30, c->selection.tie_tolerance = (REAL)-0.1,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
        CASE(31, c->selection.adaptive_confidence = (REAL)-1,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
        CASE(32, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.kappa = (REAL)0),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        CASE(33, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.kappa = nan),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        CASE(34, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.samples_per_goal = 0),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        CASE(35, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.samples_per_goal = 17),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        CASE(36, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.sampled_horizon_steps = 0),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        CASE(37, (c->selection.projection = INTENT_PROJECTION_SAMPLED_USER,
                  c->selection.sampled_horizon_steps = 1001),
             INTENT_STATUS_CONFIG_SELECTION_BAD_SAMPLING)
        /* shared control */
        CASE(38, c->autonomy_speed_cap = nan, INTENT_STATUS_CONFIG_BLEND_NON_FINITE)
        CASE(39, (c->repellers = 1, c->repeller_mu = inf), INTENT_STATUS_CONFIG_BLEND_NON_FINITE)
        CASE(40, c->rho1_ng = nan, INTENT_STATUS_CONFIG_BLEND_NON_FINITE)
        CASE(41, c->rho3 = inf, INTENT_STATUS_CONFIG_BLEND_NON_FINITE)
        CASE(42, c->rho1_ng = (REAL)1.5, INTENT_STATUS_CONFIG_BLEND_BAD_RAMP)
        CASE(43, c->rho1_ng = (REAL)-0.1, INTENT_STATUS_CONFIG_BLEND_BAD_RAMP)
        CASE(44, c->rho3 = (REAL)1.1, INTENT_STATUS_CONFIG_BLEND_BAD_RAMP)
        CASE(45, c->rho2_ng = c->rho1_ng, INTENT_STATUS_CONFIG_BLEND_BAD_RAMP)
        CASE(46, c->autonomy_speed_cap = (REAL)0, INTENT_STATUS_CONFIG_BLEND_NOT_POSITIVE)
        CASE(47, (c->repellers = 1, c->repeller_mu = (REAL)-5),
             INTENT_STATUS_CONFIG_BLEND_NOT_POSITIVE)
        /* enumerations and flags */
        CASE(48, c->scheme = 99, INTENT_STATUS_BAD_ENUM)
        CASE(49, c->inference.kind = 9, INTENT_STATUS_BAD_ENUM)
        CASE(50, c->inference.likelihood = 2, INTENT_STATUS_BAD_ENUM)
        CASE(51, (c->inference.kind = INTENT_INFERENCE_KIND_DNF, c->inference.dnf_proximity = 2),
             INTENT_STATUS_BAD_ENUM)
        CASE(52, c->selection.greedy_normalised = 2, INTENT_STATUS_BAD_ENUM)
        CASE(53, c->selection.projection = 2, INTENT_STATUS_BAD_ENUM)
        CASE(54, c->selection.adaptive_metric = 3, INTENT_STATUS_BAD_ENUM)
        CASE(55, c->repellers = 2, INTENT_STATUS_BAD_ENUM)
        /* the settled-dimension filter's thresholds (SPEC §12) */
        CASE(56, c->selection.settle_steps = nan, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(57, c->selection.release_steps = inf, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(58, c->selection.settle_steps = (REAL)-1,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
        CASE(59, c->selection.release_steps = (REAL)-0.5,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
        CASE(60, c->selection.minor_share = nan, INTENT_STATUS_CONFIG_SELECTION_NON_FINITE)
        CASE(61, c->selection.minor_share = (REAL)1.5,
             INTENT_STATUS_CONFIG_SELECTION_OUT_OF_RANGE)
    }
#undef CASE
    return NULL;
}

/* Every configuration case through all three init functions, on memory
 * that holds a live controller: each is refused and changes nothing. */
static void F(test_config_validation)(void)
{
    int i;
    struct N(config) c;
    enum intent_status want;
    const char *what;
    for (i = 0; (what = F(config_case)(i, &c, &want)) != NULL; i++) {
        struct N(start) s = F(r2_start)(&c);
        set_context("%s init_point config: %s", PREC, what);
        REJECT(want, N(init_point)(F(ctrl)(), N(controller_size)(), &c, F(goals2), 2, modes_r2, 2,
                                   0, &F(origin)));
        set_context("%s init_mico config: %s", PREC, what);
        REJECT(want, N(init_mico)(F(ctrl)(), N(controller_size)(), &c, F(goals_se3), 3, modes6, 6,
                                  0, F(home)));
        set_context("%s init_start config: %s", PREC, what);
        REJECT(want, N(init_start)(F(ctrl)(), N(controller_size)(), &s));
    }
    set_context(NULL);
    check(i == 62, "%s: all 62 configuration cases ran (ran %d)", PREC, i);
}

/* --------------------------------------------------------------- build */

static void F(test_build_errors)(void)
{
    struct N(config) c = F(bayes_config)();
    struct intent_controller *m = F(ctrl)();
    size_t size = N(controller_size)();
    struct N(pose) goals[INTENT_MAX_GOALS + 1];
    struct N(pose) bad, start;
    struct N(start) s;
    uint8_t modes[INTENT_MAX_MODES + 1];
    REAL q[6];
    int i;

    for (i = 0; i <= INTENT_MAX_GOALS; i++) {
        goals[i] = F(r2)((REAL)0.1 * (REAL)i, (REAL)0.5);
    }
    for (i = 0; i <= INTENT_MAX_MODES; i++) {
        modes[i] = (uint8_t)(1u << (i % 2));
    }

    set_context("%s build", PREC);
    /* Goals and modes at capacity build: 8 goals, 16 modes. */
    EXPECT_OK(N(init_point)(m, size, &c, goals, INTENT_MAX_GOALS, modes, INTENT_MAX_MODES, 0,
                            &F(origin)));
    F(build_r2)();

    /* Too many goals (9) and modes (17), in the call and in a start. */
    REJECT(INTENT_STATUS_CONFIG_POSE_TOO_MANY_GOALS,
           N(init_point)(m, size, &c, goals, INTENT_MAX_GOALS + 1, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_MODE_TOO_MANY_MODES,
           N(init_point)(m, size, &c, F(goals2), 2, modes, INTENT_MAX_MODES + 1, 0, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_POSE_TOO_MANY_GOALS,
           N(init_mico)(m, size, &c, goals, INTENT_MAX_GOALS + 1, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_CONFIG_MODE_TOO_MANY_MODES,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes, INTENT_MAX_MODES + 1, 0, F(home)));
    s = F(r2_start)(&c);
    s.n_goals = INTENT_MAX_GOALS + 1;
    REJECT(INTENT_STATUS_CONFIG_POSE_TOO_MANY_GOALS, N(init_start)(m, size, &s));
    s = F(r2_start)(&c);
    s.n_modes = INTENT_MAX_MODES + 1;
    REJECT(INTENT_STATUS_CONFIG_MODE_TOO_MANY_MODES, N(init_start)(m, size, &s));

    /* Counts far past the capacities are refused before the arrays are
     * read (these arrays hold 2 values). */
    REJECT(INTENT_STATUS_CONFIG_POSE_TOO_MANY_GOALS,
           N(init_point)(m, size, &c, F(goals2), SIZE_MAX, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_MODE_TOO_MANY_MODES,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, SIZE_MAX, 0, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_POSE_TOO_MANY_GOALS,
           N(init_mico)(m, size, &c, F(goals2), (size_t)1 << 60, modes6, 6, 0, F(home)));

    /* No goals, no modes. */
    REJECT(INTENT_STATUS_CONFIG_POSE_NO_GOALS,
           N(init_point)(m, size, &c, NULL, 0, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_MODE_NO_MODES,
           N(init_point)(m, size, &c, F(goals2), 2, NULL, 0, 0, &F(origin)));

    /* Modes: not covering y; an empty mode; a mode naming dimension 2 of
     * R2; a mode naming dimension 6, which no space has. */
    {
        const uint8_t only_x[1] = {1};
        const uint8_t empty[3] = {1, 2, 0};
        const uint8_t z_in_r2[3] = {1, 2, 4};
        const uint8_t dim6[2] = {1 | 2, 64};
        REJECT(INTENT_STATUS_CONFIG_MODE_DOES_NOT_COVER,
               N(init_point)(m, size, &c, F(goals2), 2, only_x, 1, 0, &F(origin)));
        REJECT(INTENT_STATUS_CONFIG_MODE_EMPTY_MODE,
               N(init_point)(m, size, &c, F(goals2), 2, empty, 3, 0, &F(origin)));
        REJECT(INTENT_STATUS_CONFIG_MODE_DIMENSION_OUT_OF_RANGE,
               N(init_point)(m, size, &c, F(goals2), 2, z_in_r2, 3, 0, &F(origin)));
        REJECT(INTENT_STATUS_CONFIG_MODE_DIMENSION_OUT_OF_RANGE,
               N(init_point)(m, size, &c, F(goals2), 2, dim6, 2, 0, &F(origin)));
    }
    /* Initial mode out of range: 2 of modes 0..1. */
    REJECT(INTENT_STATUS_CONFIG_MODE_MODE_OUT_OF_RANGE,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 2, &F(origin)));
    REJECT(INTENT_STATUS_CONFIG_MODE_MODE_OUT_OF_RANGE,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 6, F(home)));
    /* The dimension count of a start message: 0 and 7 are not 1..=6. */
    s = F(r2_start)(&c);
    s.n_dims = 0;
    REJECT(INTENT_STATUS_CONFIG_MODE_BAD_DIMENSION_COUNT, N(init_start)(m, size, &s));
    s.n_dims = 7;
    REJECT(INTENT_STATUS_CONFIG_MODE_BAD_DIMENSION_COUNT, N(init_start)(m, size, &s));
    /* Modes over 3 dimensions for an R2 robot: the parts disagree. */
    s = F(r2_start)(&c);
    s.n_dims = 3;
    s.n_modes = 3;
    s.modes[2] = 4;
    REJECT(INTENT_STATUS_CONFIG_MISMATCH, N(init_start)(m, size, &s));
    /* The MICO robot with a pose start: the robot and its state disagree. */
    s = F(r2_start)(&c);
    s.robot = INTENT_ROBOT_MICO;
    REJECT(INTENT_STATUS_CONFIG_MISMATCH, N(init_start)(m, size, &s));
    /* R2 goals, an R3 start (the robot's space is the start's; the modes
     * cover its three dimensions): the goals' space is not the robot's. */
    {
        const uint8_t xyz[3] = {1, 2, 4};
        start = F(r2)((REAL)0, (REAL)0);
        start.space = INTENT_SPACE_R3;
        REJECT(INTENT_STATUS_CONFIG_MISMATCH,
               N(init_point)(m, size, &c, F(goals2), 2, xyz, 3, 0, &start));
        /* With the R2 task's two modes the R3 robot is not covered. */
        REJECT(INTENT_STATUS_CONFIG_MODE_DOES_NOT_COVER,
               N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &start));
    }

    /* Non-finite goals and start (NaN and infinity). */
    goals[0] = F(goals2)[0];
    goals[1] = F(goals2)[1];
    goals[1].position[1] = (REAL)NAN;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_point)(m, size, &c, goals, 2, modes_r2, 2, 0, &F(origin)));
    goals[1].position[1] = (REAL)-INFINITY;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_point)(m, size, &c, goals, 2, modes_r2, 2, 0, &F(origin)));
    start = F(r2)((REAL)INFINITY, (REAL)0);
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &start));
    start = F(r2)((REAL)0, (REAL)NAN);
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &start));
    s = F(r2_start)(&c);
    s.start.pose.position[0] = (REAL)NAN;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE, N(init_start)(m, size, &s));
    s = F(r2_start)(&c);
    s.goals[0].position[0] = (REAL)INFINITY;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE, N(init_start)(m, size, &s));
    /* Goals of two spaces. */
    goals[0] = F(goals2)[0];
    goals[1] = F(goals2)[1];
    goals[1].space = INTENT_SPACE_R3;
    REJECT(INTENT_STATUS_CONFIG_POSE_SPACE_MISMATCH,
           N(init_point)(m, size, &c, goals, 2, modes_r2, 2, 0, &F(origin)));
    /* Enumerations: pose space 7 (goal, start), state kind 2, robot 5. */
    goals[1].space = 7;
    REJECT(INTENT_STATUS_BAD_ENUM,
           N(init_point)(m, size, &c, goals, 2, modes_r2, 2, 0, &F(origin)));
    start = F(origin);
    start.space = 7;
    REJECT(INTENT_STATUS_BAD_ENUM,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &start));
    s = F(r2_start)(&c);
    s.start.kind = 2;
    REJECT(INTENT_STATUS_BAD_ENUM, N(init_start)(m, size, &s));
    s = F(r2_start)(&c);
    s.robot = 5;
    REJECT(INTENT_STATUS_BAD_ENUM, N(init_start)(m, size, &s));
    s = F(r2_start)(&c);
    s.goals[1].space = 7;
    REJECT(INTENT_STATUS_BAD_ENUM, N(init_start)(m, size, &s));

    /* SE(3): a goal whose rotation is 2 I, one with a reflection, an SE(3)
     * robot whose start rotation is not orthonormal, a NaN entry. */
    bad = F(goals_se3)[0];
    bad.rotation[0][0] = bad.rotation[1][1] = bad.rotation[2][2] = (REAL)2;
    goals[0] = F(goals_se3)[1];
    goals[1] = bad;
    REJECT(INTENT_STATUS_CONFIG_POSE_NOT_A_ROTATION,
           N(init_mico)(m, size, &c, goals, 2, modes6, 6, 0, F(home)));
    bad = F(goals_se3)[0];
    bad.rotation[2][2] = (REAL)-1;
    goals[1] = bad;
    REJECT(INTENT_STATUS_CONFIG_POSE_NOT_A_ROTATION,
           N(init_point)(m, size, &c, goals, 2, modes6, 6, 0, &F(goals_se3)[2]));
    bad = F(goals_se3)[2];
    bad.rotation[0][1] = (REAL)0.5;
    REJECT(INTENT_STATUS_CONFIG_POSE_NOT_A_ROTATION,
           N(init_point)(m, size, &c, F(goals_se3), 2, modes6, 6, 0, &bad));
    bad = F(goals_se3)[2];
    bad.rotation[1][2] = (REAL)NAN;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_point)(m, size, &c, F(goals_se3), 2, modes6, 6, 0, &bad));
    /* An SE(3) point robot builds with the identity rotation. */
    EXPECT_OK(N(init_point)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, &F(goals_se3)[2]));
    F(build_r2)();

    /* MICO: joint 2 at 0.1 rad, below its 50 deg limit; joint 3 at 6 rad,
     * above its 325 deg limit; a NaN and an infinite joint. */
    for (i = 0; i < 6; i++) {
        q[i] = F(home)[i];
    }
    q[1] = (REAL)0.1;
    REJECT(INTENT_STATUS_CONFIG_POSE_OUT_OF_LIMITS,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, q));
    q[1] = F(home)[1];
    q[2] = (REAL)6;
    REJECT(INTENT_STATUS_CONFIG_POSE_OUT_OF_LIMITS,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, q));
    q[2] = (REAL)NAN;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, q));
    q[2] = (REAL)INFINITY;
    REJECT(INTENT_STATUS_CONFIG_POSE_NON_FINITE,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, q));
    /* MICO with R2 goals: the goals' space is not the arm's. */
    REJECT(INTENT_STATUS_CONFIG_MISMATCH,
           N(init_mico)(m, size, &c, F(goals2), 2, modes6, 6, 0, F(home)));
    set_context(NULL);
}

/* ------------------------------------------------------ memory, pointers */

static void F(test_memory_and_pointers)(void)
{
    struct N(config) c = F(bayes_config)();
    struct intent_controller *m = F(ctrl)();
    size_t size = N(controller_size)();
    struct N(start) s = F(r2_start)(&c);
    struct N(state) st = F(pose_state)(F(origin));
    REAL u[INTENT_MAX_DIMS];
    struct intent_controller *mis_ctrl = (struct intent_controller *)misalign(W.CTRL.b);
    struct intent_controller *garbage = (struct intent_controller *)W.garbage.b;
    void *mis;

    F(zero_user)(u);
    set_context("%s memory and pointers", PREC);

    check(size > 0 && size <= sizeof W.CTRL.b - 64, "%s controller size %zu fits the buffer",
          PREC, size);
    check(N(controller_align)() > 1 && N(controller_align)() <= INTENT_CONTROLLER_ALIGN,
          "%s controller align %zu in 2..=%d", PREC, N(controller_align)(),
          INTENT_CONTROLLER_ALIGN);

    /* Controller memory: too small by one byte, misaligned, NULL. */
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(init_point)(m, size - 1, &c, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(init_mico)(m, size - 1, &c, F(goals_se3), 3, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL, N(init_start)(m, size - 1, &s));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL, N(init_start)(m, 0, &s));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_point)(mis_ctrl, size, &c, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_mico)(mis_ctrl, size, &c, F(goals_se3), 3, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_MISALIGNED, N(init_start)(mis_ctrl, size, &s));
    REJECT(INTENT_STATUS_MISALIGNED, N(tick)(mis_ctrl, u, &st, &W.OUTS.out));
    REJECT(INTENT_STATUS_MISALIGNED, N(set_mode)(mis_ctrl, 1));
    REJECT(INTENT_STATUS_MISALIGNED, N(mode)(mis_ctrl, &W.outs.mode));

    /* NULL, argument by argument. */
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_point)(NULL, size, &c, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_point)(m, size, NULL, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_point)(m, size, &c, NULL, 2, modes_r2, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_point)(m, size, &c, F(goals2), 2, NULL, 2, 0, &F(origin)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, NULL));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_mico)(NULL, size, &c, F(goals_se3), 3, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_mico)(m, size, NULL, F(goals_se3), 3, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_mico)(m, size, &c, NULL, 3, modes6, 6, 0, F(home)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_mico)(m, size, &c, F(goals_se3), 3, NULL, 6, 0, F(home)));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, NULL));
    REJECT(INTENT_STATUS_NULL_POINTER, N(init_start)(NULL, size, &s));
    REJECT(INTENT_STATUS_NULL_POINTER, N(init_start)(m, size, NULL));
    REJECT(INTENT_STATUS_NULL_POINTER, N(tick)(NULL, u, &st, &W.OUTS.out));
    REJECT(INTENT_STATUS_NULL_POINTER, N(tick)(m, NULL, &st, &W.OUTS.out));
    REJECT(INTENT_STATUS_NULL_POINTER, N(tick)(m, u, NULL, &W.OUTS.out));
    REJECT(INTENT_STATUS_NULL_POINTER, N(tick)(m, u, &st, NULL));
    REJECT(INTENT_STATUS_NULL_POINTER, N(set_mode)(NULL, 1));
    REJECT(INTENT_STATUS_NULL_POINTER, N(mode)(NULL, &W.outs.mode));
    REJECT(INTENT_STATUS_NULL_POINTER, N(mode)(m, NULL));

    /* Misaligned struct and array pointers (copies of valid values at an
     * odd address). */
    mis = misalign(MIS.b);
    memcpy(mis, &c, sizeof c);
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_point)(m, size, (const struct N(config) *)mis, F(goals2), 2, modes_r2, 2, 0,
                         &F(origin)));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_mico)(m, size, (const struct N(config) *)mis, F(goals_se3), 3, modes6, 6, 0,
                        F(home)));
    memcpy(mis, F(goals2), sizeof F(goals2));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_point)(m, size, &c, (const struct N(pose) *)mis, 2, modes_r2, 2, 0,
                         &F(origin)));
    memcpy(mis, F(goals_se3), sizeof F(goals_se3));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_mico)(m, size, &c, (const struct N(pose) *)mis, 3, modes6, 6, 0, F(home)));
    memcpy(mis, &F(origin), sizeof F(origin));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, (const struct N(pose) *)mis));
    memcpy(mis, F(home), sizeof F(home));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, (const REAL *)mis));
    memcpy(mis, &s, sizeof s);
    REJECT(INTENT_STATUS_MISALIGNED, N(init_start)(m, size, (const struct N(start) *)mis));
    memcpy(mis, u, sizeof u);
    REJECT(INTENT_STATUS_MISALIGNED, N(tick)(m, (const REAL *)mis, &st, &W.OUTS.out));
    memcpy(mis, &st, sizeof st);
    REJECT(INTENT_STATUS_MISALIGNED, N(tick)(m, u, (const struct N(state) *)mis, &W.OUTS.out));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(tick)(m, u, &st, (struct N(output) *)misalign(W.outs.mis.bytes)));

    /* Controller memory no init has written: garbage, then zeros. */
    memset(W.garbage.b, 0xA7, sizeof W.garbage.b);
    REJECT(INTENT_STATUS_NOT_INITIALISED, N(tick)(garbage, u, &st, &W.OUTS.out));
    REJECT(INTENT_STATUS_NOT_INITIALISED, N(set_mode)(garbage, 0));
    REJECT(INTENT_STATUS_NOT_INITIALISED, N(mode)(garbage, &W.outs.mode));
    memset(W.garbage.b, 0, sizeof W.garbage.b);
    REJECT(INTENT_STATUS_NOT_INITIALISED, N(tick)(garbage, u, &st, &W.OUTS.out));
    REJECT(INTENT_STATUS_NOT_INITIALISED, N(mode)(garbage, &W.outs.mode));
    set_context(NULL);
}

/* ---------------------------------------------------------------- tick */

static void F(test_tick)(void)
{
    struct N(config) c;
    struct intent_controller *m = F(ctrl)();
    size_t size = N(controller_size)();
    REAL u[INTENT_MAX_DIMS];
    struct N(state) st, x;
    struct N(output) first;
    uint8_t mode = 0xEE;
    REAL q[6];
    int i;

    set_context("%s tick", PREC);
    F(build_r2)();
    F(zero_user)(u);
    st = F(pose_state)(F(origin));

    /* The doc-test tick with Bayes inference: the user pushes (0.2, 0)
     * from the origin, in mode 0 ({x}). */
    u[0] = (REAL)0.2;
    fill_sentinel();
    EXPECT_OK(N(tick)(m, u, &st, &W.OUTS.out));
    first = W.OUTS.out;
    /* KL picks mode 1 ({y}): only y separates goals (0.5, +-0.3). */
    check(first.mode == 1, "%s bayes tick: mode %u == 1", PREC, (unsigned)first.mode);
    /* The mode went from 0 to 1 in this tick. */
    check(first.mode_changed == 1, "%s bayes tick: mode_changed %u == 1", PREC,
          (unsigned)first.mode_changed);
    /* No confidence yet, so alpha is 0 and the command is the user's 0.2
     * (already within the user limit 0.2), exactly. */
    check(first.command[0] == (REAL)0.2, "%s bayes tick: command[0] %.9g == 0.2 exactly", PREC,
          (double)first.command[0]);
    check(first.alpha == (REAL)0, "%s bayes tick: alpha %.9g == 0", PREC, (double)first.alpha);
    /* Mode 0 reaches only x; the other components are 0. */
    for (i = 1; i < INTENT_MAX_DIMS; i++) {
        check(first.command[i] == (REAL)0, "%s bayes tick: command[%d] %.9g == 0", PREC, i,
              (double)first.command[i]);
    }
    /* Two goals; (0.2, 0) points at both equally (they are mirror images
     * about the x axis), so the distribution stays uniform: 0.5, 0.5; the
     * unused entries are zero. */
    check(first.n_goals == 2, "%s bayes tick: n_goals %u == 2", PREC, (unsigned)first.n_goals);
    check(first.distribution[0] == first.distribution[1] &&
              fabs((double)first.distribution[0] - 0.5) < 1e-6,
          "%s bayes tick: distribution %.9g %.9g == 0.5 0.5", PREC,
          (double)first.distribution[0], (double)first.distribution[1]);
    for (i = 2; i < INTENT_MAX_GOALS; i++) {
        check(first.distribution[i] == (REAL)0, "%s bayes tick: distribution[%d] == 0", PREC, i);
    }
    check(first.goal < 2, "%s bayes tick: goal %u < 2", PREC, (unsigned)first.goal);
    EXPECT_OK(N(mode)(m, &mode));
    check(mode == 1, "%s intent_mode after the tick: %u == 1", PREC, (unsigned)mode);

    /* The same tick with the default configuration (the DNF), exactly the
     * Rust doc test: mode 1, changed, command[0] == 0.2. */
    c = N(config_default)();
    check(c.inference.kind == INTENT_INFERENCE_KIND_DNF && c.scheme == INTENT_SCHEME_KL,
          "%s config_default is the DNF with KL", PREC);
    EXPECT_OK(N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    fill_sentinel();
    EXPECT_OK(N(tick)(m, u, &st, &W.OUTS.out));
    check(W.OUTS.out.mode == 1 && W.OUTS.out.mode_changed == 1 &&
              W.OUTS.out.command[0] == (REAL)0.2,
          "%s dnf doc-test tick: mode %u changed %u command[0] %.9g (want 1 1 0.2)", PREC,
          (unsigned)W.OUTS.out.mode, (unsigned)W.OUTS.out.mode_changed,
          (double)W.OUTS.out.command[0]);

    /* The user limit clamps: 5.0 along x becomes 0.2 (mode 0 again). */
    EXPECT_OK(N(init_point)(m, size, &c, F(goals2), 2, modes_r2, 2, 0, &F(origin)));
    u[0] = (REAL)5;
    EXPECT_OK(N(tick)(m, u, &st, &W.OUTS.out));
    check(W.OUTS.out.command[0] == (REAL)0.2, "%s clamp: command[0] %.9g == 0.2", PREC,
          (double)W.OUTS.out.command[0]);
    u[0] = (REAL)0.2;

    /* set_mode / mode: mode 1 is in the set, 2 and 255 are not. */
    F(build_r2)();
    EXPECT_OK(N(set_mode)(m, 1));
    EXPECT_OK(N(mode)(m, &mode));
    check(mode == 1, "%s set_mode(1) then mode: %u == 1", PREC, (unsigned)mode);
    EXPECT_OK(N(set_mode)(m, 0));
    REJECT(INTENT_STATUS_MODE_OUT_OF_RANGE, N(set_mode)(m, 2));
    REJECT(INTENT_STATUS_MODE_OUT_OF_RANGE, N(set_mode)(m, 255));
    EXPECT_OK(N(mode)(m, &mode));
    check(mode == 0, "%s mode after refused set_mode: %u == 0", PREC, (unsigned)mode);

    /* request_switch / settled: the mode button moves on cyclically (R2
     * singles: 0 -> 1 -> 0) and settles each mode left (bit 0, then bits 0
     * and 1); a fresh controller has nothing settled. */
    F(build_r2)();
    EXPECT_OK(N(settled)(m, &mode));
    check(mode == 0, "%s settled at start: %u == 0", PREC, (unsigned)mode);
    EXPECT_OK(N(request_switch)(m, &mode));
    check(mode == 1, "%s request_switch from 0: %u == 1", PREC, (unsigned)mode);
    EXPECT_OK(N(settled)(m, &mode));
    check(mode == 1, "%s settled after leaving mode 0: %u == 0b01", PREC, (unsigned)mode);
    EXPECT_OK(N(request_switch)(m, &mode));
    check(mode == 0, "%s request_switch from 1: %u == 0", PREC, (unsigned)mode);
    EXPECT_OK(N(settled)(m, &mode));
    check(mode == 3, "%s settled after leaving mode 1: %u == 0b11", PREC, (unsigned)mode);
    REJECT(INTENT_STATUS_NULL_POINTER, N(request_switch)(NULL, &mode));
    REJECT(INTENT_STATUS_NULL_POINTER, N(request_switch)(m, NULL));
    REJECT(INTENT_STATUS_NULL_POINTER, N(settled)(NULL, &mode));
    REJECT(INTENT_STATUS_NULL_POINTER, N(settled)(m, NULL));

    /* A copy of the bytes is a copy of the controller: two ticks from the
     * same bytes give the same output, bit for bit. */
    F(build_r2)();
    memcpy(W.garbage.b, W.CTRL.b, size);
    EXPECT_OK(N(tick)(m, u, &st, &W.OUTS.out));
    first = W.OUTS.out;
    EXPECT_OK(N(tick)((struct intent_controller *)W.garbage.b, u, &st, &W.OUTS.out));
    check(F(same_output)(&first, &W.OUTS.out), "%s a copied controller ticks identically", PREC);
    /* init_start on the same task builds the same controller. */
    {
        struct N(config) bc = F(bayes_config)();
        struct N(start) s = F(r2_start)(&bc);
        EXPECT_OK(N(init_start)((struct intent_controller *)W.garbage.b, size, &s));
        EXPECT_OK(N(tick)((struct intent_controller *)W.garbage.b, u, &st, &W.OUTS.out));
        check(F(same_output)(&first, &W.OUTS.out),
              "%s init_start and init_point build the same controller", PREC);
    }

    /* Refused ticks on a live controller (R2): non-finite command, in a
     * dimension the mode reaches and in one beyond the space's; state
     * NaN / infinite; state of another space or kind; enums. */
    F(build_r2)();
    u[0] = (REAL)NAN;
    REJECT(INTENT_STATUS_TICK_NON_FINITE_COMMAND, N(tick)(m, u, &st, &W.OUTS.out));
    u[0] = (REAL)0.2;
    u[5] = (REAL)INFINITY;
    REJECT(INTENT_STATUS_TICK_NON_FINITE_COMMAND, N(tick)(m, u, &st, &W.OUTS.out));
    u[5] = (REAL)0;
    x = F(pose_state)(F(r2)((REAL)NAN, (REAL)0));
    REJECT(INTENT_STATUS_TICK_STATE_NON_FINITE, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(r2)((REAL)0, (REAL)-INFINITY));
    REJECT(INTENT_STATUS_TICK_STATE_NON_FINITE, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(se3)((REAL)0, (REAL)0, (REAL)0));
    REJECT(INTENT_STATUS_TICK_STATE_SPACE_MISMATCH, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(joint_state)(F(home));
    REJECT(INTENT_STATUS_TICK_STATE_SPACE_MISMATCH, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(origin));
    x.kind = 2;
    REJECT(INTENT_STATUS_BAD_ENUM, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(origin));
    x.pose.space = 7;
    REJECT(INTENT_STATUS_BAD_ENUM, N(tick)(m, u, &x, &W.OUTS.out));

    /* SE(3) point robot: a state rotation that is not one. */
    c = F(bayes_config)();
    EXPECT_OK(N(init_point)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, &F(goals_se3)[2]));
    x = F(pose_state)(F(goals_se3)[2]);
    EXPECT_OK(N(tick)(m, u, &x, &W.OUTS.out));
    x.pose.rotation[0][0] = (REAL)3;
    REJECT(INTENT_STATUS_TICK_STATE_NOT_A_ROTATION, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(goals_se3)[2]);
    x.pose.rotation[0][0] = (REAL)-1; /* a reflection: determinant -1 */
    REJECT(INTENT_STATUS_TICK_STATE_NOT_A_ROTATION, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(goals_se3)[2]);
    x.pose.rotation[2][1] = (REAL)NAN;
    REJECT(INTENT_STATUS_TICK_STATE_NON_FINITE, N(tick)(m, u, &x, &W.OUTS.out));

    /* MICO: a tick from home succeeds (6 dimensions, zero beyond none);
     * joints outside limits, non-finite, or a pose state are refused. */
    EXPECT_OK(N(init_mico)(m, size, &c, F(goals_se3), 3, modes6, 6, 0, F(home)));
    x = F(joint_state)(F(home));
    fill_sentinel();
    EXPECT_OK(N(tick)(m, u, &x, &W.OUTS.out));
    /* Three goals, a distribution that sums to 1. */
    check(W.OUTS.out.n_goals == 3, "%s mico tick: n_goals %u == 3", PREC,
          (unsigned)W.OUTS.out.n_goals);
    check(fabs((double)W.OUTS.out.distribution[0] + (double)W.OUTS.out.distribution[1] +
               (double)W.OUTS.out.distribution[2] - 1.0) < 1e-5,
          "%s mico tick: distribution sums to 1", PREC);
    check(W.OUTS.out.mode < 6, "%s mico tick: mode %u < 6", PREC, (unsigned)W.OUTS.out.mode);
    for (i = 0; i < 6; i++) {
        q[i] = F(home)[i];
    }
    q[1] = (REAL)0.1;
    x = F(joint_state)(q);
    REJECT(INTENT_STATUS_TICK_STATE_OUT_OF_LIMITS, N(tick)(m, u, &x, &W.OUTS.out));
    q[1] = F(home)[1];
    q[4] = (REAL)NAN;
    x = F(joint_state)(q);
    REJECT(INTENT_STATUS_TICK_STATE_NON_FINITE, N(tick)(m, u, &x, &W.OUTS.out));
    x = F(pose_state)(F(goals_se3)[0]);
    REJECT(INTENT_STATUS_TICK_STATE_SPACE_MISMATCH, N(tick)(m, u, &x, &W.OUTS.out));
    set_context(NULL);
}

/* ---------------------------------------------------------------- link */

static void F(test_link)(void)
{
    struct N(config) c = F(bayes_config)();
    struct N(host_message) h;
    struct N(board_message) b;
    unsigned char frame[2048], start_frame[2048];
    size_t n, i, n_start;
    int found_checksum = 0;
    unsigned v;

    set_context("%s link", PREC);
    /* A distinctive configuration, so the round trip shows every field. */
    c.inference.likelihood = INTENT_LIKELIHOOD_BOLTZMANN;
    c.inference.likelihood_parameter = (REAL)3.25;
    c.scheme = INTENT_SCHEME_ADA;
    c.selection.adaptive_metric = INTENT_METRIC_HEU;
    c.selection.greedy_normalised = 1;
    c.select_every = 3;
    c.selection_budget = 1234;
    c.repellers = 1;
    c.repeller_mu = (REAL)250;
    c.sampling_seed = 0x0123456789ABCDEFull;

    /* Host START: encode, decode, every field equal. */
    memset(&h, 0, sizeof h);
    h.kind = INTENT_HOST_KIND_START;
    h.start = F(r2_start)(&c);
    h.start.id = 0xBEEF;
    h.start.ticks = 321;
    fill_sentinel();
    EXPECT_OK(N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n_start = W.outs.written;
    memcpy(start_frame, W.outs.enc, n_start);
    /* The encoder wrote the frame and nothing after it. */
    for (i = n_start; i < sizeof W.outs.enc && W.outs.enc[i] == 0xA5; i++) {
    }
    check(n_start <= sizeof W.outs.enc && i == sizeof W.outs.enc,
          "%s host start encode writes only its %zu bytes (first change after: %zu)", PREC,
          n_start, i);
    /* Decoding in place stays inside the frame: a sentinel byte after it
     * is left alone. */
    memcpy(frame, start_frame, n_start);
    frame[n_start] = 0xA5;
    EXPECT_OK(N(link_decode_host)(frame, n_start, &W.OUTS.host));
    check(frame[n_start] == 0xA5, "%s decode in place stays within len", PREC);
    /* The zero byte is optional: the frame without it decodes too. */
    memcpy(frame, start_frame, n_start);
    EXPECT_OK(N(link_decode_host)(frame, n_start - 1, &W.OUTS.host));
    /* A length past isize::MAX is refused before the bytes are touched. */
    memcpy(frame, start_frame, n_start);
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL, N(link_decode_host)(frame, SIZE_MAX, &W.OUTS.host));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(link_encode_host)(&h, W.outs.enc, SIZE_MAX, &W.outs.written));
    check(n_start > 2 && n_start < sizeof W.outs.enc && start_frame[n_start - 1] == 0,
          "%s host start frame: %zu bytes ending in its zero", PREC, n_start);
    for (i = 0; i + 1 < n_start; i++) {
        if (start_frame[i] == 0) {
            break;
        }
    }
    check(i + 1 == n_start, "%s host start frame: no zero before the end", PREC);
    memcpy(frame, start_frame, n_start);
    fill_sentinel();
    EXPECT_OK(N(link_decode_host)(frame, n_start, &W.OUTS.host));
    {
        const char *d = F(start_difference)(&h.start, &W.OUTS.host.start);
        check(W.OUTS.host.kind == INTENT_HOST_KIND_START && d == NULL,
              "%s host start round trip (kind %u, first difference %s)", PREC,
              (unsigned)W.OUTS.host.kind, d ? d : "none");
    }
    /* The decoded start builds. */
    EXPECT_OK(N(init_start)((struct intent_controller *)W.garbage.b, N(controller_size)(),
                            &W.OUTS.host.start));

    /* Encode into a buffer one byte too small, then into none. */
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(link_encode_host)(&h, W.outs.enc, n_start - 1, &W.outs.written));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL, N(link_encode_host)(&h, W.outs.enc, 4, &W.outs.written));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL, N(link_encode_host)(&h, NULL, 0, &W.outs.written));
    /* Frame corruption: the last byte before the zero is part of the CRC;
     * changing it fails the CRC or the decoding. */
    memcpy(frame, start_frame, n_start);
    frame[n_start - 2] = (unsigned char)(frame[n_start - 2] == 0x55 ? 0x56 : 0x55);
    {
        enum intent_status st;
        fill_sentinel();
        snapshot();
        st = N(link_decode_host)(frame, n_start, &W.OUTS.host);
        note(st, "link_decode_host(CRC byte changed)");
        check(st == INTENT_STATUS_FRAME_CHECKSUM || st == INTENT_STATUS_FRAME_DECODE,
              "%s CRC byte changed: %s (want FRAME_CHECKSUM or FRAME_DECODE)", PREC,
              status_name(st));
        check_unchanged("link_decode_host(CRC byte changed)");
    }
    /* A changed byte inside the message: some byte of the frame changes a
     * value without breaking COBS or postcard, and the CRC catches it. */
    for (i = 1; i + 2 < n_start && !found_checksum; i++) {
        enum intent_status st;
        memcpy(frame, start_frame, n_start);
        frame[i] ^= 0x01;
        if (frame[i] == 0) {
            continue;
        }
        fill_sentinel();
        snapshot();
        st = N(link_decode_host)(frame, n_start, &W.OUTS.host);
        check(st != INTENT_STATUS_OK, "%s byte %zu changed: refused", PREC, i);
        check_unchanged("link_decode_host(changed byte)");
        if (st == INTENT_STATUS_FRAME_CHECKSUM) {
            note(st, "link_decode_host(one payload byte changed)");
            found_checksum = 1;
        }
    }
    check(found_checksum, "%s a changed payload byte gives FRAME_CHECKSUM", PREC);
    /* Corrupt bytes: a COBS code pointing past the end; garbage; a frame
     * cut short; nothing at all. */
    {
        /* A COBS code byte (9) that points past the frame's end. */
        static const unsigned char past_end[4] = {0x09, 0x01, 0x02, 0x00};
        /* Valid COBS of ten 0xFF bytes: postcard cannot read a message. */
        static const unsigned char ff[12] = {0x0B, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
                                             0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x00};
        unsigned char junk[16];
        memcpy(junk, past_end, sizeof past_end);
        REJECT(INTENT_STATUS_FRAME_DECODE,
               N(link_decode_host)(junk, sizeof past_end, &W.OUTS.host));
        memcpy(junk, ff, sizeof ff);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_host)(junk, sizeof ff, &W.OUTS.host));
        memcpy(frame, start_frame, n_start);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_host)(frame, n_start / 2, &W.OUTS.host));
        junk[0] = 0;
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_host)(junk, 1, &W.OUTS.host));
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_host)(NULL, 0, &W.OUTS.host));
        memcpy(junk, past_end, sizeof past_end);
        REJECT(INTENT_STATUS_FRAME_DECODE,
               N(link_decode_board)(junk, sizeof past_end, &W.OUTS.board));
        memcpy(junk, ff, sizeof ff);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_board)(junk, sizeof ff, &W.OUTS.board));
        memcpy(junk, past_end, sizeof past_end);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(trace_decode)(junk, sizeof past_end, &W.OUTS.trace));
        memcpy(junk, ff, sizeof ff);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(trace_decode)(junk, sizeof ff, &W.OUTS.trace));
        /* A host frame is not a board frame. */
        memcpy(frame, start_frame, n_start);
        REJECT(INTENT_STATUS_FRAME_DECODE, N(link_decode_board)(frame, n_start, &W.OUTS.board));
    }
    /* Host messages with bad fields (kinds 0..=3 exist). */
    h.kind = 4;
    REJECT(INTENT_STATUS_BAD_ENUM,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    h.kind = INTENT_HOST_KIND_START;
    h.start.config.scheme = 99;
    REJECT(INTENT_STATUS_BAD_ENUM,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    h.start.config.scheme = INTENT_SCHEME_KL;
    h.start.n_modes = 0;
    REJECT(INTENT_STATUS_CONFIG_MODE_NO_MODES,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    h.start.n_modes = 2;
    h.start.n_goals = 0;
    REJECT(INTENT_STATUS_CONFIG_POSE_NO_GOALS,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    /* NULL and misaligned arguments of the link functions. */
    memset(&h, 0, sizeof h);
    h.kind = INTENT_HOST_KIND_REPORT;
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_host)(NULL, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_host)(&h, NULL, sizeof W.outs.enc, &W.outs.written));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, NULL));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc,
                               (size_t *)misalign(W.outs.mis.bytes)));
    memcpy(misalign(MIS.b), &h, sizeof h);
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_encode_host)((const struct N(host_message) *)misalign(MIS.b), W.outs.enc,
                               sizeof W.outs.enc, &W.outs.written));
    memcpy(frame, start_frame, n_start);
    REJECT(INTENT_STATUS_NULL_POINTER, N(link_decode_host)(NULL, n_start, &W.OUTS.host));
    REJECT(INTENT_STATUS_NULL_POINTER, N(link_decode_host)(frame, n_start, NULL));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_decode_host)(frame, n_start,
                               (struct N(host_message) *)misalign(W.outs.mis.bytes)));

    /* Host TICK round trip. */
    memset(&h, 0, sizeof h);
    h.kind = INTENT_HOST_KIND_TICK;
    h.user[0] = (REAL)0.125;
    h.user[1] = (REAL)-0.2;
    h.state = F(pose_state)(F(r2)((REAL)0.1, (REAL)0.05));
    EXPECT_OK(N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_host)(frame, n, &W.OUTS.host));
    {
        int ok = W.OUTS.host.kind == INTENT_HOST_KIND_TICK &&
                 F(same_state)(&h.state, &W.OUTS.host.state);
        int k;
        for (k = 0; k < INTENT_MAX_DIMS; k++) {
            ok = ok && F(same)(h.user[k], W.OUTS.host.user[k]);
        }
        check(ok, "%s host tick round trip: kind, user[0..6], state equal", PREC);
    }
    h.state.kind = 2;
    REJECT(INTENT_STATUS_BAD_ENUM,
           N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    /* A SE(3) tick state with a bad rotation still encodes: the link
     * carries the state, and the board's tick refuses it. */
    h.state = F(pose_state)(F(se3)((REAL)0, (REAL)0, (REAL)0));
    h.state.pose.rotation[0][0] = (REAL)2;
    EXPECT_OK(N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));

    /* Host REPORT round trip. */
    memset(&h, 0, sizeof h);
    h.kind = INTENT_HOST_KIND_REPORT;
    EXPECT_OK(N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_host)(frame, n, &W.OUTS.host));
    check(W.OUTS.host.kind == INTENT_HOST_KIND_REPORT, "%s host report round trip: kind %u", PREC,
          (unsigned)W.OUTS.host.kind);

    /* Board OUTPUT: a real tick's output, round trip bit for bit. */
    F(build_r2)();
    {
        REAL u[INTENT_MAX_DIMS];
        struct N(state) st = F(pose_state)(F(origin));
        F(zero_user)(u);
        u[1] = (REAL)0.2; /* towards goal 0 in y; mode 0 reaches x only */
        EXPECT_OK(N(set_mode)(F(ctrl)(), 1));
        EXPECT_OK(N(tick)(F(ctrl)(), u, &st, &W.OUTS.out));
    }
    memset(&b, 0, sizeof b);
    b.kind = INTENT_BOARD_KIND_OUTPUT;
    b.output = W.OUTS.out;
    /* User pushed towards goal 0: it became the more probable. */
    check(b.output.distribution[0] > b.output.distribution[1] && b.output.goal == 0,
          "%s tick toward goal 0: p %.6g > %.6g, goal %u == 0", PREC,
          (double)b.output.distribution[0], (double)b.output.distribution[1],
          (unsigned)b.output.goal);
    EXPECT_OK(N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_board)(frame, n, &W.OUTS.board));
    check(W.OUTS.board.kind == INTENT_BOARD_KIND_OUTPUT &&
              F(same_output)(&b.output, &W.OUTS.board.output),
          "%s board output round trip bit for bit", PREC);
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(link_encode_board)(&b, W.outs.enc, n - 1, &W.outs.written));
    /* Outputs the core cannot have produced: mode_changed 2, no goals,
     * 9 goals, a NaN, a negative and an all-zero distribution. */
    {
        struct N(board_message) bad = b;
        bad.output.mode_changed = 2;
        REJECT(INTENT_STATUS_BAD_ENUM,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.output.n_goals = 0;
        REJECT(INTENT_STATUS_CONFIG_DISTRIBUTION_EMPTY,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.output.n_goals = INTENT_MAX_GOALS + 1;
        REJECT(INTENT_STATUS_CONFIG_DISTRIBUTION_TOO_MANY_GOALS,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.output.distribution[1] = (REAL)NAN;
        REJECT(INTENT_STATUS_CONFIG_DISTRIBUTION_NON_FINITE,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.output.distribution[0] = (REAL)1.5;
        bad.output.distribution[1] = (REAL)-0.5;
        REJECT(INTENT_STATUS_CONFIG_DISTRIBUTION_NEGATIVE,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.output.distribution[0] = (REAL)0;
        bad.output.distribution[1] = (REAL)0;
        REJECT(INTENT_STATUS_CONFIG_DISTRIBUTION_ZERO_MASS,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
        bad = b;
        bad.kind = 5; /* kinds 0..=4 exist */
        REJECT(INTENT_STATUS_BAD_ENUM,
               N(link_encode_board)(&bad, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    }

    /* Host SWITCH (the mode button) round trip. */
    memset(&h, 0, sizeof h);
    h.kind = INTENT_HOST_KIND_SWITCH;
    EXPECT_OK(N(link_encode_host)(&h, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_host)(frame, n, &W.OUTS.host));
    check(W.OUTS.host.kind == INTENT_HOST_KIND_SWITCH, "%s host switch round trip: kind %u", PREC,
          (unsigned)W.OUTS.host.kind);

    /* Board SWITCHED round trip. */
    memset(&b, 0, sizeof b);
    b.kind = INTENT_BOARD_KIND_SWITCHED;
    b.mode = 3;
    EXPECT_OK(N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_board)(frame, n, &W.OUTS.board));
    check(W.OUTS.board.kind == INTENT_BOARD_KIND_SWITCHED && W.OUTS.board.mode == 3,
          "%s board switched round trip: kind %u mode %u", PREC, (unsigned)W.OUTS.board.kind,
          (unsigned)W.OUTS.board.mode);

    /* Board STARTED. */
    memset(&b, 0, sizeof b);
    b.kind = INTENT_BOARD_KIND_STARTED;
    b.id = 0xBEEF;
    EXPECT_OK(N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_board)(frame, n, &W.OUTS.board));
    check(W.OUTS.board.kind == INTENT_BOARD_KIND_STARTED && W.OUTS.board.id == 0xBEEF,
          "%s board started round trip: kind %u id 0x%x", PREC, (unsigned)W.OUTS.board.kind,
          (unsigned)W.OUTS.board.id);

    /* Board REPORT. */
    memset(&b, 0, sizeof b);
    b.kind = INTENT_BOARD_KIND_REPORT;
    b.report.ticks = 1;
    b.report.rejected = 2;
    b.report.deadline_misses = 3;
    b.report.worst_tick_counts = 4000000;
    b.report.timer_hz = 5;
    b.report.counts_per_mega_instruction = 6;
    b.report.stack_high_water = 0xFFFFFFFFu;
    EXPECT_OK(N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    fill_sentinel();
    EXPECT_OK(N(link_decode_board)(frame, n, &W.OUTS.board));
    check(W.OUTS.board.kind == INTENT_BOARD_KIND_REPORT && W.OUTS.board.report.ticks == 1 &&
              W.OUTS.board.report.rejected == 2 && W.OUTS.board.report.deadline_misses == 3 &&
              W.OUTS.board.report.worst_tick_counts == 4000000 &&
              W.OUTS.board.report.timer_hz == 5 &&
              W.OUTS.board.report.counts_per_mega_instruction == 6 &&
              W.OUTS.board.report.stack_high_water == 0xFFFFFFFFu,
          "%s board report round trip: all seven counters", PREC);

    /* Board ERROR: every status a board can send round-trips; the others
     * (OK, the C-only misuses, unknown values) are not link errors. */
    for (v = 0; v < 256; v++) {
        enum intent_status st;
        memset(&b, 0, sizeof b);
        b.kind = INTENT_BOARD_KIND_ERROR;
        b.error = v;
        if (status_name((enum intent_status)v) == NULL || v < 16) {
            fill_sentinel();
            snapshot();
            st = N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written);
            note(st, "link_encode_board(ERROR, error = OK / C-edge status / unknown value)");
            check(st == INTENT_STATUS_NOT_A_LINK_ERROR,
                  "%s error frame with %u: %s (want NOT_A_LINK_ERROR)",
                  PREC, v, status_name(st));
            check_unchanged("link_encode_board(ERROR, not a link error)");
            continue;
        }
        st = N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written);
        note(st, "link_encode_board(ERROR)");
        check(st == INTENT_STATUS_OK, "%s error frame with %s encodes: %s", PREC,
              status_name((enum intent_status)v), status_name(st));
        n = W.outs.written;
        memcpy(frame, W.outs.enc, n);
        fill_sentinel();
        st = N(link_decode_board)(frame, n, &W.OUTS.board);
        note(st, "link_decode_board(ERROR)");
        check(st == INTENT_STATUS_OK && W.OUTS.board.kind == INTENT_BOARD_KIND_ERROR &&
                  W.OUTS.board.error == v,
              "%s error frame with %s round trip: %s kind %u error %u", PREC,
              status_name((enum intent_status)v), status_name(st), (unsigned)W.OUTS.board.kind,
              (unsigned)W.OUTS.board.error);
    }
    b.error = 0xFFFFFFFFu;
    REJECT(INTENT_STATUS_NOT_A_LINK_ERROR,
           N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    b.error = INTENT_STATUS_NULL_POINTER;
    REJECT(INTENT_STATUS_NOT_A_LINK_ERROR,
           N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    /* NULL and misaligned arguments. */
    b.error = INTENT_STATUS_CONFIG_BAD_TIME_STEP;
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_board)(NULL, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_board)(&b, NULL, sizeof W.outs.enc, &W.outs.written));
    REJECT(INTENT_STATUS_NULL_POINTER,
           N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, NULL));
    REJECT(INTENT_STATUS_BUFFER_TOO_SMALL,
           N(link_encode_board)(&b, W.outs.enc, 2, &W.outs.written));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc,
                               (size_t *)misalign(W.outs.mis.bytes)));
    memcpy(misalign(MIS.b), &b, sizeof b);
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_encode_board)((const struct N(board_message) *)misalign(MIS.b), W.outs.enc,
                                sizeof W.outs.enc, &W.outs.written));
    EXPECT_OK(N(link_encode_board)(&b, W.outs.enc, sizeof W.outs.enc, &W.outs.written));
    n = W.outs.written;
    memcpy(frame, W.outs.enc, n);
    REJECT(INTENT_STATUS_NULL_POINTER, N(link_decode_board)(NULL, n, &W.OUTS.board));
    REJECT(INTENT_STATUS_NULL_POINTER, N(link_decode_board)(frame, n, NULL));
    REJECT(INTENT_STATUS_MISALIGNED,
           N(link_decode_board)(frame, n, (struct N(board_message) *)misalign(W.outs.mis.bytes)));
    set_context(NULL);
}

/* --------------------------------------------------------------- trace */

/* The first frames of a golden trace: a HEADER that builds, TICK frames
 * that replay bit for bit (the full replay is replay.c). */
static void F(test_trace)(unsigned char *data, size_t len)
{
    size_t pos = 0, k;
    int headers = 0, ticks = 0;
    static unsigned char frame[4096];
    set_context("%s trace", PREC);
    check(data != NULL && len > 0, "%s golden trace read", PREC);
    while (data != NULL && pos < len && ticks < 20) {
        size_t end = pos;
        enum intent_status st;
        while (end < len && data[end] != 0) {
            end++;
        }
        if (end == len || end + 1 - pos > sizeof frame) {
            check(0, "%s golden trace frame at %zu: no zero byte or too long", PREC, pos);
            break;
        }
        memcpy(frame, data + pos, end + 1 - pos);
        k = end + 1 - pos;
        pos = end + 1;
        fill_sentinel();
        st = N(trace_decode)(frame, k, &W.OUTS.trace);
        note(st, "trace_decode(golden frame)");
        check(st == INTENT_STATUS_OK, "%s golden frame decodes: %s", PREC, status_name(st));
        if (st != INTENT_STATUS_OK) {
            break;
        }
        if (W.OUTS.trace.kind == INTENT_TRACE_KIND_HEADER) {
            headers++;
            EXPECT_OK(N(init_start)((struct intent_controller *)W.garbage.b, N(controller_size)(),
                                    &W.OUTS.trace.header));
        } else if (W.OUTS.trace.kind == INTENT_TRACE_KIND_TICK) {
            struct N(trace_message) t = W.OUTS.trace;
            check(headers > 0, "%s golden tick after a header", PREC);
            EXPECT_OK(N(tick)((struct intent_controller *)W.garbage.b, t.user, &t.state,
                              &W.OUTS.out));
            check(F(same_output)(&W.OUTS.out, &t.output), "%s golden tick %d replays bit for bit",
                  PREC, ticks);
            ticks++;
        } else {
            check(0, "%s golden trace: unexpected kind %u early", PREC,
                  (unsigned)W.OUTS.trace.kind);
            break;
        }
    }
    check(headers >= 1 && ticks == 20, "%s golden trace: %d header(s), %d ticks (want >= 1, 20)",
          PREC, headers, ticks);
    /* The header frame, damaged, and NULL / misaligned arguments. */
    if (data != NULL && len > 0) {
        size_t end = 0;
        while (end < len && data[end] != 0) {
            end++;
        }
        if (end < len && end + 1 <= sizeof frame) {
            k = end + 1;
            memcpy(frame, data, k);
            REJECT(INTENT_STATUS_NULL_POINTER, N(trace_decode)(NULL, k, &W.OUTS.trace));
            REJECT(INTENT_STATUS_NULL_POINTER, N(trace_decode)(frame, k, NULL));
            REJECT(INTENT_STATUS_MISALIGNED,
                   N(trace_decode)(frame, k,
                                   (struct N(trace_message) *)misalign(W.outs.mis.bytes)));
            memcpy(frame, data, k);
            REJECT(INTENT_STATUS_FRAME_DECODE, N(trace_decode)(frame, k - 10, &W.OUTS.trace));
        }
    }
    set_context(NULL);
}

/* intent_config_default: the values the header documents (the paper's
 * configuration, DNF and KL; every scheme's parameters at their
 * defaults). Literals are rounded to REAL as the library rounds them. */
static void F(test_config_default)(void)
{
    struct N(config) c = N(config_default)();
    set_context("%s config_default", PREC);
#define EQ(field, value) \
    check(c.field == (value), "%s config_default " #field " == " #value, PREC)
    EQ(dt, (REAL)0.1);
    EQ(inference.kind, INTENT_INFERENCE_KIND_DNF);
    EQ(inference.proximity_radius, (REAL)1);
    EQ(inference.likelihood, INTENT_LIKELIHOOD_ANGLE_GAUSSIAN);
    EQ(inference.likelihood_parameter, (REAL)(3.14159265358979323846 / 2));
    EQ(inference.mix_uniform, (REAL)0.01);
    EQ(inference.tau_moving, (REAL)5);
    EQ(inference.tau_idle, (REAL)5);
    EQ(inference.lambda, (REAL)1);
    EQ(inference.dnf_proximity, 0);
    EQ(inference.dnf_proximity_radius, (REAL)1);
    EQ(scheme, INTENT_SCHEME_KL);
    EQ(selection.v_lim, (REAL)0.2);
    EQ(selection.horizon_steps, 10);
    EQ(selection.heuristic_long_steps, 20);
    EQ(selection.heuristic_weight, (REAL)0.5);
    EQ(selection.tie_tolerance, (REAL)1e-3);
    EQ(selection.greedy_normalised, 0);
    EQ(selection.projection, INTENT_PROJECTION_VERTICES);
    EQ(selection.kappa, (REAL)20);
    EQ(selection.samples_per_goal, 5);
    EQ(selection.sampled_horizon_steps, 40);
    EQ(selection.adaptive_metric, INTENT_METRIC_KL);
    EQ(selection.adaptive_confidence, (REAL)1.2);
    EQ(selection.stall_aware, 0);
    EQ(selection.settle_steps, (REAL)1);
    EQ(selection.release_steps, (REAL)2);
    EQ(selection.minor_share, (REAL)0.5);
    EQ(select_every, 4);
    EQ(selection_budget, 0);
    EQ(repellers, 0);
    EQ(repeller_mu, (REAL)1000);
    EQ(autonomy_speed_cap, (REAL)0.2);
    EQ(rho1_ng, (REAL)1.2);
    EQ(rho2_ng, (REAL)1.4);
    EQ(rho3, (REAL)0.7);
    EQ(user_limit, (REAL)0.2);
    EQ(rotation_length, (REAL)1);
    EQ(sampling_seed, 0);
#undef EQ
    set_context(NULL);
}

static void F(run_all)(unsigned char *golden, size_t golden_len)
{
    F(test_config_default)();
    F(fixtures)();
    F(build_r2)();
    F(test_memory_and_pointers)();
    F(test_build_errors)();
    F(test_config_validation)();
    F(test_tick)();
    F(test_link)();
    F(test_trace)(golden, golden_len);
}
