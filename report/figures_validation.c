/* Figures 6 and 7: the verification model against the digitized film.
 * The thesis drew the phi computed from the film's theta and psi beside the phi
 * read off the film; here the film is the digitized take (synthetic for the
 * sample, rendered from a simulated motion), each phi with its sd band, and
 * kip-validate's verdict, judged against the measurement's uncertainty, stated
 * on the figure.  The validation of the simulation the take was rendered from
 * (no measurement error: the model's own) stays as a smaller panel when its
 * files are there; with --take-only a take of one's own has none, and no swing.
 */
#include "kip_error.h"
#include "report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)

/* The layout of d->sto once loaded: the film's validation, its digitized
 * angles, then the simulation's validations (Figure 7: restarted, one
 * integration), when there. */
enum { PHI_FILM = 0, PHI_ANGLES = 1, PHI_SIM = 2 };

const kip_sto *report_phi_sim(const figure_data *d, int k) {
  return PHI_SIM + k < d->nsto ? &d->sto[PHI_SIM + k] : NULL;
}

/* The number of segments: the phi_cK columns ("phi_c" and digits only,
 * not phi_computed_sdK). */
static int count_segments(const kip_sto *s) {
  int n = 0;
  for (size_t j = 0; j < s->ncols; j++) {
    const char *nm = s->colnames[j];
    n += strncmp(nm, "phi_c", 5) == 0 && nm[5] &&
         strspn(nm + 5, "0123456789") == strlen(nm + 5);
  }
  return n;
}

/* Segment k's start time (header segK=start=...), NaN if not given. */
static double segment_start(const kip_sto *s, int k) {
  char key[16];
  snprintf(key, sizeof key, "seg%d", k);
  const char *v = kip_sto_meta(s, key);
  double t;
  return v && sscanf(v, "start=%lf", &t) == 1 ? t : NAN;
}

/* The judgement of segment k (header segK_judged=chi2= dof= p= within_2sd=
 * p_within_2sd= n=); 0 when the header has none (no sd columns). */
typedef struct seg_judged {
  double chi2, p, within2, p_within2;
  int dof;
} seg_judged;

static int segment_judged(const kip_sto *s, int k, seg_judged *j) {
  char key[24];
  snprintf(key, sizeof key, "seg%d_judged", k);
  const char *v = kip_sto_meta(s, key);
  return v && sscanf(v, "chi2=%lf dof=%d p=%lf within_2sd=%lf p_within_2sd=%lf",
                     &j->chi2, &j->dof, &j->p, &j->within2, &j->p_within2) == 5;
}

/* The verdict in a few words for the difference panel's title: agrees or
 * not, and the lowest of the segments' p values with its threshold (the
 * number after "< " or ">= " in kip-validate's verdict). */
void report_short_verdict(const kip_sto *s, char *buf, size_t cap) {
  const char *v = report_meta(s, "verdict");
  int agrees = !strncmp(v, "the model agrees", 16);
  int disagrees = !strncmp(v, "the model does not agree", 24);
  if (!agrees && !disagrees) {
    snprintf(buf, cap, "not judged");
    return;
  }
  double pmin = INFINITY;
  int worst = 0, within = 0;
  seg_judged j;
  for (int k = 1; k <= count_segments(s); k++)
    if (segment_judged(s, k, &j)) {
      if (j.p < pmin)
        pmin = j.p, worst = k, within = 0;
      if (j.p_within2 < pmin)
        pmin = j.p_within2, worst = k, within = 1;
    }
  const char *at = strstr(v, agrees ? ">= " : "< ");
  double alpha = at ? atof(at + (agrees ? 3 : 2)) : NAN;
  size_t n =
      snprintf(buf, cap, "the model %s", agrees ? "agrees" : "does not agree");
  if (worst && n < cap)
    n += snprintf(buf + n, cap - n, " (segment %d's %s p = %.3g", worst,
                  within ? "within-2-sd" : "chi-square", pmin);
  if (worst && n < cap)
    snprintf(buf + n, cap - n, isnan(alpha) ? ")" : " %s %.3g)",
             agrees ? ">=" : "<", alpha);
}

/* ---- loading ------------------------------------------------------------ */

/* A simulation's validation: with --take-only a missing one is left out
 * (*have = 0), the figure drawn from the film alone. */
static int load_sim(const report_inputs *in, figure_data *d, const char *path,
                    const char *fig, int *have) {
  int st = report_load_sto(d, path, fig);
  if (st && in->skip_missing && report_missing_file(kip_error_message()))
    return *have = 0, KIP_OK;
  return st;
}

/* The film's validation and angles after the simulations (loaded first,
 * so a report without them names them first, as before), then moved to
 * the front: PHI_FILM, PHI_ANGLES, PHI_SIM... */
static int load_film(figure_data *d, const char *validate, const char *angles,
                     const char *fig) {
  int nsim = d->nsto;
  int st = report_load_sto(d, validate, fig);
  if (!st)
    st = report_load_sto(d, angles, fig);
  if (st)
    return st;
  const kip_sto *v = &d->sto[nsim];
  if (kip_sto_col(v, "phi_c1") < 0 || kip_sto_col(v, "phi_err") < 0)
    return kip_error(KIP_EINPUT,
                     "%s: %s needs kip-validate's columns phi_c1 "
                     "and phi_err",
                     validate, fig);
  if (kip_sto_col(&d->sto[nsim + 1], "phi") < 0)
    return kip_error(KIP_EINPUT, "%s: %s needs a column phi", angles, fig);
  kip_sto sim[2];
  for (int k = 0; k < nsim; k++)
    sim[k] = d->sto[k];
  d->sto[PHI_FILM] = d->sto[nsim];
  d->sto[PHI_ANGLES] = d->sto[nsim + 1];
  for (int k = 0; k < nsim; k++)
    d->sto[PHI_SIM + k] = sim[k];
  return KIP_OK;
}

/* "0.6119, 1.208, 1.804 s" or "none": the restart times of a validation. */
static void restart_list(const kip_sto *s, char *buf, size_t cap) {
  size_t n = 0;
  buf[0] = '\0';
  for (int k = 2; k <= count_segments(s) && n < cap; k++)
    n += snprintf(buf + n, cap - n, "%s%.4g", k > 2 ? ", " : "",
                  segment_start(s, k));
  if (!n)
    snprintf(buf, cap, "none");
  else if (n < cap)
    snprintf(buf + n, cap - n, " s");
}

/* Column name's median (deg) and its largest value (deg). */
static int median_max_deg(const kip_sto *s, const char *name, double *med,
                          double *max) {
  int j = kip_sto_col(s, name);
  int st = report_median_col(s, j, med);
  *med *= DEG;
  *max = -INFINITY;
  for (size_t i = 0; j >= 0 && i < s->nrows; i++)
    if (isfinite(kip_sto_at(s, i, (size_t)j)))
      *max = fmax(*max, kip_sto_at(s, i, (size_t)j) * DEG);
  return st;
}

/* The caption's sentences about the film's validation: what each panel
 * shows and the verdict in full. */
static int film_caption(figure_data *d, char *buf, size_t cap) {
  const kip_sto *v = &d->sto[PHI_FILM];
  double sd_med, sd_max, csd_max;
  int st = median_max_deg(v, "phi_sd", &sd_med, &sd_max);
  int nseg = count_segments(v);
  csd_max = -INFINITY;
  for (int k = 1; !st && k <= nseg; k++) {
    char col[32];
    double m, x;
    snprintf(col, sizeof col, "phi_computed_sd%d", k);
    st = median_max_deg(v, col, &m, &x);
    csd_max = fmax(csd_max, x);
  }
  if (st)
    return st;
  char restarts[200], segs[300] = "";
  restart_list(v, restarts, sizeof restarts);
  for (int k = 1, n = 0; k <= nseg && n < (int)sizeof segs; k++) {
    char key[16];
    snprintf(key, sizeof key, "seg%d", k);
    const char *sv = kip_sto_meta(v, key), *r = sv ? strstr(sv, "rms=") : NULL;
    n += snprintf(segs + n, sizeof segs - n, "%s%.3g", k > 1 ? ", " : "",
                  r ? atof(r + 4) * DEG : NAN);
  }
  const char *rms = kip_sto_meta(v, "rms_all");
  snprintf(buf, cap,
           "Top: phi %s (points, one per frame; the line is the smoothed "
           "phi the model was given, with its +-1 sd band, %.3g deg at the "
           "median) and phi computed by the verification "
           "model from the smoothed theta and psi, from t = 0 s%s%s%s "
           "+-1 sd band: the measurement's uncertainty "
           "carried through the model, up to %.3g deg. Middle: computed - "
           "digitized with the +-2 sd band of the difference, where the "
           "verdict is read: %s. RMS difference %.3g deg (%s deg per "
           "segment).",
           d->label[1], sd_med,
           nseg > 1 ? "; restarted from the smoothed phi and its rate at "
                    : " in one integration",
           nseg > 1 ? restarts : "",
           nseg > 1 ? ", each segment with its" : " with its", csd_max,
           report_meta(v, "verdict"), rms ? atof(rms) * DEG : NAN, segs);
  return KIP_OK;
}

/* The legends' words (provenance.c): label[0] what was validated,
 * label[1] what the points are ("digitized from the synthetic take",
 * "digitized film"), label[2] what the simulation is. */
static void phi_labels(const report_inputs *in, figure_data *d,
                       const char *what) {
  report_validated_words(in, &d->sto[PHI_FILM], what, d->label[0],
                         sizeof d->label[0]);
  const char *fw = report_film_words(in);
  snprintf(d->label[1], sizeof d->label[1], "%s%s",
           strncmp(fw, "digitized", 9) ? "digitized " : "", fw);
  if (report_phi_sim(d, 0))
    report_validated_words(in, report_phi_sim(d, 0), what, d->label[2],
                           sizeof d->label[2]);
}

/* The inputs of Figures 6 and 7 for the appendix. */
static void phi_inputs(figure_data *d, const char *validate, const char *angles,
                       const char *const *sims, int nsim) {
  report_add_input(d, &d->sto[PHI_FILM], validate,
                   " (the model against the digitized take)");
  report_add_input(d, &d->sto[PHI_ANGLES], angles,
                   " (phi per frame, the points)");
  for (int k = 0; k < nsim; k++)
    report_add_input(d, &d->sto[PHI_SIM + k], sims[k],
                     " (the model against the simulation, bottom panel)");
}

int load_fig06(const report_inputs *in, figure_data *d) {
  int have = 1;
  int st = load_sim(in, d, in->swing_validate, "Figure 6", &have);
  if (!st)
    st = load_film(d, in->swing_film_validate, in->swing_angles, "Figure 6");
  if (st)
    return st;
  phi_labels(in, d, "swing");
  char film[3000] = "", sim[800] = "";
  if ((st = film_caption(d, film, sizeof film)))
    return st;
  const kip_sto *s = report_phi_sim(d, 0);
  if (s) {
    snprintf(sim, sizeof sim,
             " Bottom: the same model against the %s the take was rendered "
             "from, without measurement error: RMS %.3g deg, the model's own "
             "error (the simulated performer's inertias differ from the "
             "model's by up to 8 %%, a slow drift in amplitude and phase).",
             d->label[2], atof(report_meta(s, "rms_all")) * DEG);
  }
  snprintf(d->caption, sizeof d->caption,
           "Figure 6 analog. The swing (%.4g frames/s), the model against "
           "the %s. %s%s",
           atof(report_meta(&d->sto[PHI_ANGLES], "frame_rate")), d->label[0],
           film, sim);
  const char *sims[1] = {in->swing_validate};
  phi_inputs(d, in->swing_film_validate, in->swing_angles, sims, have);
  return KIP_OK;
}

int load_fig07(const report_inputs *in, figure_data *d) {
  int have = 1, have1 = 1;
  int st = load_sim(in, d, in->kipup_restarts, "Figure 7", &have);
  if (!st && have)
    st = load_sim(in, d, in->kipup_validate, "Figure 7", &have1);
  if (!st && have && !have1) { /* both or neither */
    kip_sto_free(&d->sto[--d->nsto]);
    have = 0;
  }
  if (!st)
    st = load_film(d, in->film_validate, in->angles, "Figure 7");
  if (st)
    return st;
  phi_labels(in, d, "kip-up");
  char film[3000] = "", sim[1000] = "";
  if ((st = film_caption(d, film, sizeof film)))
    return st;
  if (have) {
    const kip_sto *r = report_phi_sim(d, 0), *one = report_phi_sim(d, 1);
    char restarts[200];
    restart_list(r, restarts, sizeof restarts);
    snprintf(sim, sizeof sim,
             " Bottom: the same model against the %s, without measurement "
             "error: computed - simulated phi, restarted at %s (one style "
             "per segment, as above; RMS %.3g deg) and in one integration "
             "(grey; RMS %.3g deg): each restart removes the error "
             "accumulated before it, as in the thesis.",
             d->label[2], restarts, atof(report_meta(r, "rms_all")) * DEG,
             atof(report_meta(one, "rms_all")) * DEG);
  }
  snprintf(d->caption, sizeof d->caption,
           "Figure 7 analog. The kip-up, the model against the %s. %s%s",
           d->label[0], film, sim);
  const char *sims[2] = {in->kipup_restarts, in->kipup_validate};
  phi_inputs(d, in->film_validate, in->angles, sims, have ? 2 : 0);
  return KIP_OK;
}

/* ---- drawing ------------------------------------------------------------ */

double *report_pool_col(report_pool *p, const kip_sto *s, const char *name,
                        double k) {
  double *v = p->n < REPORT_POOL_MAX ? report_column(s, name) : NULL;
  if (!v) {
    p->oom = 1;
    return NULL;
  }
  for (size_t i = 0; i < s->nrows; i++)
    v[i] *= k;
  return p->v[p->n++] = v;
}

double *report_pool_new(report_pool *p, size_t n) {
  double *v = p->n < REPORT_POOL_MAX ? malloc(sizeof *v * (n ? n : 1)) : NULL;
  if (!v)
    p->oom = 1;
  else
    p->v[p->n++] = v;
  return v;
}

void report_pool_free(report_pool *p) {
  for (int k = 0; k < p->n; k++)
    free(p->v[k]);
  p->n = 0;
}

/* The segments' palette entries: the palette without its black (the
 * digitized phi) and its grey (the one-integration curve). */
static int segment_index(int k) {
  static const int idx[] = {1, 2, 4, 5};
  return idx[(k - 1) % 4];
}

static kip_style grey_style(void) {
  kip_style g = kip_style_series(3);
  g.r = g.g = g.b = 0.6;
  return g;
}

/* v -/+ m sd into lo, hi. */
static void band(const double *v, const double *sd, double m, double *lo,
                 double *hi, size_t n) {
  for (size_t i = 0; i < n; i++) {
    lo[i] = v[i] - m * sd[i];
    hi[i] = v[i] + m * sd[i];
  }
}

/* The x range of every panel: the film's. */
static kip_range time_range(const kip_sto *v) {
  kip_range r;
  kip_range_init(&r);
  if (v->nrows) {
    kip_range_add_value(&r, kip_sto_at(v, 0, 0));
    kip_range_add_value(&r, kip_sto_at(v, v->nrows - 1, 0));
  }
  return r;
}

/* "2  computed from t = 0 s" for the first segment, "3  computed,
 * restarted at 0.6119 s" for the next ones. */
static void segment_label(const kip_sto *v, int k, int nseg, char *buf,
                          size_t cap) {
  if (k == 1)
    snprintf(buf, cap, "2  computed from t = %.4g s%s", segment_start(v, 1),
             nseg > 1 ? "" : ", one integration");
  else
    snprintf(buf, cap, "%d  restarted at %.4g s", k + 1, segment_start(v, k));
}

enum { MAX_SEG = 16 };

/* Top: the digitized phi (points per frame, and the smoothed line the
 * model was given with its band) and each segment's computed phi with
 * its band. */
static int phi_panel(cairo_t *cr, const figure_data *d, double x, double y,
                     double w, double h, int xlabel) {
  const kip_sto *v = &d->sto[PHI_FILM], *a = &d->sto[PHI_ANGLES];
  int nseg = count_segments(v);
  nseg = nseg < MAX_SEG ? nseg : MAX_SEG;
  report_pool p = {{0}, 0, 0};
  double *t = report_pool_col(&p, v, "time", 1),
         *m = report_pool_col(&p, v, "phi", DEG);
  double *msd = report_pool_col(&p, v, "phi_sd", DEG);
  double *ta = report_pool_col(&p, a, "time", 1),
         *ma = report_pool_col(&p, a, "phi", DEG);
  double *mlo = report_pool_new(&p, v->nrows),
         *mhi = report_pool_new(&p, v->nrows);
  double *c[MAX_SEG], *lo[MAX_SEG], *hi[MAX_SEG];
  kip_range yr;
  kip_range_init(&yr);
  for (int k = 0; k < nseg && !p.oom; k++) {
    char col[32], sdc[32];
    snprintf(col, sizeof col, "phi_c%d", k + 1);
    snprintf(sdc, sizeof sdc, "phi_computed_sd%d", k + 1);
    c[k] = report_pool_col(&p, v, col, DEG);
    double *sd = report_pool_col(&p, v, sdc, DEG);
    lo[k] = report_pool_new(&p, v->nrows),
    hi[k] = report_pool_new(&p, v->nrows);
    if (p.oom)
      break;
    band(c[k], sd, 1, lo[k], hi[k], v->nrows);
    kip_range_add(&yr, lo[k], v->nrows);
    kip_range_add(&yr, hi[k], v->nrows);
  }
  if (p.oom) {
    report_pool_free(&p);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  band(m, msd, 1, mlo, mhi, v->nrows);
  kip_range_add(&yr, ma, a->nrows);
  kip_range_add(&yr, m, v->nrows);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, time_range(v), yr, 1,
                 xlabel ? "time (s)" : NULL, "phi (deg)",
                 "phi digitized, and computed by the model");
  /* The digitized phi under the computed: its points hide the lines. */
  kip_style pt = kip_style_series(0);
  pt.marker = 1;
  char l[240];
  snprintf(l, sizeof l, "1  phi %s", d->label[1]);
  kip_axes_points(&ax, ta, ma, a->nrows, pt, l);
  kip_axes_band(&ax, t, mlo, mhi, v->nrows, kip_style_band(0), NULL);
  kip_style solid = kip_style_series(0);
  solid.width = 0.8;
  kip_axes_line(&ax, t, m, v->nrows, solid, NULL);
  for (int k = 0; k < nseg; k++)
    kip_axes_band(&ax, t, lo[k], hi[k], v->nrows,
                  kip_style_band(segment_index(k + 1)),
                  k == 0 ? "+-1 sd" : NULL);
  for (int k = 0; k < nseg; k++) {
    segment_label(v, k + 1, nseg, l, sizeof l);
    kip_axes_line(&ax, t, c[k], v->nrows,
                  kip_style_series(segment_index(k + 1)), l);
  }
  kip_axes_end(&ax);
  report_pool_free(&p);
  return KIP_OK;
}

/* Middle: computed - digitized with the difference's +-2 sd band, the
 * band the verdict's within-2-sd test counts; the verdict in its title. */
static int difference_panel(cairo_t *cr, const figure_data *d, double x,
                            double y, double w, double h, int xlabel) {
  const kip_sto *v = &d->sto[PHI_FILM];
  report_pool p = {{0}, 0, 0};
  double *t = report_pool_col(&p, v, "time", 1),
         *e = report_pool_col(&p, v, "phi_err", DEG);
  double *esd = report_pool_col(&p, v, "phi_err_sd", DEG);
  double *lo = report_pool_new(&p, v->nrows),
         *hi = report_pool_new(&p, v->nrows);
  if (p.oom) {
    report_pool_free(&p);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  band(e, esd, 2, lo, hi, v->nrows);
  kip_range yr;
  kip_range_init(&yr);
  kip_range_add(&yr, e, v->nrows);
  kip_range_add(&yr, lo, v->nrows);
  kip_range_add(&yr, hi, v->nrows);
  char verdict[200], title[260];
  report_short_verdict(v, verdict, sizeof verdict);
  snprintf(title, sizeof title, "Verdict: %s", verdict);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, time_range(v), yr, 1,
                 xlabel ? "time (s)" : NULL, "difference (deg)", title);
  kip_axes_band(&ax, t, lo, hi, v->nrows, kip_style_band(1),
                "+-2 sd of the difference");
  kip_axes_hline(&ax, 0, grey_style(), NULL);
  kip_axes_line(&ax, t, e, v->nrows, kip_style_series(0),
                "computed - digitized");
  kip_axes_end(&ax);
  report_pool_free(&p);
  return KIP_OK;
}

/* Bottom: the model against the simulation the take was rendered from,
 * computed - simulated, each segment in its style (and, for Figure 7, the
 * one integration in grey). */
static int simulation_panel(cairo_t *cr, const figure_data *d, double x,
                            double y, double w, double h) {
  const kip_sto *s = report_phi_sim(d, 0), *one = report_phi_sim(d, 1);
  int nseg = count_segments(s);
  nseg = nseg < MAX_SEG ? nseg : MAX_SEG;
  report_pool p = {{0}, 0, 0};
  double *t = report_pool_col(&p, s, "time", 1),
         *m = report_pool_col(&p, s, "phi", DEG);
  double *c[MAX_SEG];
  for (int k = 0; k < nseg && !p.oom; k++) {
    char col[32];
    snprintf(col, sizeof col, "phi_c%d", k + 1);
    c[k] = report_pool_col(&p, s, col, DEG);
  }
  double *t1 = one ? report_pool_col(&p, one, "time", 1) : NULL;
  double *c1 = one ? report_pool_col(&p, one, "phi_c1", DEG) : NULL;
  double *m1 = one ? report_pool_col(&p, one, "phi", DEG) : NULL;
  if (p.oom) {
    report_pool_free(&p);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range yr;
  kip_range_init(&yr);
  for (int k = 0; k < nseg; k++) {
    for (size_t i = 0; i < s->nrows; i++)
      c[k][i] -= m[i];
    kip_range_add(&yr, c[k], s->nrows);
  }
  for (size_t i = 0; one && i < one->nrows; i++)
    c1[i] -= m1[i];
  if (one)
    kip_range_add(&yr, c1, one->nrows);
  char title[240], l[240];
  snprintf(title, sizeof title, "computed - %s", d->label[2]);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, time_range(&d->sto[PHI_FILM]), yr, 1,
                 "time (s)", "difference (deg)", title);
  kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
  if (one)
    kip_axes_line(&ax, t1, c1, one->nrows, grey_style(), "one integration");
  for (int k = 0; k < nseg; k++) {
    if (k == 0)
      snprintf(l, sizeof l, "%s",
               one ? "restarted (segments as above)" : "one integration");
    kip_axes_line(&ax, t, c[k], s->nrows,
                  kip_style_series(segment_index(k + 1)), k == 0 ? l : NULL);
  }
  kip_axes_end(&ax);
  report_pool_free(&p);
  return KIP_OK;
}

/* Figures 6 and 7: the phi panel, the difference with the verdict and,
 * when the simulation's validation is there, its panel below. */
static int draw_phi_figure(cairo_t *cr, const figure_data *d, double x,
                           double y, double w, double h) {
  int sim = report_phi_sim(d, 0) != NULL;
  double gap = 34;
  double h1 = sim ? 0.5 * (h - 2 * gap) : 0.62 * (h - gap);
  double h2 = sim ? 0.27 * (h - 2 * gap) : h - gap - h1;
  double h3 = h - 2 * gap - h1 - h2;
  int st = phi_panel(cr, d, x, y, w, h1, 0);
  if (!st)
    st = difference_panel(cr, d, x, y + h1 + gap, w, h2, !sim);
  if (!st && sim)
    st = simulation_panel(cr, d, x, y + h1 + h2 + 2 * gap, w, h3);
  return st;
}

int draw_fig06(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  return draw_phi_figure(cr, d, x, y, w, h);
}

int draw_fig07(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  return draw_phi_figure(cr, d, x, y, w, h);
}
