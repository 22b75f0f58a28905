/* kip_plot_rec: how kip_plot.c feeds the layout record (kip_plot_layout.c);
 * not for figures, which read the record through kip_plot.h. */
#ifndef KIP_PLOT_REC_H
#define KIP_PLOT_REC_H

#include "kip_plot.h"

/* The layout being recorded for cr's surface, or NULL. */
kip_plot_layout *kip_plot_rec_for(cairo_t *cr);
/* The device rectangle covering the user rectangle (x, y, w, h). */
kip_plot_rect kip_plot_rec_device_rect(cairo_t *cr, double x, double y,
                                       double w, double h);
/* A panel's frame (device units) and tick steps; its index, -1 when
 * nothing is recorded. */
int kip_plot_rec_panel(cairo_t *cr, kip_plot_rect frame, double xstep,
                       double ystep);
void kip_plot_rec_legend(cairo_t *cr, int panel, kip_plot_rect box);
void kip_plot_rec_prim(cairo_t *cr, const kip_plot_prim *p);
void kip_plot_rec_text(cairo_t *cr, int panel, const char *role,
                       kip_plot_rect box, const char *text);

/* ---- text (kip_plot_text.c), through Pango ---- */
/* The plain text of markup (or the text itself when it is not markup);
 * free with kip_plot_plain_free. */
char *kip_plot_plain(const char *text);
void kip_plot_plain_free(char *plain);
/* The markup a text is drawn with: its ASCII conventions ("theta (deg)",
 * "+-", "t_f", "u1", "^2") set in symbols (kip_plot_text.c); free with
 * kip_plot_plain_free. */
char *kip_plot_typeset(const char *text);
/* The advance width of text at size (pt). */
double kip_plot_text_width(cairo_t *cr, const char *text, double size,
                           int bold);
/* Text anchored at (x, y): its ink's left at x - axf * its width, its
 * capitals' top at y - (1 - ayf) * their height (ayf 0: the baseline at
 * y, 1: the capitals' top at y, 0.5: centred).  Drawn when draw; returns
 * its ink box in user space either way. */
kip_plot_rect kip_plot_text_at(cairo_t *cr, double x, double y, double axf,
                               double ayf, const char *text, double size,
                               int bold, int draw);
/* Wrapped lines of text in width w, baselines y + size + i * 1.3 size;
 * returns how many, the widest's width in *widest. */
int kip_plot_text_lines(cairo_t *cr, double x, double y, double w, double size,
                        int bold, const char *text, double *widest);

#endif
