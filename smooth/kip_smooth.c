/* kip-smooth: smoothing and differentiation of angle series with
 * propagated measurement error (Ghosh 1974, Ch. 2.6; docs/formats.md §4.4).
 *
 *   kip-smooth IN.sto -o OUT.sto [options]
 *
 * For every data column X (but kip-digitize's quality columns, or those
 * named by --columns) the output holds
 * X X_sd X_dot X_dot_sd X_ddot X_ddot_sd, and the header records how each
 * column was smoothed.  A column X_sd of the input beside X is X's claimed
 * sd per sample (kip-digitize writes them): it weights and checks the fit
 * (smooth.h) and is not smoothed itself.  The numerical work is in smooth.c,
 * spline.c, butterworth.c and savgol.c; this file is the command line. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_sto.h"
#include "smooth.h"
#include "spline.h"

#include <malloc.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#define PROG "kip-smooth"
#define MAX_COLS 256
/* s: the longest gap bridged by default.  The kip-up's joints reverse
 * about every tenth of a second (the sample motion's hip rate changes sign
 * 9 times in 2.2 s, 0.12 s apart at the closest), and a reversal inside a
 * gap is lost to any smoother: across the 0.3-0.7 s gaps of a blurred 32
 * frames/s take the spline's rates missed by up to 14 rad/s at a posterior
 * sd of 0.5 (z-scores of 15-30), an error bar no later stage should get.
 * Such a gap is left as a gap; --max-gap changes the limit (0: bridge
 * every gap, as before). */
#define SMOOTH_MAX_GAP_S 0.1

typedef struct {
  const char *in, *out, *columns;
  smooth_opts o;
  int select_set; /* --select, --edf or --p given */
  const char *sigma_text;
  int sigma_in_deg;
  const char *calibration;                 /* kip-digitize calibrate's INI */
  double calib_sd;                         /* rad: its [digitize] angle_sd */
  double calib_repeat_deg, calib_bias_deg; /* NaN when absent */
  int mc;
  unsigned long seed;
  int ignore_sd_columns;     /* --sd-columns ignore */
  double max_gap_s;          /* --max-gap: longer gaps left as gaps */
  const char *rho_text;      /* --rho, NULL: auto */
  const char *method_opt[3]; /* an option given that only one method takes */
  const char *fit_opt;       /* one that spline and butterworth take */
} smooth_args;

static void usage(FILE *fp) {
  fputs(
      "Usage: " PROG " IN.sto -o OUT.sto [options]\n"
      "\n"
      "Smooths every data column X of IN.sto (but kip-digitize's quality\n"
      "columns; or those of --columns) and\n"
      "writes time and, per column, X X_sd X_dot X_dot_sd X_ddot X_ddot_sd:\n"
      "value, rate and acceleration, each with its standard deviation\n"
      "propagated from the measurement error through the (linear) smoother,\n"
      "ends and gaps included, smoothing bias too by default (--sd).  NaN\n"
      "samples are left out of the fit; all three quantities are still\n"
      "reported at their times, but for gaps longer than --max-gap.\n"
      "\n"
      "  -o, --out PATH        output series (required; written atomically)\n"
      "  --columns A,B,..      columns to smooth (default: every data column\n"
      "                        but kip-digitize's quality columns X_px,\n"
      "                        X_resid, X_reason; header: not_smoothed=)\n"
      "  --method M            spline (default) | butterworth | savgol\n"
      "\n"
      "spline: Woltring's GCVSPL natural smoothing spline, knots at the\n"
      "samples, uneven time and gaps allowed; minimizes\n"
      "  sum (y - s)^2 + p * int (s^(m))^2 dt\n"
      "  --order O             quintic (default; m = 3, degree 5) | cubic\n"
      "                        (m = 2, degree 3)\n"
      "  --edf E               choose p so that the effective number of\n"
      "                        parameters tr(A) is E\n"
      "  --p P                 use this p (unit s^(2m-1): s^5 quintic, s^3\n"
      "                        cubic)\n"
      "\n"
      "butterworth: zero-lag (forward-backward) low-pass, odd reflection at\n"
      "the ends, gaps bridged linearly, then central differences; needs\n"
      "evenly spaced time\n"
      "  --cutoff HZ           -3 dB cutoff of the zero-lag filter (default:\n"
      "                        chosen by --select)\n"
      "  --filter-order N      order of one pass, even (default 2, i.e. a\n"
      "                        4th-order zero-lag filter)\n"
      "\n"
      "spline and butterworth: how p or the cutoff is chosen\n"
      "  --select S            gcv: robust generalized cross-validation\n"
      "                        (Craven & Wahba 1979; Lukas 2006) with\n"
      "                        --gcv-gamma\n"
      "                        sigma: predicted mean squared error for the\n"
      "                        given --sigma/--sigma-deg (default when a\n"
      "                        sigma is given, gcv otherwise)\n"
      "                        residual (butterworth): Winter's residual\n"
      "                        analysis; it oversmooths (rates less\n"
      "                        accurate) and its bias outgrows the sd\n"
      "  --gcv-gamma G         robustness of GCV, 0 < G <= 1 (default 0.3;\n"
      "                        1 = plain Craven-Wahba GCV, which now and\n"
      "                        then chooses near-interpolation)\n"
      "\n"
      "savgol: Savitzky-Golay local least-squares polynomial\n"
      "  --window W            samples, odd (default 7: 0.11 s at 62.1 Hz)\n"
      "  --degree D            polynomial degree 2..6 (default 3)\n"
      "\n"
      "measurement error:\n"
      "  a column X_sd beside X in IN.sto (kip-digitize's) is X's claimed\n"
      "  sd per sample: the spline is weighted by it (Woltring's weighted\n"
      "  GCVSPL form) with AR(1)-correlated errors, p and the correlation\n"
      "  chosen by REML; the claim is checked against the residuals and\n"
      "  widened where they show more (never narrowed); butterworth and\n"
      "  savgol weight their sd by it (header: sd_claim=, sd_scale=,\n"
      "  sigma_hat=, rho=, widened=).  X_sd is not smoothed itself\n"
      "  --sd-columns C        use (default) | ignore: smooth as without them\n"
      "  --rho R               auto (default: estimated, by REML with the\n"
      "                        claim as the errors' sd) or the lag-one\n"
      "                        correlation 0..0.95 of the claimed errors\n"
      "  --max-gap S           seconds: a gap (missing samples) whose valid\n"
      "                        neighbours lie further apart is left as a\n"
      "                        gap, nan in every column (default 0.1: a\n"
      "                        kip-up's joints reverse about every 0.1 s,\n"
      "                        which no smoother recovers across a gap;\n"
      "                        0 bridges every gap; a sample or two\n"
      "                        alone between such gaps go with them;\n"
      "                        header max_gap_s=, X.gaps_left=)\n"
      "  --sigma-deg S         measurement sd in degrees (files hold\n"
      "                        radians), e.g. from the rod calibration\n"
      "  --sigma S             measurement sd in data units (not with X_sd\n"
      "                        columns unless --sd-columns ignore)\n"
      "  --calibration FILE    the angle sd measured by kip-digitize\n"
      "                        calibrate on static rods (its -o INI:\n"
      "                        [digitize] angle_sd, rad) as the floor of\n"
      "                        the angle columns' (phi*, theta*, psi*)\n"
      "                        claimed sd, or their claim where there is\n"
      "                        no X_sd; checked and widened as above;\n"
      "                        other columns as without a sigma (header:\n"
      "                        calibration=, calibration_angle_sd=,\n"
      "                        sigma_from=claim); refused when larger than\n"
      "                        an angle column's spread\n"
      "                        without any of these, each column's sigma is\n"
      "                        estimated from its residuals (header:\n"
      "                        sigma_from=residual)\n"
      "  --monte-carlo N       also smooth N noisy replicates of the fit (its\n"
      "                        sigma, parameter chosen again each time); adds\n"
      "                        X_mc_sd X_dot_mc_sd X_ddot_mc_sd and the ratio\n"
      "                        of replicate to operator sd in the header\n"
      "  --seed S              random seed for --monte-carlo (default 1)\n"
      "  --sd K                bayes (default for spline and butterworth):\n"
      "                        posterior sd (Wahba 1983), sigma^2 times\n"
      "                        L S L^T for the smoother S: measurement\n"
      "                        error plus the smoothing bias it implies\n"
      "                        (on the simulated kip-up +-1 sd covers\n"
      "                        value and rate 63-71 % of the time); the\n"
      "                        rate sd no less than a central\n"
      "                        difference's error h^2/6 |x'''| times\n"
      "                        the cutoff over the Nyquist frequency\n"
      "                        (header rate_sd_floored=)\n"
      "                        operator (savgol's only one):\n"
      "                        sigma * norm of the operator's row,\n"
      "                        sigma^2 L S S^T L^T, measurement error\n"
      "                        alone (narrower; the bias is left out)\n"
      "\n"
      "  -v, --verbose         progress on stderr (default: when a terminal)\n"
      "  --help, --version\n"
      "\n"
      "Header: source, command, method and its settings; per column the\n"
      "smoothing parameter (p= and cutoff_hz=, or cutoff_hz=, or window=),\n"
      "chosen_by=gcv|sigma|dof|given|residual|reml, edf= (tr S),\n"
      "residual_rms=, sigma= and sigma_from=given|residual|claim, sd= (which\n"
      "sd, and why), sd_alternative= and sd_operator_ratio= or\n"
      "sd_bayes_ratio= (RMS of the other sd over the reported one); with a\n"
      "claimed sd sd_claim=, sd_floored=, sigma0=, sigma0_from=, sd_scale=,\n"
      "sigma_hat=, rho=, rho_from=, widened= and sd_check= (what they mean).\n"
      "A key common to all columns\n"
      "is written once (key=), otherwise per column (X.key=): look up\n"
      "X.key, then key.  Input header keys are kept as in.KEY.\n"
      "\n"
      "exit status: 0 success, 1 bad input, 2 usage error\n",
      fp);
}

/* ---- command line ---------------------------------------------------------
 */

static int parse_method(const char *v, smooth_opts *o) {
  static const char *const names[] = {"spline", "butterworth", "savgol", NULL};
  static const smooth_method methods[] = {SMOOTH_SPLINE, SMOOTH_BUTTERWORTH,
                                          SMOOTH_SAVGOL};
  int k;
  int st = kip_cli_choice("--method", v, names, &k);
  if (!st)
    o->method = methods[k];
  return st;
}

/* The spline's m: quintic splines penalize the third derivative. */
static int parse_order(const char *v, smooth_opts *o) {
  static const char *const names[] = {"quintic", "cubic", NULL};
  int k;
  int st = kip_cli_choice("--order", v, names, &k);
  if (!st)
    o->m = k == 0 ? 3 : 2;
  return st;
}

static int parse_select(const char *v, smooth_args *a) {
  static const char *const names[] = {"gcv", "sigma", "residual", NULL};
  static const smooth_select rules[] = {SMOOTH_SELECT_GCV, SMOOTH_SELECT_SIGMA,
                                        SMOOTH_SELECT_RESIDUAL};
  int k;
  int st = kip_cli_choice("--select", v, names, &k);
  if (!st) {
    a->o.select = rules[k];
    a->select_set = 1;
  }
  return st;
}

static int parse_p(const char *v, smooth_args *a) {
  a->o.select = SMOOTH_SELECT_GIVEN;
  a->select_set = 1;
  int st = kip_cli_double("--p", v, &a->o.p);
  if (!st && a->o.p < 0.0)
    st = kip_error(KIP_EUSAGE, "--p '%s': must be >= 0", v);
  return st;
}

static int parse_gamma(const char *v, smooth_opts *o) {
  int st = kip_cli_double("--gcv-gamma", v, &o->gcv_gamma);
  if (!st && !(o->gcv_gamma > 0.0 && o->gcv_gamma <= 1.0))
    st = kip_error(KIP_EUSAGE, "--gcv-gamma '%s': must be in (0, 1]", v);
  return st;
}

static int parse_sigma(const char *opt, const char *v, smooth_args *a) {
  if (a->sigma_text || a->calibration)
    return kip_error(KIP_EUSAGE,
                     "give --sigma, --sigma-deg or --calibration, once");
  a->sigma_text = v;
  a->sigma_in_deg = strcmp(opt, "--sigma-deg") == 0;
  return kip_cli_positive(opt, v, &a->o.sigma);
}

static int parse_sd(const char *v, smooth_opts *o) {
  static const char *const names[] = {"operator", "bayes", NULL};
  int k;
  int st = kip_cli_choice("--sd", v, names, &k);
  if (!st)
    o->sd = k == 0 ? SMOOTH_SD_OPERATOR : SMOOTH_SD_BAYES;
  return st;
}

static int parse_seed(const char *v, smooth_args *a) {
  long s = 0;
  int st = kip_cli_long("--seed", v, 0, 2147483647L, &s);
  a->seed = (unsigned long)s;
  return st;
}

static int parse_calibration(const char *v, smooth_args *a) {
  if (a->sigma_text || a->calibration)
    return kip_error(KIP_EUSAGE,
                     "give --sigma, --sigma-deg or --calibration, once");
  a->calibration = v;
  return KIP_OK;
}

static int parse_sd_columns(const char *v, smooth_args *a) {
  static const char *const names[] = {"use", "ignore", NULL};
  int k;
  int st = kip_cli_choice("--sd-columns", v, names, &k);
  if (!st)
    a->ignore_sd_columns = k == 1;
  return st;
}

static int parse_max_gap(const char *v, smooth_args *a) {
  int st = kip_cli_double("--max-gap", v, &a->max_gap_s);
  if (!st && !(a->max_gap_s >= 0.0))
    st = kip_error(KIP_EUSAGE,
                   "--max-gap '%s': seconds, 0 or more (0: bridge every gap)",
                   v);
  return st;
}

static int parse_rho(const char *v, smooth_args *a) {
  a->rho_text = v;
  if (strcmp(v, "auto") == 0) {
    a->o.rho = NAN;
    return KIP_OK;
  }
  int st = kip_cli_double("--rho", v, &a->o.rho);
  if (!st && !(a->o.rho >= 0.0 && a->o.rho <= SMOOTH_RHO_MAX))
    st = kip_error(KIP_EUSAGE, "--rho '%s': auto, or a number 0..%g", v,
                   SMOOTH_RHO_MAX);
  return st;
}

enum {
  OPT_OUT,
  OPT_COLUMNS,
  OPT_METHOD,
  OPT_ORDER,
  OPT_SELECT,
  OPT_EDF,
  OPT_P,
  OPT_GCV_GAMMA,
  OPT_CUTOFF,
  OPT_FILTER_ORDER,
  OPT_WINDOW,
  OPT_DEGREE,
  OPT_SIGMA_DEG,
  OPT_SIGMA,
  OPT_CALIBRATION,
  OPT_SD,
  OPT_MONTE_CARLO,
  OPT_SEED,
  OPT_SD_COLUMNS,
  OPT_RHO,
  OPT_MAX_GAP
};
static const kip_cli_opt options[] = {
    {"--out", 'o', 1, OPT_OUT},
    {"--columns", 0, 1, OPT_COLUMNS},
    {"--method", 0, 1, OPT_METHOD},
    {"--order", 0, 1, OPT_ORDER},
    {"--select", 0, 1, OPT_SELECT},
    {"--edf", 0, 1, OPT_EDF},
    {"--p", 0, 1, OPT_P},
    {"--gcv-gamma", 0, 1, OPT_GCV_GAMMA},
    {"--cutoff", 0, 1, OPT_CUTOFF},
    {"--filter-order", 0, 1, OPT_FILTER_ORDER},
    {"--window", 0, 1, OPT_WINDOW},
    {"--degree", 0, 1, OPT_DEGREE},
    {"--sigma-deg", 0, 1, OPT_SIGMA_DEG},
    {"--sigma", 0, 1, OPT_SIGMA},
    {"--calibration", 0, 1, OPT_CALIBRATION},
    {"--sd", 0, 1, OPT_SD},
    {"--monte-carlo", 0, 1, OPT_MONTE_CARLO},
    {"--seed", 0, 1, OPT_SEED},
    {"--sd-columns", 0, 1, OPT_SD_COLUMNS},
    {"--rho", 0, 1, OPT_RHO},
    {"--max-gap", 0, 1, OPT_MAX_GAP},
    {NULL, 0, 0, 0}};

/* Options that only one method takes, remembered so that resolve_options
 * can refuse them for another (a window given to the spline would
 * otherwise be silently ignored). */
static void note_method_option(smooth_args *a, int id, const char *opt) {
  switch (id) {
  case OPT_ORDER:
  case OPT_EDF:
  case OPT_P: a->method_opt[SMOOTH_SPLINE] = opt; break;
  case OPT_CUTOFF:
  case OPT_FILTER_ORDER: a->method_opt[SMOOTH_BUTTERWORTH] = opt; break;
  case OPT_WINDOW:
  case OPT_DEGREE: a->method_opt[SMOOTH_SAVGOL] = opt; break;
  case OPT_SELECT:
  case OPT_GCV_GAMMA: a->fit_opt = opt; break;
  case OPT_RHO: a->method_opt[SMOOTH_SPLINE] = opt; break;
  default: break;
  }
}

/* One option (with its value) or the input path. */
static int parse_one(smooth_args *a, int id, const char *o, const char *v) {
  smooth_opts *so = &a->o;
  note_method_option(a, id, o);
  switch (id) {
  case OPT_OUT: a->out = v; return KIP_OK;
  case OPT_COLUMNS: a->columns = v; return KIP_OK;
  case OPT_METHOD: return parse_method(v, so);
  case OPT_ORDER: return parse_order(v, so);
  case OPT_SELECT: return parse_select(v, a);
  case OPT_EDF:
    so->select = SMOOTH_SELECT_EDF;
    a->select_set = 1;
    return kip_cli_positive(o, v, &so->edf);
  case OPT_P: return parse_p(v, a);
  case OPT_GCV_GAMMA: return parse_gamma(v, so);
  case OPT_CUTOFF: return kip_cli_positive(o, v, &so->cutoff_hz);
  case OPT_FILTER_ORDER: return kip_cli_int(o, v, 2, 8, &so->filter_order);
  case OPT_WINDOW: return kip_cli_int(o, v, 3, 100001, &so->window);
  case OPT_DEGREE: return kip_cli_int(o, v, 2, 6, &so->degree);
  case OPT_SIGMA_DEG:
  case OPT_SIGMA: return parse_sigma(o, v, a);
  case OPT_CALIBRATION: return parse_calibration(v, a);
  case OPT_SD: return parse_sd(v, so);
  case OPT_MONTE_CARLO: return kip_cli_int(o, v, 2, 100000, &a->mc);
  case OPT_SEED: return parse_seed(v, a);
  case OPT_SD_COLUMNS: return parse_sd_columns(v, a);
  case OPT_RHO: return parse_rho(v, a);
  case OPT_MAX_GAP: return parse_max_gap(v, a);
  case KIP_CLI_OPERAND:
    if (a->in)
      return kip_error(KIP_EUSAGE, "more than one input: '%s' and '%s'", a->in,
                       v);
    a->in = v;
    return KIP_OK;
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

/* Consistency of the options with each other, and the selection rule each
 * method ends up with. */
static int resolve_options(smooth_args *a) {
  smooth_opts *o = &a->o;
  for (int m = 0; m < 3; m++)
    if (a->method_opt[m] && (int)o->method != m)
      return kip_error(KIP_EUSAGE, "%s is an option of --method %s, not %s",
                       a->method_opt[m], smooth_method_name((smooth_method)m),
                       smooth_method_name(o->method));
  if (a->fit_opt && o->method == SMOOTH_SAVGOL)
    return kip_error(KIP_EUSAGE,
                     "%s is an option of --method spline and "
                     "butterworth, not savgol",
                     a->fit_opt);
  if (a->sigma_in_deg)
    o->sigma *= M_PI / 180.0;
  /* spline and butterworth choose their parameter alike: by the known
   * sigma if one is given, by robust GCV otherwise */
  if (!a->select_set)
    o->select = o->sigma > 0.0 ? SMOOTH_SELECT_SIGMA : SMOOTH_SELECT_GCV;
  if (o->method != SMOOTH_SAVGOL && o->select == SMOOTH_SELECT_SIGMA &&
      !(o->sigma > 0.0) && !a->calibration)
    return kip_error(KIP_EUSAGE, "--select sigma needs --sigma-deg, "
                                 "--sigma or --calibration");
  if (o->method == SMOOTH_BUTTERWORTH && o->select == SMOOTH_SELECT_SIGMA &&
      a->calibration)
    return kip_error(KIP_EUSAGE, "--select sigma with --calibration: the "
                                 "claimed sd chooses by sigma for --method "
                                 "spline only");
  if (o->method == SMOOTH_SPLINE && o->select == SMOOTH_SELECT_RESIDUAL)
    return kip_error(KIP_EUSAGE, "--select residual (Winter's residual "
                                 "analysis) is for --method butterworth");
  if (o->method == SMOOTH_BUTTERWORTH && o->cutoff_hz > 0.0) {
    if (a->select_set)
      return kip_error(KIP_EUSAGE, "give --cutoff or --select, not both");
    o->select = SMOOTH_SELECT_GIVEN;
  }
  if (o->method == SMOOTH_SAVGOL) {
    o->select = SMOOTH_SELECT_GIVEN;
    if (o->window % 2 == 0 || o->window < o->degree + 2)
      return kip_error(KIP_EUSAGE,
                       "--window %d: must be odd and at least degree + 2 = "
                       "%d",
                       o->window, o->degree + 2);
  }
  if (o->sd == SMOOTH_SD_BAYES && !smooth_has_bayes(o->method))
    return kip_error(KIP_EUSAGE, "--sd bayes: only for --method spline or "
                                 "butterworth (savgol has no posterior sd)");
  if (o->method == SMOOTH_BUTTERWORTH && o->filter_order % 2)
    return kip_error(KIP_EUSAGE, "--filter-order %d: must be even",
                     o->filter_order);
  return KIP_OK;
}

static int parse_args(smooth_args *a, int argc, char **argv) {
  memset(a, 0, sizeof *a);
  smooth_opts_default(&a->o);
  a->seed = 1;
  a->max_gap_s = SMOOTH_MAX_GAP_S;
  kip_cli c;
  kip_cli_init(&c, PROG, options, usage, argc, argv, 1);
  for (int id; (id = kip_cli_next(&c)) != KIP_CLI_END;) {
    int st = parse_one(a, id, c.opt, c.value);
    if (st)
      return st;
  }
  if (!a->in)
    return kip_error(KIP_EUSAGE, "no input series (try '" PROG " --help')");
  if (!a->out)
    return kip_error(KIP_EUSAGE, "no output: -o OUT.sto is required");
  return resolve_options(a);
}

/* ---- the rod calibration ------------------------------------------------ */

/* kip-digitize calibrate's INI: [digitize] angle_sd (rad, the RMS of
 * measured minus known rod angles) is required, in (0, pi); angle_sd_deg,
 * when there, must say the same in degrees; repeat_sd_deg and bias_deg are
 * recorded in the header; any other key is an error, as in every kipup
 * INI.  Errors name the file (and line). */
static int read_calibration(smooth_args *a) {
  const char *path = a->calibration;
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  double sd = NAN, deg = NAN;
  a->calib_repeat_deg = a->calib_bias_deg = NAN;
  const kip_ini_entry *e = kip_ini_find(&ini, "digitize.angle_sd");
  if (!e)
    st = kip_error(KIP_EINPUT,
                   "%s: no angle sd: missing key 'angle_sd' in section "
                   "[digitize] (the INI kip-digitize calibrate -o writes)",
                   path);
  if (!st)
    st = kip_ini_double(&ini, "digitize.angle_sd", &sd);
  if (!st && !(sd > 0.0 && sd < M_PI))
    st = kip_error(KIP_EINPUT,
                   "%s:%d: digitize.angle_sd = %g: want an angle sd in "
                   "radians, > 0 and < pi",
                   path, e->line, sd);
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.angle_sd_deg", &deg);
  if (!st && !isnan(deg) &&
      fabs(deg - sd * 180.0 / M_PI) > 1e-4 * fabs(sd * 180.0 / M_PI)) {
    const kip_ini_entry *d = kip_ini_find(&ini, "digitize.angle_sd_deg");
    st = kip_error(KIP_EINPUT,
                   "%s:%d: digitize.angle_sd_deg = %g disagrees with "
                   "angle_sd = %g rad (%g deg)",
                   path, d->line, deg, sd, sd * 180.0 / M_PI);
  }
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.repeat_sd_deg",
                            &a->calib_repeat_deg);
  if (!st)
    st = kip_ini_double_opt(&ini, "digitize.bias_deg", &a->calib_bias_deg);
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  if (!st)
    a->calib_sd = sd;
  return st;
}

/* The columns --calibration gives a sigma: angles, named as the .sto
 * reader's degree conversion names them. */
static int is_angle_column(const char *name) {
  return strncmp(name, "phi", 3) == 0 || strncmp(name, "theta", 5) == 0 ||
         strncmp(name, "psi", 3) == 0;
}

/* ---- columns --------------------------------------------------------------
 */

/* The column X of which name is the sd, X_sd (X_mc_sd, kip-smooth's own
 * Monte Carlo sd, is not a claim); -1 if name is no sd column, -2 if it is
 * one whose X is missing. */
/* The column X of which name is X followed by suffix: -1 if name does not
 * end in suffix (or is suffix alone), -2 if it does but X is missing. */
static int stem_column(const kip_sto *in, const char *name,
                       const char *suffix) {
  size_t len = strlen(name), ls = strlen(suffix);
  if (len <= ls || strcmp(name + len - ls, suffix) != 0)
    return -1;
  char stem[256];
  if (len - ls >= sizeof stem)
    return -2;
  memcpy(stem, name, len - ls);
  stem[len - ls] = '\0';
  int c = kip_sto_col(in, stem);
  return c > 0 ? c : -2;
}

static int sd_column_stem(const kip_sto *in, const char *name) {
  if (stem_column(in, name, "_mc_sd") != -1)
    return -1;
  return stem_column(in, name, "_sd");
}

/* Every sd column must stand beside its value: an X_sd without X is a
 * series misread or misnamed (docs/formats.md §4.4). */
static int check_sd_columns(const smooth_args *a, const kip_sto *in) {
  if (a->ignore_sd_columns)
    return KIP_OK;
  for (size_t j = 1; j < in->ncols; j++)
    if (sd_column_stem(in, in->colnames[j]) == -2)
      return kip_error(KIP_EINPUT,
                       "%s: column '%s' has no column '%.*s' beside it: an "
                       "sd needs its value (or give --sd-columns ignore)",
                       a->in, in->colnames[j],
                       (int)(strlen(in->colnames[j]) - 3), in->colnames[j]);
  return KIP_OK;
}

/* The claimed sd column of column col, or -1. */
static int claim_column(const smooth_args *a, const kip_sto *in, int col) {
  if (a->ignore_sd_columns)
    return -1;
  char name[300];
  snprintf(name, sizeof name, "%s_sd", in->colnames[col]);
  return kip_sto_col(in, name);
}

/* kip-digitize's quality columns of an angle X (docs/formats.md §4.2):
 * X_px, X_resid, X_reason, with X a column of the input.  Counts, pixels
 * and reason codes are no motion: smoothing them gave a take's default
 * output 13 series of nonsense (rates of a reason code) beside its three
 * angles. */
static int quality_column(const kip_sto *in, const char *name) {
  static const char *const suffix[] = {"_px", "_resid", "_reason"};
  for (size_t k = 0; k < sizeof suffix / sizeof suffix[0]; k++)
    if (stem_column(in, name, suffix[k]) > 0)
      return 1;
  return 0;
}

/* Indices of the columns to smooth, validated against the series: by
 * default every data column but the claimed sd columns, which go with
 * their values, and kip-digitize's quality columns. */
static int pick_columns(const smooth_args *a, const kip_sto *in, int *cols,
                        int *ncols) {
  *ncols = 0;
  if (!a->columns) {
    for (size_t j = 1; j < in->ncols && *ncols < MAX_COLS; j++)
      if ((a->ignore_sd_columns || sd_column_stem(in, in->colnames[j]) < 0) &&
          !quality_column(in, in->colnames[j]))
        cols[(*ncols)++] = (int)j;
    if (*ncols == 0)
      return kip_error(KIP_EINPUT, "%s: no data column besides time", a->in);
    return KIP_OK;
  }
  char buf[4096];
  if (strlen(a->columns) >= sizeof buf)
    return kip_error(KIP_EUSAGE, "--columns: list too long");
  strcpy(buf, a->columns);
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok;
       tok = strtok_r(NULL, ",", &save)) {
    if (strcmp(tok, "time") == 0)
      return kip_error(KIP_EUSAGE, "--columns: time is not a data column");
    int c = kip_sto_col(in, tok);
    if (c < 0)
      return kip_error(KIP_EINPUT, "%s: no column '%s' (asked by --columns)",
                       a->in, tok);
    for (int k = 0; k < *ncols; k++)
      if (cols[k] == c)
        return kip_error(KIP_EUSAGE, "--columns: '%s' given twice", tok);
    if (*ncols == MAX_COLS)
      return kip_error(KIP_EUSAGE, "--columns: more than %d", MAX_COLS);
    cols[(*ncols)++] = c;
  }
  if (*ncols == 0)
    return kip_error(KIP_EUSAGE, "--columns: empty list");
  return KIP_OK;
}

static const char *const col_suffix[6] = {"",        "_sd",   "_dot",
                                          "_dot_sd", "_ddot", "_ddot_sd"};
static const char *const mc_suffix[3] = {"_mc_sd", "_dot_mc_sd", "_ddot_mc_sd"};

/* ---- header ---------------------------------------------------------------
 */

typedef struct {
  smooth_fit fit;
  double *mc_sd[3];
  double mc_ratio[3];
  int from_calibration; /* its claim is floored by the calibration */
  int claim_col;        /* its X_sd column, or -1 */
  int gaps_left;        /* gaps longer than --max-gap, left nan */
  size_t samples_left;  /* the samples in them */
  double longest_left;  /* s: the longest such gap */
} column_result;

/* A per-column fact: written once if every column agrees, else per
 * column (docs/formats.md §4.4: look up X.key, then key). */
static int set_per_column(kip_sto *s, const kip_sto *in, const int *cols,
                          int nc, const char *key, char vals[][64]) {
  int same = 1;
  for (int k = 1; k < nc; k++)
    same &= strcmp(vals[k], vals[0]) == 0;
  if (same)
    return kip_sto_set_meta(s, key, "%s", vals[0]);
  for (int k = 0; k < nc; k++) {
    char name[300];
    snprintf(name, sizeof name, "%s.%s", in->colnames[cols[k]], key);
    int st = kip_sto_set_meta(s, name, "%s", vals[k]);
    if (st)
      return st;
  }
  return KIP_OK;
}

/* What the sd columns hold, why, and the alternative (smooth.h). */
static const char *sd_text_bayes(smooth_method m) {
  return m == SMOOTH_SPLINE
             ? "bayes (Wahba 1983): measurement error plus the smoothing "
               "bias it implies; sigma * sqrt(e^T (B^T B + p Omega)^-1 e), "
               "the posterior sd of the spline's prior, which covers the "
               "truth at the nominal rate on average over the curve "
               "(Nychka 1988)"
             : "bayes (Wahba 1983, for the Wiener filter): measurement "
               "error plus the smoothing bias it implies; sigma * "
               "sqrt(diag(L S L^T)) for the value operator S and the "
               "differences L, the posterior sd of the signal prior "
               "(spectrum sigma^2 (fc'/f)^2N, prewarped, fc' the one-pass "
               "cutoff) whose Wiener filter the "
               "zero-lag Butterworth is";
}

static const char *const sd_text_operator =
    "operator: sigma * norm of the linear operator's row, sigma * "
    "sqrt(diag(L L^T)): measurement error alone, not the smoothing bias";

static int record_sd(kip_sto *s, const smooth_opts *o) {
  smooth_sd k = smooth_sd_resolve(o);
  int has = smooth_has_bayes(o->method);
  int st = kip_sto_set_meta(s, "sd", "%s",
                            k == SMOOTH_SD_BAYES ? sd_text_bayes(o->method)
                                                 : sd_text_operator);
  if (!st && k == SMOOTH_SD_BAYES)
    st = kip_sto_set_meta(
        s, "rate_sd_floor",
        "(f_c/f_N) h^2/6 |x'''|, h the spacing to the nearer measured sample "
        "(in a bridged gap half its span), x''' the fitted acceleration's "
        "slope, f_c/f_N "
        "the smoothing's cutoff over the Nyquist frequency 1/(2h), at most "
        "1: a rate taken from neighbouring samples is not known better than "
        "a central difference's truncation error, and the rate sd is raised "
        "to it where the posterior sd is smaller; at the edge of a run of "
        "measured samples (beside a gap, at the ends) to (f_c/f_N) h/2 "
        "|x''|, a one-sided difference's, if that is more "
        "(X.rate_sd_floored= samples; smooth/smooth.h says why)");
  if (!st && k == SMOOTH_SD_BAYES)
    st = kip_sto_set_meta(s, "sd_alternative",
                          "%s (--sd operator; sd_operator_ratio = its RMS "
                          "over the reported sd, value,rate,acceleration)",
                          sd_text_operator);
  else if (!st && has)
    st = kip_sto_set_meta(s, "sd_alternative",
                          "%s (the default; sd_bayes_ratio = its RMS over "
                          "the reported sd, value,rate,acceleration)",
                          sd_text_bayes(o->method));
  else if (!st)
    st = kip_sto_set_meta(s, "sd_alternative",
                          "none: Savitzky-Golay is not a posterior mean and "
                          "has no bayes sd; the operator sd leaves its bias "
                          "out, which stays small only for short windows "
                          "(the default 7 samples is honest on the kip-up)");
  return st;
}

static int record_method(kip_sto *s, const smooth_args *a) {
  const smooth_opts *o = &a->o;
  int st = kip_sto_set_meta(s, "method", "%s", smooth_method_name(o->method));
  if (st)
    return st;
  switch (o->method) {
  case SMOOTH_SPLINE:
    if (!st)
      st = kip_sto_set_meta(s, "order", "%s", o->m == 3 ? "quintic" : "cubic");
    if (!st)
      st = kip_sto_set_meta(s, "half_order", "%d", o->m);
    if (!st)
      st = kip_sto_set_meta(s, "p_unit", "s^%d", 2 * o->m - 1);
    if (!st)
      st = kip_sto_set_meta(s, "criterion",
                            "sum (y-s)^2 + p int (s^(%d))^2 dt; natural "
                            "spline, knots at the samples (Woltring 1986)",
                            o->m);
    if (!st && o->select == SMOOTH_SELECT_EDF)
      st = kip_sto_set_meta(s, "edf_target", "%.6g", o->edf);
    if (!st && o->select == SMOOTH_SELECT_GCV)
      st = kip_sto_set_meta(s, "gcv_gamma",
                            "%g (robust GCV, Lukas 2006; 1 = plain GCV)",
                            o->gcv_gamma);
    break;
  case SMOOTH_BUTTERWORTH:
    st = kip_sto_set_meta(s, "filter_order", "%d", o->filter_order);
    if (!st)
      st = kip_sto_set_meta(s, "zero_lag_order", "%d", 2 * o->filter_order);
    if (!st)
      st = kip_sto_set_meta(s, "differences", "central, second order");
    if (!st && o->select == SMOOTH_SELECT_GCV)
      st = kip_sto_set_meta(s, "gcv_gamma",
                            "%g (robust GCV, Lukas 2006; 1 = plain GCV)",
                            o->gcv_gamma);
    break;
  case SMOOTH_SAVGOL:
    st = kip_sto_set_meta(s, "window", "%d", o->window);
    if (!st)
      st = kip_sto_set_meta(s, "degree", "%d", o->degree);
    break;
  }
  if (!st)
    st = record_sd(s, o);
  return st;
}

/* RMS over the samples of the sd not reported divided by that of the
 * reported one, for quantity d (a summary of how much the bias adds). */
static double sd_alt_ratio(const smooth_fit *f, int d) {
  const double *alt =
      f->sd_kind == SMOOTH_SD_BAYES ? f->var_op[d] : f->var_bayes[d];
  double num = 0.0, den = 0.0;
  for (size_t i = 0; i < f->n; i++) {
    num += alt[i];
    den += f->var[d][i];
  }
  return den > 0.0 ? sqrt(num / den) : NAN;
}

static int record_results(kip_sto *s, const kip_sto *in, const int *cols,
                          int nc, const column_result *res,
                          const smooth_args *a) {
  char(*v)[64] = calloc((size_t)nc, sizeof *v);
  if (!v)
    return kip_error(KIP_ESYSTEM, "out of memory");
  int st = KIP_OK;
#define PER_COLUMN(key, ...)                                                   \
  do {                                                                         \
    for (int k = 0; k < nc; k++) {                                             \
      const smooth_fit *f = &res[k].fit;                                       \
      (void)f;                                                                 \
      snprintf(v[k], 64, __VA_ARGS__);                                         \
    }                                                                          \
    if (!st)                                                                   \
      st = set_per_column(s, in, cols, nc, key, v);                            \
  } while (0)
  smooth_method m = a->o.method;
  if (m == SMOOTH_SPLINE)
    PER_COLUMN("p", "%.6g", f->param);
  if (m != SMOOTH_SAVGOL)
    PER_COLUMN("cutoff_hz", "%.4g", f->cutoff_hz);
  PER_COLUMN("chosen_by", "%s", smooth_select_name(f->chosen_by));
  int searched = m != SMOOTH_SAVGOL && (a->o.select == SMOOTH_SELECT_GCV ||
                                        a->o.select == SMOOTH_SELECT_SIGMA);
  if (m == SMOOTH_SPLINE)
    PER_COLUMN("at_bound", "%s",
               f->at_bound < 0   ? "lower (interpolating)"
               : f->at_bound > 0 ? "upper (polynomial)"
                                 : "no");
  if (m == SMOOTH_BUTTERWORTH && searched)
    PER_COLUMN("at_bound", "%s",
               f->at_bound < 0   ? "upper cutoff (nearly interpolating)"
               : f->at_bound > 0 ? "lower cutoff (heaviest smoothing)"
                                 : "no");
  /* the criterion's name: gcv or mse, per column when --calibration
   * leaves some columns without a sigma */
  int mixed = 0;
  for (int k = 1; k < nc; k++)
    mixed |= res[k].fit.chosen_by != res[0].fit.chosen_by;
  if (searched && !mixed)
    PER_COLUMN(res[0].fit.chosen_by == SMOOTH_SELECT_GCV ? "gcv" : "mse",
               "%.6g", f->score);
  for (int k = 0; searched && mixed && !st && k < nc; k++) {
    char name[300];
    snprintf(name, sizeof name, "%s.%s", in->colnames[cols[k]],
             res[k].fit.chosen_by == SMOOTH_SELECT_GCV ? "gcv" : "mse");
    st = kip_sto_set_meta(s, name, "%.6g", res[k].fit.score);
  }
  PER_COLUMN("samples_fitted", "%zu", f->nvalid);
  PER_COLUMN("edf", "%.4f", f->edf);
  PER_COLUMN("residual_rms", "%.6g", f->residual_rms);
  int any_claim = 0;
  for (int k = 0; k < nc; k++)
    any_claim |= res[k].fit.claimed;
  if (any_claim) {
    PER_COLUMN("sigma", f->claimed ? "claim x sd_scale" : "%.6g", f->sigma);
  } else {
    PER_COLUMN("sigma", "%.6g", f->sigma);
  }
  PER_COLUMN("sigma_from", "%s",
             f->claimed        ? "claim"
             : !f->sigma_given ? "residual"
                               : "given");
  if (any_claim) {
    char col[64];
    PER_COLUMN(
        "sd_claim", "%s",
        !f->claimed ? "none"
        : res[k].claim_col < 0
            ? "calibration"
            : (snprintf(col, sizeof col, "%.40s%s",
                        in->colnames[res[k].claim_col],
                        res[k].from_calibration ? ",calibration floor" : ""),
               col));
    PER_COLUMN("sd_floored", "%d", f->claimed ? f->floored : 0);
    PER_COLUMN("sigma_hat", f->claimed ? "%.4g" : "none", f->sigma_hat);
    PER_COLUMN("sd_scale", f->claimed ? "%.4g" : "none", f->sigma);
    PER_COLUMN("rho", f->claimed ? "%.3f" : "none", f->rho);
    PER_COLUMN("rho_from", "%s",
               !f->claimed          ? "none"
               : m != SMOOTH_SPLINE ? "not modelled"
               : f->chosen_by == SMOOTH_SELECT_REML && isnan(a->o.rho)
                   ? "reml"
                   : "given");
    PER_COLUMN("sigma0",
               f->claimed && f->chosen_by == SMOOTH_SELECT_REML ? "%.4g"
                                                                : "none",
               f->sigma0);
    PER_COLUMN("sigma0_from", "%s",
               !(f->claimed && f->chosen_by == SMOOTH_SELECT_REML) ? "none"
               : f->check_by_gcv                                   ? "gcv"
                                                                   : "reml");
    PER_COLUMN("widened", f->claimed ? "%zu samples by up to %.3g" : "none",
               f->widened, f->widen_max);
  }
  if (res[0].fit.sd_kind == SMOOTH_SD_BAYES)
    PER_COLUMN("rate_sd_floored", "%zu", f->rate_floored);
  if (smooth_has_bayes(m))
    PER_COLUMN(res[0].fit.sd_kind == SMOOTH_SD_BAYES ? "sd_operator_ratio"
                                                     : "sd_bayes_ratio",
               "%.3f,%.3f,%.3f", sd_alt_ratio(f, 0), sd_alt_ratio(f, 1),
               sd_alt_ratio(f, 2));
  if (a->mc)
    PER_COLUMN("mc_sd_ratio", "%.3f,%.3f,%.3f", res[k].mc_ratio[0],
               res[k].mc_ratio[1], res[k].mc_ratio[2]);
#undef PER_COLUMN
  free(v);
  int any_estimated = 0;
  for (int k = 0; k < nc; k++)
    any_estimated |= !res[k].fit.sigma_given;
  if (!st && any_estimated)
    st = kip_sto_set_meta(s, "sigma_estimate",
                          "RSS / (n - 2 tr S + tr S^T S) of each column");
  int any_claim2 = 0;
  for (int k = 0; k < nc; k++)
    any_claim2 |= res[k].fit.claimed;
  if (!st && any_claim2)
    st = kip_sto_set_meta(
        s, "sd_check",
        "the claimed sd (sd_claim: an X_sd column, floored by "
        "--calibration, or the calibration itself) weights the fit; "
        "sigma_hat = the residuals over the claim (spline: REML's "
        "Q/(n-m); others: weighted RSS/(n - 2 tr S + tr S^T S)); the sd "
        "columns are the claim times sd_scale = max(1, sigma_hat), never "
        "narrowed; widened: samples whose window of %g effective samples "
        "showed a mean squared standardized residual above %g, their claim "
        "widened by its square root and the fit made again (at most %d "
        "passes); spline: errors AR(1) with lag-one correlation rho "
        "(rho_from: reml,sigma=claim when sigma0, the residuals over a "
        "white claim, is within 3 standard errors of 1 or below; reml,sigma "
        "free otherwise), and the posterior sd carries it",
        SMOOTH_WIDEN_DOF, SMOOTH_WIDEN_RATIO, SMOOTH_WIDEN_PASSES);
  if (!st && a->mc) {
    st = kip_sto_set_meta(s, "mc_replicates", "%d", a->mc);
    if (!st)
      st = kip_sto_set_meta(s, "mc_seed", "%lu", a->seed);
    if (!st)
      st = kip_sto_set_meta(s, "mc_sd_ratio_is",
                            "value,rate,acceleration: RMS replicate sd / "
                            "RMS operator sd (the replicates spread by "
                            "measurement error alone)");
  }
  return st;
}

/* The gap limit, and the gaps each column left (only where it left any). */
static int record_gaps(kip_sto *s, const kip_sto *in, const int *cols, int nc,
                       const column_result *res, const smooth_args *a) {
  int st = kip_sto_set_meta(
      s, "max_gap_s",
      "%g (a run of missing samples whose valid neighbours lie further "
      "apart is left as a gap: value, rate, acceleration and their sd nan "
      "there; 0: every gap bridged)",
      a->max_gap_s);
  for (int k = 0; !st && k < nc; k++) {
    if (!res[k].gaps_left)
      continue;
    char key[300];
    snprintf(key, sizeof key, "%s.gaps_left", in->colnames[cols[k]]);
    st = kip_sto_set_meta(s, key, "%d (%zu samples; the longest %.4g s)",
                          res[k].gaps_left, res[k].samples_left,
                          res[k].longest_left);
  }
  return st;
}

/* The quality columns the default left out, so that a reader looking for
 * them knows where they went. */
static int record_not_smoothed(kip_sto *s, const kip_sto *in) {
  char buf[2048] = "";
  size_t len = 0;
  for (size_t j = 1; j < in->ncols; j++)
    if (quality_column(in, in->colnames[j]) && len + 64 < sizeof buf)
      len += (size_t)snprintf(buf + len, sizeof buf - len, "%s%s",
                              len ? "," : "", in->colnames[j]);
  if (!len)
    return KIP_OK;
  return kip_sto_set_meta(s, "not_smoothed",
                          "%s (kip-digitize's quality columns: counts, "
                          "pixels and reason codes, not motion; --columns "
                          "smooths them)",
                          buf);
}

static int build_header(kip_sto *s, const kip_sto *in, const int *cols, int nc,
                        const column_result *res, const smooth_args *a,
                        int argc, char **argv) {
  int st = kip_sto_set_meta(s, "source", "%s", a->in);
  if (!st)
    st = kip_sto_set_meta(s, "source_name", "%s", in->name);
  if (!st)
    st = kip_sto_set_meta(s, "program", PROG " " KIP_VERSION);
  if (!st)
    st = kip_sto_set_meta(s, "command", "%s", kip_cli_command_line(argc, argv));
  if (!st && a->sigma_text)
    st = kip_sto_set_meta(s, a->sigma_in_deg ? "sigma_deg" : "sigma_given",
                          "%s", a->sigma_text);
  if (!st && a->calibration)
    st = kip_sto_set_meta(s, "calibration", "%s", a->calibration);
  if (!st && a->calibration) {
    char extra[160] = "";
    if (!isnan(a->calib_repeat_deg))
      snprintf(extra, sizeof extra, "; repeat_sd_deg %.6g",
               a->calib_repeat_deg);
    if (!isnan(a->calib_bias_deg))
      snprintf(extra + strlen(extra), sizeof extra - strlen(extra),
               "; bias_deg %.6g", a->calib_bias_deg);
    st = kip_sto_set_meta(s, "calibration_angle_sd",
                          "%.6g rad (%.6g deg), kip-digitize calibrate's "
                          "angle_sd: the sigma of the angle columns "
                          "(phi*, theta*, psi*)%s",
                          a->calib_sd, a->calib_sd * 180.0 / M_PI, extra);
  }
  if (!st && !a->columns)
    st = record_not_smoothed(s, in);
  if (!st)
    st = record_gaps(s, in, cols, nc, res, a);
  if (!st)
    st = record_method(s, a);
  if (!st)
    st = record_results(s, in, cols, nc, res, a);
  for (size_t k = 0; !st && k < in->nmeta; k++) {
    char key[300];
    snprintf(key, sizeof key, "in.%s", in->meta_keys[k]);
    st = kip_sto_set_meta(s, key, "%s", in->meta_vals[k]);
  }
  return st;
}

/* ---- output ---------------------------------------------------------------
 */

/* Column k's samples in gaps longer than max_gap: nan in the output.  A
 * gap is a run of nan inputs; its span, the time between the valid samples
 * either side of it (at either end of the series: twice the time to the
 * nearest valid sample, so that a sample is kept within max_gap / 2 of the
 * data there). */
static void nan_sample(column_result *r, size_t i) {
  for (int d = 0; d < 3; d++) {
    r->fit.val[d][i] = r->fit.sd[d][i] = NAN;
    if (r->mc_sd[d])
      r->mc_sd[d][i] = NAN;
  }
  r->samples_left++;
}

static void leave_long_gaps(const smooth_args *a, const kip_sto *in, int col,
                            const double *t, column_result *r) {
  size_t n = in->nrows, i = 0;
  if (!(a->max_gap_s > 0))
    return;
  while (i < n) {
    if (!isnan(kip_sto_at(in, i, (size_t)col))) {
      i++;
      continue;
    }
    size_t j = i;
    while (j < n && isnan(kip_sto_at(in, j, (size_t)col)))
      j++;
    int has_lo = i > 0, has_hi = j < n;
    double lo = has_lo ? t[i - 1] : NAN, hi = has_hi ? t[j] : NAN;
    int cut = 0;
    for (size_t q = i; q < j; q++) {
      double span = has_lo && has_hi ? hi - lo
                    : has_lo         ? 2 * (t[q] - lo)
                    : has_hi         ? 2 * (hi - t[q])
                                     : INFINITY;
      if (span > a->max_gap_s) {
        nan_sample(r, q);
        cut = 1;
      }
    }
    if (cut) {
      /* its length: from the data either side, or to the series' end */
      r->gaps_left++;
      r->longest_left = fmax(r->longest_left,
                             (has_hi ? hi : t[j - 1]) - (has_lo ? lo : t[i]));
    }
    i = j;
  }
}

/* A sample or two of data alone between gaps left as gaps (or between
 * one and the series' end) are left with them: the spline bends through
 * them with nothing beside to say how the angle moved there, so their
 * rates are the spline's guess.  On the 32 frames/s bench take with the
 * shutter open 0.9 (tests/bench_coverage.sh, k32b) one psi measured alone
 * 0.13 degrees off the truth, between gaps of 0.16 and 0.12 s, took the
 * take's psi rate error from 19.5 to 51 % of its RMS rate. */
enum { MIN_RUN = 3 };

/* The gaps left in r, counted again and their longest (as
 * leave_long_gaps counts them) after islands joined some. */
static void count_left(size_t n, const double *t, column_result *r) {
  r->gaps_left = 0;
  r->longest_left = 0;
  for (size_t i = 0; i < n;) {
    if (!isnan(r->fit.val[0][i])) {
      i++;
      continue;
    }
    size_t j = i;
    while (j < n && isnan(r->fit.val[0][j]))
      j++;
    r->gaps_left++;
    r->longest_left = fmax(r->longest_left, (j < n ? t[j] : t[j - 1]) -
                                                (i > 0 ? t[i - 1] : t[i]));
    i = j;
  }
}

static void leave_islands(const kip_sto *in, int col, const double *t,
                          column_result *r) {
  size_t n = in->nrows;
  int joined = 0;
  for (size_t i = 0; i < n && r->gaps_left;) {
    if (isnan(r->fit.val[0][i])) {
      i++;
      continue;
    }
    size_t j = i;
    int measured = 0;
    for (; j < n && !isnan(r->fit.val[0][j]); j++)
      measured += !isnan(kip_sto_at(in, j, (size_t)col));
    /* a gap left beside it: the samples before i and from j are left */
    if ((i > 0 || j < n) && measured < MIN_RUN) {
      for (size_t q = i; q < j; q++)
        nan_sample(r, q);
      joined = 1;
    }
    i = j;
  }
  if (joined)
    count_left(n, t, r);
}

static void leave_gaps(const smooth_args *a, const kip_sto *in, const int *cols,
                       int nc, const double *t, column_result *res) {
  for (int k = 0; k < nc; k++) {
    leave_long_gaps(a, in, cols[k], t, &res[k]);
    leave_islands(in, cols[k], t, &res[k]);
    if (res[k].gaps_left)
      kip_progress(PROG ": %s: '%s': %d gap%s longer than %g s left as "
                        "gaps (%zu samples, the longest %.3g s; --max-gap)",
                   a->in, in->colnames[cols[k]], res[k].gaps_left,
                   res[k].gaps_left > 1 ? "s" : "", a->max_gap_s,
                   res[k].samples_left, res[k].longest_left);
  }
}

static int make_output(kip_sto *s, const char *path, const kip_sto *in,
                       const int *cols, int nc, const column_result *res,
                       int with_mc) {
  size_t per = with_mc ? 9 : 6, ncol = 1 + per * (size_t)nc;
  char **names = calloc(ncol, sizeof *names);
  double *row = malloc(ncol * sizeof *row);
  int st = KIP_OK;
  if (!names || !row || !(names[0] = strdup("time")))
    st = kip_error(KIP_ESYSTEM, "out of memory");
  for (int k = 0; !st && k < nc; k++)
    for (size_t q = 0; q < per; q++) {
      const char *suf = q < 6 ? col_suffix[q] : mc_suffix[q - 6];
      size_t len = strlen(in->colnames[cols[k]]) + strlen(suf) + 1;
      char *nm = malloc(len);
      if (!nm) {
        st = kip_error(KIP_ESYSTEM, "out of memory");
        break;
      }
      snprintf(nm, len, "%s%s", in->colnames[cols[k]], suf);
      names[1 + (size_t)k * per + q] = nm;
    }
  /* X_dot of one column must not collide with a smoothed column X_dot. */
  for (size_t a = 1; !st && a < ncol; a++)
    for (size_t b = a + 1; !st && b < ncol; b++)
      if (strcmp(names[a], names[b]) == 0)
        st = kip_error(KIP_EINPUT,
                       "%s: output column '%s' would appear twice (the "
                       "input has it already): choose the columns with "
                       "--columns",
                       path, names[a]);
  if (!st)
    st = kip_sto_init(s, "smoothed", ncol, (const char *const *)names);
  for (size_t i = 0; !st && i < in->nrows; i++) {
    row[0] = kip_sto_at(in, i, 0);
    for (int k = 0; k < nc; k++) {
      const smooth_fit *f = &res[k].fit;
      double *r = row + 1 + (size_t)k * per;
      for (int d = 0; d < 3; d++) {
        r[2 * d] = f->val[d][i];
        r[2 * d + 1] = f->sd[d][i];
        if (with_mc)
          r[6 + d] = res[k].mc_sd[d][i];
      }
    }
    st = kip_sto_append_row(s, row);
  }
  for (size_t j = 0; names && j < ncol; j++)
    free(names[j]);
  free(names);
  free(row);
  return st;
}

/* ---- main -----------------------------------------------------------------
 */

/* The options for one column.  A column with a claim (its X_sd, or for
 * an angle the calibration) is chosen by REML for the spline unless a rule
 * was given, by GCV for Butterworth; --calibration floors an angle's claim
 * and gives any other column no sigma. */
static int column_opts(const smooth_args *a, const char *name, int claimed,
                       smooth_opts *o, int *from_calibration) {
  *o = a->o;
  *from_calibration = 0;
  int angle = a->calibration && is_angle_column(name);
  if (angle) {
    o->sd_floor = a->calib_sd;
    *from_calibration = 1;
  }
  if (claimed || angle) {
    if (o->sigma > 0.0)
      return kip_error(KIP_EUSAGE,
                       "column '%s' has a claimed sd (its %s_sd column): "
                       "--sigma would override it; give --sd-columns "
                       "ignore to smooth with a common sigma",
                       name, name);
    if (!a->select_set && o->method == SMOOTH_SPLINE)
      o->select = SMOOTH_SELECT_REML;
    return KIP_OK;
  }
  if (a->calibration) {
    o->sigma = NAN;
    if (o->select == SMOOTH_SELECT_SIGMA && o->method != SMOOTH_SAVGOL) {
      if (a->select_set)
        return kip_error(KIP_EUSAGE,
                         "column '%s' is not an angle (phi*, theta*, psi*): "
                         "--calibration gives it no sigma, and --select "
                         "sigma needs one (choose the columns with "
                         "--columns)",
                         name);
      o->select = SMOOTH_SELECT_GCV;
    }
  }
  return KIP_OK;
}

/* The claimed sd of column col where its value is measured: positive and
 * finite, else refused naming the row and both columns. */
static int read_claim(const smooth_args *a, const kip_sto *in, int col, int csd,
                      const double *y, double *ysd) {
  for (size_t i = 0; i < in->nrows; i++) {
    ysd[i] = kip_sto_at(in, i, (size_t)csd);
    if (!isnan(y[i]) && !(ysd[i] > 0.0 && isfinite(ysd[i])))
      return kip_error(KIP_EINPUT,
                       "%s: row %zu (t = %.4f s): column '%s' is %g where "
                       "'%s' is measured: an sd must be positive",
                       a->in, i + 1, kip_sto_at(in, i, 0), in->colnames[csd],
                       ysd[i], in->colnames[col]);
  }
  return KIP_OK;
}

/* A calibration whose angle sd exceeds the column's own spread (the sd of
 * its measured values) is another take's, or in other units: refused. */
static int check_calibration_spread(const smooth_args *a, const kip_sto *in,
                                    int col, const double *y) {
  double s1 = 0.0, s2 = 0.0, n = 0.0;
  for (size_t i = 0; i < in->nrows; i++)
    if (!isnan(y[i])) {
      s1 += y[i];
      s2 += y[i] * y[i];
      n++;
    }
  double spread = n > 1 ? sqrt(fmax(0.0, (s2 - s1 * s1 / n) / (n - 1))) : 0.0;
  if (a->calib_sd > spread)
    return kip_error(KIP_EINPUT,
                     "%s: angle_sd = %g rad is larger than the spread of "
                     "column '%s' of %s (its sd %g rad): the calibration of "
                     "another take, or of other units?",
                     a->calibration, a->calib_sd, in->colnames[col], a->in,
                     spread);
  return KIP_OK;
}

static int smooth_one(const smooth_args *a, const kip_sto *in, int col,
                      double *t, double *y, double *ysd, column_result *r) {
  const size_t n = in->nrows;
  for (size_t i = 0; i < n; i++)
    y[i] = kip_sto_at(in, i, (size_t)col);
  int csd = claim_column(a, in, col);
  r->claim_col = csd;
  smooth_opts o;
  int st =
      column_opts(a, in->colnames[col], csd >= 0, &o, &r->from_calibration);
  if (st)
    return st;
  if (csd >= 0 && (st = read_claim(a, in, col, csd, y, ysd)))
    return st;
  if (r->from_calibration && (st = check_calibration_spread(a, in, col, y)))
    return st;
  const double *claim = csd >= 0 ? ysd : NULL;
  st = smooth_fit_alloc(&r->fit, n);
  if (!st)
    st = smooth_column_claimed(&o, t, y, claim, n, &r->fit);
  if (!st && a->mc) {
    for (int d = 0; d < 3 && !st; d++)
      if (!(r->mc_sd[d] = calloc(n, sizeof(double))))
        st = kip_error(KIP_ESYSTEM, "out of memory");
    if (!st)
      st = smooth_monte_carlo_claimed(&o, t, y, claim, n, &r->fit, a->mc,
                                      a->seed, r->mc_sd, r->mc_ratio);
  }
  if (st && st != KIP_ESYSTEM) {
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", kip_error_message());
    st = kip_error(st == KIP_EUSAGE ? KIP_EUSAGE : KIP_EINPUT,
                   "%s: column '%s': %s", a->in, in->colnames[col], msg);
  }
  return st;
}

/* ---- the columns, on every CPU ---------------------------------------------
 * The columns are smoothed independently, so they are shared among up to
 * one thread per CPU, each thread taking the next column not yet taken
 * when it is done with one: three 2000-sample columns in two threads take
 * two columns' time instead of three, and where another program holds
 * one of the CPUs the thread that has the other takes the third column
 * instead of waiting for a half-speed one (a fixed column k to thread k
 * mod nthreads made two threads slower than one then).  Each column's
 * result depends on its own data alone, so the output is the same bytes
 * for any number of threads and any order.  kip_error's message is one
 * buffer for the process: a failing column is smoothed again on the main
 * thread, the first in column order, so that the message is that
 * column's and the same on every run. */
#define SMOOTH_MAX_THREADS 8

typedef struct {
  const smooth_args *a;
  const kip_sto *in;
  const int *cols;
  int nc;
  atomic_int *next; /* the next column to take, shared */
  const double *t;
  column_result *res;
  int *status; /* per column */
} column_work;

static void *smooth_columns_worker(void *vp) {
  column_work *w = vp;
  const size_t n = w->in->nrows + 1;
  double *y = malloc(n * sizeof *y), *ysd = malloc(n * sizeof *ysd);
  for (int k; (k = atomic_fetch_add(w->next, 1)) < w->nc;)
    w->status[k] = y && ysd ? smooth_one(w->a, w->in, w->cols[k],
                                         (double *)w->t, y, ysd, &w->res[k])
                            : KIP_ESYSTEM;
  free(y);
  free(ysd);
  return NULL;
}

/* Tasks runnable on the machine now besides this one, from the fourth
 * field of /proc/loadavg ("running/total"), or -1 where it cannot be read
 * (not Linux). */
static int smooth_others_running(void) {
  FILE *fp = fopen("/proc/loadavg", "r");
  if (!fp)
    return -1;
  double l1, l5, l15;
  int running = 0, total = 0;
  int got = fscanf(fp, "%lf %lf %lf %d/%d", &l1, &l5, &l15, &running, &total);
  fclose(fp);
  return got == 5 && running >= 1 ? running - 1 : -1;
}

/* One thread per CPU that nobody else is running on: a second thread
 * helps only where it gets a CPU of its own.  Where another program keeps
 * a CPU busy the scheduler shares the machine by session (autogroup), so
 * two threads of this one take turns on the one CPU's share it gets, at
 * a cost: on two CPUs, one busy, two threads ran the bench's series
 * slower than one (more page faults, the other program's turns on both
 * CPUs; tests/bench_smooth.sh). */
static int smooth_threads(int nc) {
  long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  int nt = cpus > 0 ? (int)cpus : 1;
  int others = smooth_others_running();
  if (others > 0)
    nt = nt > others ? nt - others : 1;
  if (nt > SMOOTH_MAX_THREADS)
    nt = SMOOTH_MAX_THREADS;
  return nt < nc ? nt : nc > 0 ? nc : 1; /* the main thread at least */
}

static int smooth_columns(const smooth_args *a, const kip_sto *in,
                          const int *cols, int nc, int nt, double *t, double *y,
                          double *ysd, column_result *res) {
  int *status = calloc((size_t)nc, sizeof *status);
  if (!status)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int k = 0; k < nc; k++)
    kip_progress(PROG ": %s: smoothing '%s' (%zu samples, %s)", a->in,
                 in->colnames[cols[k]], in->nrows,
                 smooth_method_name(a->o.method));
  column_work w[SMOOTH_MAX_THREADS];
  pthread_t tid[SMOOTH_MAX_THREADS];
  int started[SMOOTH_MAX_THREADS] = {0};
  atomic_int next = 0;
  for (int i = 0; i < nt; i++) {
    w[i] = (column_work){a, in, cols, nc, &next, t, res, status};
    /* the first share on this thread, the others on their own */
    if (i > 0)
      started[i] = !pthread_create(&tid[i], NULL, smooth_columns_worker, &w[i]);
  }
  for (int i = 1; i < nt; i++)
    if (!started[i]) /* no thread to be had: the main one does its share */
      smooth_columns_worker(&w[i]);
  smooth_columns_worker(&w[0]);
  for (int i = 1; i < nt; i++)
    if (started[i])
      pthread_join(tid[i], NULL);
  int st = KIP_OK;
  for (int k = 0; k < nc && !st; k++)
    if (status[k]) {
      smooth_fit_free(&res[k].fit);
      for (int d = 0; d < 3; d++) {
        free(res[k].mc_sd[d]);
        res[k].mc_sd[d] = NULL;
      }
      st = smooth_one(a, in, cols[k], t, y, ysd, &res[k]);
      if (!st) /* it failed in a thread only: out of memory there */
        st = kip_error(KIP_ESYSTEM, "out of memory");
    }
  free(status);
  return st;
}

/* Fresh memory is slow to touch on some machines: on a virtual machine
 * whose page tables are shadowed a page fault costs microseconds, and
 * on the bench's series (tests/bench_smooth.sh) faulting in the heap was
 * a sizeable share of the run.  madvise(MADV_POPULATE_WRITE) maps the
 * heap the run is about to use in one call, at about half that cost a page;
 * the block is freed at once and the run's arrays are carved from it
 * (main keeps the heap untrimmed, and the threads in it).  The size is
 * the run's own arrays, counted in doubles a sample (SMOOTH_HEAP_*),
 * under a cap; where the kernel has no MADV_POPULATE_WRITE (before Linux
 * 5.14) the call fails and nothing is lost. */
#define SMOOTH_HEAP_PER_COLUMN 23 /* results 17, output 6 */
#define SMOOTH_HEAP_SHARED 28     /* the knots' tables, the output's time */
#define SMOOTH_HEAP_PER_THREAD 42 /* a spline's bands and work arrays */
#define SMOOTH_HEAP_MAX ((size_t)64 << 20)
static void smooth_prefault_heap(size_t n, int ncols, int nthreads) {
#ifdef MADV_POPULATE_WRITE
  size_t per = SMOOTH_HEAP_PER_COLUMN * (size_t)ncols + SMOOTH_HEAP_SHARED +
               SMOOTH_HEAP_PER_THREAD * (size_t)nthreads;
  size_t bytes = n * per * sizeof(double);
  long page = sysconf(_SC_PAGESIZE);
  if (bytes > SMOOTH_HEAP_MAX || page <= 0)
    return;
  char *p = malloc(bytes);
  if (!p)
    return;
  uintptr_t a = ((uintptr_t)p + (uintptr_t)page - 1) & ~((uintptr_t)page - 1);
  uintptr_t e = ((uintptr_t)p + bytes) & ~((uintptr_t)page - 1);
  if (e > a)
    (void)madvise((void *)a, e - a, MADV_POPULATE_WRITE);
  free(p);
#else
  (void)n;
  (void)ncols;
  (void)nthreads;
#endif
}

static int run(const smooth_args *a, int argc, char **argv) {
  kip_sto in, out = {0};
  int st = kip_sto_read(a->in, &in);
  if (st)
    return st;
  int cols[MAX_COLS], nc = 0;
  column_result *res = NULL;
  double *t = malloc((in.nrows + 1) * sizeof *t);
  double *y = malloc((in.nrows + 1) * sizeof *y);
  double *ysd = malloc((in.nrows + 1) * sizeof *ysd);
  if (!t || !y || !ysd)
    st = kip_error(KIP_ESYSTEM, "out of memory");
  if (!st)
    st = check_sd_columns(a, &in);
  if (!st)
    st = pick_columns(a, &in, cols, &nc);
  if (!st && in.nrows == 0)
    st = kip_error(KIP_EINPUT, "%s: no data rows", a->in);
  if (!st && !(res = calloc((size_t)nc, sizeof *res)))
    st = kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t i = 0; !st && i < in.nrows; i++)
    t[i] = kip_sto_at(&in, i, 0);
  const int nt = st ? 1 : smooth_threads(nc);
  if (!st && a->o.method == SMOOTH_SPLINE && !a->mc)
    smooth_prefault_heap(in.nrows, nc, nt);
  if (!st)
    st = smooth_columns(a, &in, cols, nc, nt, t, y, ysd, res);
  if (!st)
    leave_gaps(a, &in, cols, nc, t, res);
  if (!st)
    st = make_output(&out, a->in, &in, cols, nc, res, a->mc > 0);
  if (!st)
    st = build_header(&out, &in, cols, nc, res, a, argc, argv);
  if (!st)
    st = kip_sto_write(a->out, &out);
  if (!st)
    kip_progress(PROG ": wrote %s", a->out);
  for (int k = 0; res && k < nc; k++) {
    smooth_fit_free(&res[k].fit);
    for (int d = 0; d < 3; d++)
      free(res[k].mc_sd[d]);
  }
  free(res);
  free(t);
  free(y);
  free(ysd);
  kip_sto_free(&out);
  kip_sto_free(&in);
  smooth_spline_memo_release();
  return st;
}

int main(int argc, char **argv) {
  /* The band matrices of a long series are large enough for glibc to map
   * each from the kernel and unmap it on free, so that every column (and
   * every fit's scratch) starts on fresh, zeroed pages; kept on the heap
   * they are reused instead (on a long series the faults were a fifth of
   * the run). */
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 128 << 20);
  /* one heap for the threads too: the one smooth_prefault_heap maps */
  mallopt(M_ARENA_MAX, 1);
  smooth_args a;
  int st = parse_args(&a, argc, argv);
  if (!st && a.calibration)
    st = read_calibration(&a);
  if (!st)
    st = run(&a, argc, argv);
  if (st)
    kip_die(PROG, st);
  return 0;
}
