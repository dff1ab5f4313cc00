/*
 * cycle_record.c: what the cycle records (cycle_int.h): per output step
 * the series of piston 0, slipper 0 and the block and piston 0's history;
 * at a revolution's end the machine's sums over all pistons (in the
 * symmetric mode piston i is piston 0 shifted by 2 pi i / z); fields
 * every fields_every_rad; and the summary of the last revolution (paper
 * eq. 32-35).
 * Record k of a revolution holds the state at the end of step k, shaft
 * angle (k + 1) step.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "cycle_int.h"
#include "errors.h"

#define TWO_PI (2.0 * M_PI)

int cycle__record_init(struct cyc *c)
{
    int r, k;

    for (r = 0; r < 2; r++) {
        for (k = 0; k < H_COUNT; k++)
            if (!(c->rec.hist[r][k] = calloc((size_t)c->n, sizeof(double))))
                return SOLVER_ENOMEM;
        for (k = 0; k < CS_COUNT; k++)
            if (!(c->rec.ser[r][k] = calloc((size_t)c->n, sizeof(double))))
                return SOLVER_ENOMEM;
    }
    return SOLVER_OK;
}

static void free_fields(struct cycle_field *f, size_t n)
{
    size_t k;

    for (k = 0; k < n; k++) {
        free(f[k].p);
        free(f[k].h);
        free(f[k].T);
        free(f[k].mu);
        free(f[k].theta);
        free(f[k].w);
    }
}

void cycle__record_free(struct cyc *c)
{
    int r, k;

    for (r = 0; r < 2; r++) {
        for (k = 0; k < H_COUNT; k++)
            free(c->rec.hist[r][k]);
        for (k = 0; k < CS_COUNT; k++)
            free(c->rec.ser[r][k]);
    }
    free_fields(c->rec.fields, c->rec.n_fields);
    free(c->rec.fields);
}

/* The fractional record index of shaft angle a. */
static double step_index(const struct cyc *c, double a)
{
    double x = cycle__wrap(a) / (TWO_PI / c->n) - 1.0;

    return x < 0.0 ? x + c->n : x;
}

/* v (one revolution's records) at shaft angle a, linear between records. */
static double at_angle(const struct cyc *c, const double *v, double a)
{
    double x = step_index(c, a), f;
    int k0 = (int)floor(x), k1;

    f = x - k0;
    k0 %= c->n;
    k1 = (k0 + 1) % c->n;
    return v[k0] + f * (v[k1] - v[k0]);
}

double cycle__history(const struct cyc *c, int q, double a)
{
    double x = step_index(c, a), f;
    int k0 = (int)floor(x), k1, reached;
    const double *cur = c->rec.hist[0][q], *prev = c->rec.hist[1][q];
    double v0, v1;

    f = x - k0;
    k0 %= c->n;
    k1 = (k0 + 1) % c->n;
    reached = c->k; /* steps 0..k-1 of this revolution are recorded */
    if (k1 < reached && k0 < reached) {
        v0 = cur[k0];
        v1 = cur[k1];
    } else if (c->rec.have_prev) {
        v0 = k0 < reached ? cur[k0] : prev[k0];
        v1 = k1 < reached ? cur[k1] : prev[k1];
    } else {
        return reached > 0 ? cur[reached - 1] : 0.0;
    }
    return v0 + f * (v1 - v0);
}

/* Sum over the z pistons of v, piston 0's records over a revolution. */
static double sum_shifted(const struct cyc *c, const double *v, double phi)
{
    double s = 0.0;
    int i;

    for (i = 0; i < c->z; i++)
        s += at_angle(c, v, phi + TWO_PI * i / c->z);
    return s;
}

static int keep_field(struct cyc *c, int gap, const struct body *b,
                      double phi_deg)
{
    struct cycle_record *rc = &c->rec;
    const struct film *f = body_film(b);
    const double *w = body_deflection(b);
    struct cycle_field *fd;
    size_t n = (size_t)f->n, k;

    if (rc->n_fields == rc->cap_fields) {
        size_t cap = rc->cap_fields ? 2 * rc->cap_fields : 64;
        struct cycle_field *nf = realloc(rc->fields, cap * sizeof(*nf));

        if (!nf)
            return SOLVER_ENOMEM;
        rc->fields = nf;
        rc->cap_fields = cap;
    }
    fd = &rc->fields[rc->n_fields];
    memset(fd, 0, sizeof(*fd));
    fd->gap = gap;
    fd->phi_deg = phi_deg;
    fd->ni = f->g.ni;
    fd->nj = f->g.nj;
    fd->p = malloc(n * sizeof(float));
    fd->h = malloc(n * sizeof(float));
    fd->T = malloc(n * sizeof(float));
    fd->mu = malloc(n * sizeof(float));
    fd->theta = malloc(n * sizeof(float));
    fd->w = w ? malloc(n * sizeof(float)) : NULL;
    rc->n_fields++;
    if (!fd->p || !fd->h || !fd->T || !fd->mu || !fd->theta || (w && !fd->w))
        return SOLVER_ENOMEM;
    for (k = 0; w && k < n; k++)
        fd->w[k] = (float)w[k];
    for (k = 0; k < n; k++) {
        fd->p[k] = (float)f->p[k];
        fd->h[k] = (float)f->h[k];
        fd->T[k] = (float)f->T[k];
        fd->mu[k] = (float)f->mu[k];
        fd->theta[k] = (float)f->theta[k];
    }
    return SOLVER_OK;
}

/* The normal force of a slipper on the plate (without the case pressure's
 * share on its back). */
static double normal_force(const struct cyc *c, const struct slipper_result *q)
{
    double Ro = c->m->slipper.outer_radius_m;

    return q->F_z_N - c->op->p_case_Pa * M_PI * Ro * Ro;
}

int cycle__record_step(struct cyc *c, double t, const double *y)
{
    double **s = c->rec.ser[0], **h = c->rec.hist[0];
    double w = c->op->omega_rad_s, phi = cycle__wrap(cycle__phi(c, t));
    const struct piston_result *pr = &cycle__piston(c, 0)->res.piston;
    const struct slipper_result *sr = &cycle__slipper(c, 0)->res.slipper;
    const struct block_result *br = &cycle__block(c)->res.block;
    const int ib[BODY_KINDS] = {0, c->np, 2 * c->np};
    struct chamber_flows fl;
    double every = c->nu->fields_every_rad;
    int k = c->k, i, og = c->off[c->np], ob = c->off[2 * c->np], rc;

    chamber_get_flows(c->ch, &fl);
    s[CS_PHI][k] = phi * 180.0 / M_PI;
    s[CS_P_CHAMBER][k] = c->step.p1[0];
    s[CS_P_HP][k] = c->step.php1;
    s[CS_Q_OUT][k] = fl.Q_load;
    s[CS_Q_SK][k] = pr->Q_case_m3_s;
    s[CS_Q_SG][k] = sr->Q_case_m3_s;
    s[CS_Q_SB][k] = br->Q_case_m3_s;
    for (i = 0; i < 4; i++)
        s[CS_E1 + i][k] = y[i];
    for (i = 0; i < 3; i++) {
        s[CS_HG1 + i][k] = y[og + i];
        s[CS_HB1 + i][k] = y[ob + i];
    }
    s[CS_F_TKX][k] = pr->F_T_circ_N;
    s[CS_F_TKY][k] = pr->F_T_axial_N;
    s[CS_F_TG][k] = hypot(sr->F_T_x_N, sr->F_T_y_N);
    s[CS_M_SB][k] = br->s.friction_power_W / w;
    s[CS_H_MIN_K][k] = pr->s.h_min_m;
    s[CS_H_MIN_G][k] = sr->s.h_min_m;
    s[CS_H_MIN_B][k] = br->s.h_min_m;
    s[CS_P_MAX_K][k] = pr->s.p_max_Pa;
    s[CS_P_MAX_G][k] = sr->s.p_max_Pa;
    s[CS_P_MAX_B][k] = br->s.p_max_Pa;
    s[CS_F_N][k] = normal_force(c, sr);
    {
        double Fr[3];

        /* what the retainer's stop presses slipper 0 on with */
        cycle_loads_retainer(c->m, y + og, Fr);
        s[CS_F_RET][k] = -Fr[0];
    }
    /* piston 0's history, for the symmetric mode and the sums */
    h[H_Q_K][k] = pr->Q_chamber_m3_s;
    h[H_Q_G][k] = sr->Q_orifice_m3_s;
    h[H_FT_AX][k] = pr->F_T_axial_N;
    h[H_FTG_X][k] = sr->F_T_x_N;
    h[H_FTG_Y][k] = sr->F_T_y_N;
    h[H_P_FRIC_K][k] = pr->s.friction_power_W;
    h[H_P_FRIC_G][k] = sr->s.friction_power_W;
    h[H_F_N][k] = s[CS_F_N][k];
    h[H_LOSS_K][k] = pr->s.power_loss_W;
    h[H_LOSS_G][k] = sr->s.power_loss_W;
    h[H_FLOW_K][k] = pr->s.flow_power_W;
    h[H_FLOW_G][k] = sr->s.flow_power_W;
    h[H_Q_CASE_K][k] = pr->Q_case_m3_s;
    h[H_Q_CASE_G][k] = sr->Q_case_m3_s;
    h[H_LOSS_B][k] = br->s.power_loss_W;
    h[H_FLOW_B][k] = br->s.flow_power_W;
    h[H_SQ][k] = pr->s.squeeze_power_W + sr->s.squeeze_power_W;
    h[H_SQ_B][k] = br->s.squeeze_power_W;
    h[H_MEAN_K][k] = 0.25 * (fabs(y[0]) + fabs(y[1]) + fabs(y[2]) + fabs(y[3]));
    h[H_MEAN_G][k] = (y[og] + y[og + 1] + y[og + 2]) / 3.0;
    h[H_MEAN_B][k] = (y[ob] + y[ob + 1] + y[ob + 2]) / 3.0;
    if (c->nu->full) {
        double qk = 0, qg = 0, mk = 0, mg = 0, msx = 0, loss = 0;

        for (i = 0; i < c->z; i++) {
            const struct piston_result *p = &cycle__piston(c, i)->res.piston;
            const struct slipper_result *q = &cycle__slipper(c, i)->res.slipper;
            double th = phi + TWO_PI * i / c->z;

            qk += p->Q_case_m3_s;
            qg += q->Q_case_m3_s;
            mk += p->s.friction_power_W / w;
            mg += q->s.friction_power_W / w;
            msx += normal_force(c, q) * c->m->R_B_m * cos(th) /
                   cos(c->kin.beta_rad);
            loss += p->s.power_loss_W + q->s.power_loss_W;
        }
        s[CS_Q_SK_ALL][k] = qk;
        s[CS_Q_SG_ALL][k] = qg;
        s[CS_M_SK][k] = mk;
        s[CS_M_SG][k] = mg;
        s[CS_M_SX][k] = msx;
        s[CS_P_LOSS][k] = loss + br->s.power_loss_W;
    }
    if (every > 0.0) {
        double a = fmod(phi + 1e-9, every);

        if (a < c->nu->step_rad * 0.999) {
            double deg = phi * 180.0 / M_PI;
            int g;

            for (g = 0; g < BODY_KINDS; g++) {
                rc = keep_field(c, g, c->body[ib[g]], deg);
                if (rc)
                    return rc;
            }
        }
    }
    return SOLVER_OK;
}

void cycle__record_finish(struct cyc *c)
{
    double **s = c->rec.ser[0], **h = c->rec.hist[0], w = c->op->omega_rad_s;
    int k, i;

    for (k = 0; k < c->n; k++) {
        double phi = s[CS_PHI][k] * M_PI / 180.0;

        if (!c->nu->full) {
            double msx = 0.0;

            s[CS_Q_SK_ALL][k] = sum_shifted(c, h[H_Q_CASE_K], phi);
            s[CS_Q_SG_ALL][k] = sum_shifted(c, h[H_Q_CASE_G], phi);
            s[CS_M_SK][k] = sum_shifted(c, h[H_P_FRIC_K], phi) / w;
            s[CS_M_SG][k] = sum_shifted(c, h[H_P_FRIC_G], phi) / w;
            /* eq. 35: each slipper's normal force at its lever */
            for (i = 0; i < c->z; i++) {
                double th = phi + TWO_PI * i / c->z;

                msx += at_angle(c, h[H_F_N], th) * c->m->R_B_m * cos(th) /
                       cos(c->kin.beta_rad);
            }
            s[CS_M_SX][k] = msx;
            s[CS_P_LOSS][k] = sum_shifted(c, h[H_LOSS_K], phi) +
                              sum_shifted(c, h[H_LOSS_G], phi) + h[H_LOSS_B][k];
        }
        s[CS_Q_SE][k] = s[CS_Q_SK_ALL][k] + s[CS_Q_SG_ALL][k] + s[CS_Q_SB][k];
    }
}

void cycle__record_rotate(struct cyc *c)
{
    struct cycle_record *r = &c->rec;
    int q;

    for (q = 0; q < CS_COUNT; q++) {
        double *sw = r->ser[1][q];

        r->ser[1][q] = r->ser[0][q];
        r->ser[0][q] = sw;
    }
    for (q = 0; q < H_COUNT; q++) {
        double *sw = r->hist[1][q];

        r->hist[1][q] = r->hist[0][q];
        r->hist[0][q] = sw;
    }
    r->have_prev = 1;
    free_fields(r->fields, r->n_fields);
    r->n_fields = 0;
}

double cycle__mean(const double *v, int n)
{
    double s = 0.0;
    int k;

    for (k = 0; k < n; k++)
        s += v[k];
    return s / n;
}

void cycle__summarize(struct cyc *c, struct cycle_result *res)
{
    struct cycle_summary *s = &res->sum;
    double **v = c->rec.ser[0], **h = c->rec.hist[0];
    double dp = c->op->p_high_Pa - c->op->p_low_Pa;
    double w = c->op->omega_rad_s, Vg = kinematics_displacement(&c->kin);
    double M_ideal = Vg * dp / TWO_PI, qmin = INFINITY, qmax = -INFINITY;
    double flowK = 0.0, flowG = 0.0, flowB = 0.0;
    int n = c->n, k;

    s->Q_SK_m3_s = cycle__mean(v[CS_Q_SK_ALL], n);
    s->Q_SG_m3_s = cycle__mean(v[CS_Q_SG_ALL], n);
    s->Q_SB_m3_s = cycle__mean(v[CS_Q_SB], n);
    s->Q_Se_m3_s = s->Q_SK_m3_s + s->Q_SG_m3_s + s->Q_SB_m3_s;
    s->M_SK_Nm = cycle__mean(v[CS_M_SK], n);
    s->M_SG_Nm = cycle__mean(v[CS_M_SG], n);
    s->M_SB_Nm = cycle__mean(v[CS_M_SB], n);
    s->M_S_Nm = s->M_SK_Nm + s->M_SG_Nm + s->M_SB_Nm;
    s->P_S_W = w * s->M_S_Nm + dp * s->Q_Se_m3_s;
    s->Q_ideal_m3_s = Vg * w / TWO_PI;
    s->Q_out_m3_s = cycle__mean(v[CS_Q_OUT], n);
    for (k = 0; k < n; k++) {
        qmin = fmin(qmin, v[CS_Q_OUT][k]);
        qmax = fmax(qmax, v[CS_Q_OUT][k]);
        flowK += h[H_FLOW_K][k];
        flowG += h[H_FLOW_G][k];
        flowB += h[H_FLOW_B][k];
    }
    s->ripple = (qmax - qmin) / fabs(s->Q_out_m3_s);
    s->P_dissipated_W = cycle__mean(v[CS_P_LOSS], n);
    /* over a periodic revolution every piston does what piston 0 does */
    s->P_leak_W = (c->z * (flowK + flowG) + flowB) / n;
    s->P_squeeze_W =
        (c->z * cycle__mean(h[H_SQ], n) + cycle__mean(h[H_SQ_B], n));
    if (c->op->mode == CHAMBER_PUMP) {
        s->eta_v = s->Q_out_m3_s / s->Q_ideal_m3_s;
        s->eta_hm = M_ideal / (M_ideal + s->M_S_Nm);
    } else {
        s->eta_v = s->Q_ideal_m3_s / fabs(s->Q_out_m3_s);
        s->eta_hm = (M_ideal - s->M_S_Nm) / M_ideal;
    }
    s->eta_t = s->eta_v * s->eta_hm;
    s->M_Sx_mean_Nm = cycle__mean(v[CS_M_SX], n);
    for (k = 0; k < BODY_KINDS; k++) {
        s->drift[k] = c->set.drift[k];
        s->squeeze[k] = c->set.squeeze[k];
    }
}

void cycle__record_take(struct cyc *c, struct cycle_result *res)
{
    int q;

    res->n = c->n;
    for (q = 0; q < CS_COUNT; q++) {
        res->series[q] = c->rec.ser[0][q];
        c->rec.ser[0][q] = NULL;
    }
    res->fields = c->rec.fields;
    res->n_fields = c->rec.n_fields;
    c->rec.fields = NULL;
    c->rec.n_fields = 0;
}

void cycle_result_free(struct cycle_result *res)
{
    int q;

    for (q = 0; q < CS_COUNT; q++)
        free(res->series[q]);
    free_fields(res->fields, res->n_fields);
    free(res->fields);
    memset(res, 0, sizeof(*res));
}
