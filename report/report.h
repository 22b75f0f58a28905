/* kip-report: the figures of the study, each drawn from the pipeline's own
 * files (never recomputed differently here), on PDF pages and as PNGs. */
#ifndef REPORT_H
#define REPORT_H

#include "kip_plot.h"
#include "kip_sto.h"

#include <cairo.h>
#include <stdio.h>

#define PAGE_W 612.0 /* pt, US letter */
#define PAGE_H 792.0

/* What the take is (provenance.c): decided from its files, not a flag. */
typedef struct report_provenance {
  int synthetic;    /* it came with a truth file: kip-synth rendered it */
  char video[512];  /* the take's video, from the manifest ("": none) */
  char source[512]; /* the motion it was rendered from (truth's source=) */
} report_provenance;

/* Where a figure's inputs are: all paths, resolved from the options. */
typedef struct report_inputs {
  const char *dir;               /* the demo's output directory */
  char swing_validate[512];      /* the simulated swing's validation */
  char swing_film_validate[512]; /* the swing's take, digitized, validated */
  char swing_angles[512];        /* its digitized angles */
  char kipup_validate[512];
  char kipup_restarts[512];
  char kipup_motion[512];
  char limits[512];
  char quasi_example[3][512]; /* t_f = 2.25, 2.05, 2.005 */
  char subject[512];
  char mintime[4][512]; /* per report_mintime_methods */
  char history[4][512];
  char sd_example[512]; /* Figure 12: sd2 on the example */
  char sd_example_history[512];
  char guess_solution[512]; /* Figures 13, 14: report_guess_method's */
  char guess_initial[512];
  char guess_feasible[512];
  /* The film (Figure 5, the overlay sample, the table of errors). */
  char take[512];          /* kip-ingest's manifest */
  char angles[512];        /* kip-digitize */
  char overlay_png[512];   /* kip-digitize --overlay-png */
  char smoothed[512];      /* kip-smooth */
  char film_validate[512]; /* kip-validate on the smoothed film */
  char rods_calib[512];    /* kip-digitize calibrate */
  char truth[512];         /* "": beside the take's video, if any */
  char stop_study[512];    /* scripts/stop-study.sh's table */
  char film_torques[512];  /* kip-validate torques on the smoothed film */
  char table1[512];        /* the boundary values (data/table1.ini) */
  char thesis_ini[512];    /* the thesis's numbers, with their pages */
  report_provenance prov;
  /* --take-only: a figure whose input file does not exist is left out
   * (and named on the notes page) instead of stopping the report. */
  int skip_missing;
} report_inputs;

/* The minimum-time solutions the report shows, the first one the primary
 * (drawn solid, used for the stick figures). */
extern const char *const report_mintime_methods[];
extern const int report_nmintime;
/* The method whose starting guess and first feasible iterate Figures 13
 * and 14 show (steepest descent keeps them; the direct method has none). */
extern const char *const report_guess_method;

/* Numbers of the table of errors that the title page repeats. */
typedef struct report_headline {
  char video[256], timing_video[256]; /* the take, the clip that timed it */
  double fps, fps_sd;                 /* frames/s, from the take */
  double rods_sd_deg;                 /* the rods' angle sd */
  double truth_rms_deg[3]; /* digitized - truth, phi theta psi (NaN: none) */
  int valid, frames;       /* frames with all three angles, of all */
  double film_rms_deg;     /* the film's validation, all segments */
  double film_seg_rms_deg[8];
  int film_nseg;
} report_headline;

/* The table of errors per stage: rows of text, drawn as a table. */
enum { REPORT_TABLE_ROWS = 40 };
typedef struct report_table {
  int nrows;
  char cell[REPORT_TABLE_ROWS][4][160]; /* stage, measure, value, source */
  report_headline head;
} report_table;

/* The data a figure needs, loaded before anything is drawn so that a
 * missing or malformed input stops the report before it is written. */
typedef struct figure_data {
  kip_sto sto[16];
  int nsto;
  char title[200];    /* "": the figure's own title */
  char caption[8192]; /* what to see; the inputs go in `inputs` */
  /* The files and commands the figure was drawn from, for the appendix
   * page (report_add_input); the caption says what to see, not how. */
  char inputs[4096];
  char label[4][160];     /* what the data are, for legends (provenance.c) */
  double l1, l2, l3;      /* link lengths for stick figures (m) */
  double stop[4];         /* joint stops, KIP_STOP_* order (rad; inf: none) */
  double stop_k;          /* their springs' stiffness (N m/rad) */
  cairo_surface_t *image; /* a picture to place (the overlay sample) */
  report_table *table;    /* the table of errors */
  int skipped;            /* --take-only: not made; why says why */
  char why[1024];
} figure_data;

typedef struct figure {
  const char *id; /* e.g. "fig07", also the PNG name */
  const char *title;
  /* Load inputs into d (error naming the file); KIP_OK or a status. */
  int (*load)(const report_inputs *in, figure_data *d);
  /* Draw into the plot area (x, y, w, h) of the page; KIP_OK, or
   * KIP_ESYSTEM when the columns it draws find no memory. */
  int (*draw)(cairo_t *cr, const figure_data *d, double x, double y, double w,
              double h);
} figure;

/* The optimizer's figures (figures_opt.c): 15 Formulation 2's controls, 16
 * Formulation 3's over it, the certified solutions (beyond the thesis), 17
 * the angles against the joint stops, the stick figures, convergence and
 * the stop-torque study. */
int load_fig15(const report_inputs *in, figure_data *d);
int draw_fig15(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
int load_fig16(const report_inputs *in, figure_data *d);
int draw_fig16(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
int load_fig_beyond(const report_inputs *in, figure_data *d);
int draw_fig_beyond(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h);
int load_fig_angles(const report_inputs *in, figure_data *d);
int draw_fig_angles(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h);
int load_fig_sticks(const report_inputs *in, figure_data *d);
int draw_fig_sticks(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h);
int load_fig_convergence(const report_inputs *in, figure_data *d);
int load_fig_stops(const report_inputs *in, figure_data *d);
int draw_fig_stops(cairo_t *cr, const figure_data *d, double x, double y,
                   double w, double h);
int draw_fig_convergence(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h);
/* The two control panels (u1, u2 in ft-lb) of n solutions s[k] labelled
 * label[k] in palette colour colour[k] (NULL: k).  One solution: its
 * limits along the trajectory edge a pale band, the admissible range.
 * Several: each one's limits as thin lines, the last solution drawn thin
 * on top of the others' wide pale strokes, so that where they coincide
 * both show.  The time axis is labelled under the second panel when
 * time_label.  KIP_OK or KIP_ESYSTEM (out of memory). */
int report_draw_controls(cairo_t *cr, const kip_sto *s, int n,
                         const char *const *label, const int *colour, double x,
                         double y, double w, double h, int time_label);

/* Steepest descent's figures (figures_sd.c): 12 the example problem, 13
 * the starting guess, 14 a non-optimal control meeting the conditions. */
int load_fig12(const report_inputs *in, figure_data *d);
int draw_fig12(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
int load_fig13(const report_inputs *in, figure_data *d);
int load_fig14(const report_inputs *in, figure_data *d);
int draw_fig_guess(cairo_t *cr, const figure_data *d, double x, double y,
                   double w, double h);

/* The film's figures (figures_film.c): Figure 5 and the overlay sample. */
int load_fig05(const report_inputs *in, figure_data *d);
int draw_fig05(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
int load_fig_overlay(const report_inputs *in, figure_data *d);
int draw_fig_overlay(cairo_t *cr, const figure_data *d, double x, double y,
                     double w, double h);

/* Figures 6 and 7 (figures_validation.c): the model against the
 * digitized swing and kip-up, with the simulation's validation below. */
int load_fig06(const report_inputs *in, figure_data *d);
int draw_fig06(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
int load_fig07(const report_inputs *in, figure_data *d);
int draw_fig07(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h);
/* Their simulation's validation k (Figure 7: 0 restarted, 1 one
 * integration), NULL when --take-only left it out. */
const kip_sto *report_phi_sim(const figure_data *d, int k);
/* kip-validate's verdict of validation s in a few words: agrees or not,
 * with the lowest segment p and its threshold (figures_validation.c). */
void report_short_verdict(const kip_sto *s, char *buf, size_t cap);
/* What a biomechanist looks for (figures_body.c): the joint torques with
 * their limits, the joints' power and the mechanical energy, the centre
 * of mass's path, a chronophotograph, the three-link model with its
 * angles, Table 1 beside each method's final state. */
int load_fig_body_torques(const report_inputs *in, figure_data *d);
int draw_fig_body_torques(cairo_t *cr, const figure_data *d, double x, double y,
                          double w, double h);
int load_fig_body_power(const report_inputs *in, figure_data *d);
int draw_fig_body_power(cairo_t *cr, const figure_data *d, double x, double y,
                        double w, double h);
int load_fig_body_com(const report_inputs *in, figure_data *d);
int draw_fig_body_com(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h);
int load_fig_body_chrono(const report_inputs *in, figure_data *d);
int draw_fig_body_chrono(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h);
int load_fig_body_table1(const report_inputs *in, figure_data *d);
int draw_fig_body_table1(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h);
int load_fig_body_model(const report_inputs *in, figure_data *d);
int draw_fig_body_model(cairo_t *cr, const figure_data *d, double x, double y,
                        double w, double h);
int load_fig_body_summary(const report_inputs *in, figure_data *d);
int draw_fig_body_summary(cairo_t *cr, const figure_data *d, double x, double y,
                          double w, double h);

/* Provenance (provenance.c).  Find the take's truth file (in->truth, or
 * beside its video) and from it whether the take is synthetic. */
void report_find_provenance(report_inputs *in);
/* "digitized from the synthetic take" or "film". */
const char *report_film_words(const report_inputs *in);
/* What the series in path is, as a label: "simulated WHAT (the synthetic
 * take's source)", "simulated WHAT", "WHAT digitized from the synthetic
 * take", "WHAT film"; from the file's own header. */
void report_series_words(const report_inputs *in, const char *path,
                         const char *what, char *buf, size_t cap);
/* The same for the series a validation was run on (its source=). */
void report_validated_words(const report_inputs *in, const kip_sto *validate,
                            const char *what, char *buf, size_t cap);
/* VIDEO.truth.sto for VIDEO.avi: where kip-synth writes the truth. */
void report_truth_beside(const char *video, char *out, size_t cap);

/* The demo's names for every input, in dir (kip_report.c). */
void report_set_inputs(report_inputs *in, const char *dir);
/* kip-report study | summary STUDY.ini ... (study.c): argv[1] is the
 * subcommand; returns main's exit status (exits on an error). */
int report_study_main(int argc, char **argv);

/* The table of errors per stage (errors_table.c). */
int load_errors_table(const report_inputs *in, figure_data *d);
int draw_errors_table(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h);

/* A load's status in --take-only mode: the figure has nothing to show
 * from this take (the message says why); it is named on the notes page. */
enum { REPORT_SKIP = 64 };

/* Whether a load's error message says a file it needs does not exist. */
int report_missing_file(const char *msg);

/* At most this many (kip-report holds a PNG temporary for each at once). */
enum { REPORT_MAX_FIGURES = 48 };
extern const figure report_figures[];
extern const int report_nfigures;

/* The columns a figure draws, freed together (figures_validation.c):
 * report_pool_col is column name of s times k, report_pool_new n fresh
 * values; either returns NULL and sets oom when there is no memory. */
enum { REPORT_POOL_MAX = 64 };
typedef struct report_pool {
  double *v[REPORT_POOL_MAX];
  int n, oom;
} report_pool;
double *report_pool_col(report_pool *p, const kip_sto *s, const char *name,
                        double k);
double *report_pool_new(report_pool *p, size_t n);
void report_pool_free(report_pool *p);

/* Read a series for a figure: errors name the file and the figure. */
int report_load_sto(figure_data *d, const char *path, const char *figure_id);
/* Column j of a series as a fresh array (caller frees), NaN-filled if the
 * column is missing; NULL when there is no memory for it. */
double *report_column(const kip_sto *s, const char *name);
/* "file (command)" for captions. */
void report_source(char *buf, size_t cap, const kip_sto *s, const char *path);
/* Append "path (made by: command)" of series s (NULL: a file that is not
 * a series, note says what) to the figure's inputs for the appendix. */
void report_add_input(figure_data *d, const kip_sto *s, const char *path,
                      const char *note);
/* src with every decimal number of more than 4 significant figures
 * rounded to 4 (a header's text quoted in a caption: the files keep 10
 * digits, a reader needs 4); words such as "stops200" are left alone. */
void report_sig4_text(char *dst, size_t cap, const char *src);
/* The loaded data of figure id, or NULL. */
const figure_data *report_data_of(const figure_data *all, const char *id);
/* A header value or "?" (for captions). */
const char *report_meta(const kip_sto *s, const char *key);
/* Series s's value of column j at time t: linear between rows, NaN
 * outside them or where a neighbour is NaN. */
double report_at_time(const kip_sto *s, int j, double t);
/* *median <- the median of column j's finite values (NaN if none);
 * KIP_ESYSTEM when there is no memory to sort them. */
int report_median_col(const kip_sto *s, int j, double *median);

#endif
