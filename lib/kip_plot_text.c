/* kip_plot_text: kip_plot's text, set by Pango (pangocairo) so that labels
 * can carry symbols, sub- and superscripts as markup; measured with the
 * font's metrics unhinted, so a PDF, a PNG and a recording surface lay a
 * page out the same way. */
#include "kip_plot.h"
#include "kip_plot_rec.h"

#include <math.h>
#include <pango/pangocairo.h>
#include <string.h>

#define FONT "DejaVu Sans"
/* DejaVu Sans's cap height, of the em: the box text is anchored by
 * vertically, so a row of labels shares its baseline whatever glyphs
 * (descenders, a minus sign) each has. */
#define CAP_HEIGHT 0.729

/* ---- typesetting ---------------------------------------------------------
 * The figures' texts are written as the files and the study name things,
 * in ASCII: "theta (deg)", "+-1 sd", "t_f", "u1", "deg/s^2", "kg m^2",
 * ">=".  They are set here in the symbols a reader expects (θ (°), ±1 sd,
 * t_f with its subscript, u₁, °/s², kg·m², ≥), word by word, so that every
 * label reads the same way without each figure spelling it out, and the text
 * log (kip_plot_log_text) keeps the words as written, for a reader's search and
 * the tests.  A word is a run of letters, digits and '_': "theta_sd", a
 * column's name, stays as it is. */
typedef struct {
  const char *word, *set;
} typeset_word;
static const typeset_word typeset_words[] = {
    {"phi", "φ"},
    {"theta", "θ"},
    {"psi", "ψ"},
    {"lambda", "λ"},
    {"lambda1", "λ<sub>1</sub>"},
    {"lambda2", "λ<sub>2</sub>"},
    {"t_f", "t<sub>f</sub>"},
    {"u1", "u<sub>1</sub>"},
    {"u2", "u<sub>2</sub>"},
    {"x1", "x<sub>1</sub>"},
    {"x2", "x<sub>2</sub>"},
    {"deg", "°"},
};

static int word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
         (c >= '0' && c <= '9') || c == '_';
}

/* One run of character data (no tags), typeset onto out. */
static void typeset_run(GString *out, const char *s, size_t n) {
  size_t i = 0;
  while (i < n) {
    if (s[i] == '+' && i + 1 < n && s[i + 1] == '-') {
      g_string_append(out, "±");
      i += 2;
      continue;
    }
    if (s[i] == '>' && i + 1 < n && s[i + 1] == '=') {
      g_string_append(out, "≥");
      i += 2;
      continue;
    }
    if (n - i >= 5 && !strncmp(s + i, "&lt;=", 5)) { /* "<=", escaped */
      g_string_append(out, "≤");
      i += 5;
      continue;
    }
    if (s[i] == '^' && i + 1 < n && (s[i + 1] == '2' || s[i + 1] == '3') &&
        !(i + 2 < n && word_char(s[i + 2]))) {
      g_string_append(out, s[i + 1] == '2' ? "²" : "³");
      i += 2;
      continue;
    }
    if (!word_char(s[i])) {
      g_string_append_c(out, s[i++]);
      continue;
    }
    size_t j = i;
    while (j < n && word_char(s[j]))
      j++;
    const char *set = NULL;
    for (size_t k = 0; k < sizeof typeset_words / sizeof *typeset_words; k++)
      if (strlen(typeset_words[k].word) == j - i &&
          !strncmp(s + i, typeset_words[k].word, j - i))
        set = typeset_words[k].set;
    if (set && !strcmp(set, "°") && out->len > 0 &&
        out->str[out->len - 1] == ' ' && out->len > 1 &&
        out->str[out->len - 2] >= '0' && out->str[out->len - 2] <= '9')
      g_string_truncate(out, out->len - 1); /* "0.12 deg": "0.12°" */
    if (set)
      g_string_append(out, set);
    else
      g_string_append_len(out, s + i, (gssize)(j - i));
    i = j;
  }
}

/* The text typeset (g_free it): markup's tags copied, its character data
 * typeset; text that is not markup escaped first. */
char *kip_plot_typeset(const char *text) {
  char *esc = NULL;
  if (!pango_parse_markup(text, -1, 0, NULL, NULL, NULL, NULL))
    text = esc = g_markup_escape_text(text, -1);
  GString *out = g_string_sized_new(strlen(text) + 16);
  const char *p = text;
  while (*p) {
    if (!strncmp(p, "<tt>", 4)) { /* verbatim: a command line, a path */
      const char *q = strstr(p, "</tt>");
      size_t len = q ? (size_t)(q - p) + 5 : strlen(p);
      g_string_append_len(out, p, (gssize)len);
      p += len;
      continue;
    }
    if (*p == '<') {
      const char *q = strchr(p, '>');
      size_t len = q ? (size_t)(q - p) + 1 : strlen(p);
      g_string_append_len(out, p, (gssize)len);
      p += len;
      continue;
    }
    const char *q = strchr(p, '<');
    size_t len = q ? (size_t)(q - p) : strlen(p);
    typeset_run(out, p, len);
    p += len;
  }
  g_free(esc);
  /* "kg m²" (from "kg m^2"): the product's dot */
  g_string_replace(out, "kg m²", "kg·m²", 0);
  return g_string_free(out, FALSE);
}

/* Text, typeset, that is valid Pango markup is set as markup; text whose
 * typesetting broke it (it cannot: escaped first) as it is. */
static void set_content(PangoLayout *l, const char *source) {
  PangoAttrList *attrs = NULL;
  char *plain = NULL, *text = kip_plot_typeset(source);
  if (pango_parse_markup(text, -1, 0, &attrs, &plain, NULL, NULL)) {
    pango_layout_set_text(l, plain, -1);
    pango_layout_set_attributes(l, attrs);
    pango_attr_list_unref(attrs);
    g_free(plain);
  } else {
    pango_layout_set_text(l, source, -1);
  }
  g_free(text);
}

static PangoLayout *make_layout(cairo_t *cr, const char *text, double size,
                                int bold) {
  PangoLayout *l = pango_cairo_create_layout(cr);
  cairo_font_options_t *fo = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_hint_style(fo, CAIRO_HINT_STYLE_NONE);
  pango_cairo_context_set_font_options(pango_layout_get_context(l), fo);
  cairo_font_options_destroy(fo);
  pango_layout_context_changed(l);
  PangoFontDescription *fd = pango_font_description_from_string(FONT);
  pango_font_description_set_absolute_size(fd, size * PANGO_SCALE);
  pango_font_description_set_weight(fd, bold ? PANGO_WEIGHT_BOLD
                                             : PANGO_WEIGHT_NORMAL);
  pango_layout_set_font_description(l, fd);
  pango_font_description_free(fd);
  set_content(l, text);
  return l;
}

char *kip_plot_plain(const char *text) {
  char *plain = NULL;
  if (text && pango_parse_markup(text, -1, 0, NULL, &plain, NULL, NULL))
    return plain;
  return g_strdup(text ? text : "");
}

double kip_text_verbatim(cairo_t *cr, double x, double y, double w, double size,
                         const char *text) {
  char *esc = g_markup_escape_text(text, -1);
  char *tt = g_strconcat("<tt>", esc, "</tt>", NULL);
  double h = kip_text_block(cr, x, y, w, size, 0, tt);
  g_free(tt);
  g_free(esc);
  return h;
}

void kip_plot_plain_free(char *plain) {
  g_free(plain);
}

double kip_plot_text_width(cairo_t *cr, const char *text, double size,
                           int bold) {
  PangoLayout *l = make_layout(cr, text, size, bold);
  PangoRectangle logical;
  pango_layout_get_extents(l, NULL, &logical);
  g_object_unref(l);
  return (double)logical.width / PANGO_SCALE;
}

kip_plot_rect kip_plot_text_at(cairo_t *cr, double x, double y, double axf,
                               double ayf, const char *text, double size,
                               int bold, int draw) {
  PangoLayout *l = make_layout(cr, text, size, bold);
  PangoRectangle ink;
  pango_layout_get_extents(l, &ink, NULL);
  double baseline = (double)pango_layout_get_baseline(l) / PANGO_SCALE;
  double ix = (double)ink.x / PANGO_SCALE, iy = (double)ink.y / PANGO_SCALE;
  double iw = (double)ink.width / PANGO_SCALE;
  double ih = (double)ink.height / PANGO_SCALE;
  /* The layout's origin: ink's left at x - axf * width, the cap box's top
   * at y - (1 - ayf) * cap height. */
  double ox = x - axf * iw - ix;
  double oy = y + ayf * CAP_HEIGHT * size - baseline;
  if (draw) {
    cairo_move_to(cr, ox, oy);
    pango_cairo_show_layout(cr, l);
    cairo_new_path(cr);
  }
  g_object_unref(l);
  return (kip_plot_rect){ox + ix, oy + iy, ox + ix + iw, oy + iy + ih};
}

/* The block's lines, each set at its own baseline lh apart (the height a
 * caller lays a page out by), the widest line's width in *widest. */
static int block_lines(cairo_t *cr, PangoLayout *l, double x, double y0,
                       double lh, double *widest) {
  int n = pango_layout_get_line_count(l);
  *widest = 0;
  /* A trailing newline adds no empty line. */
  if (n > 1 && pango_layout_get_line_readonly(l, n - 1)->length == 0)
    n--;
  for (int i = 0; i < n; i++) {
    PangoLayoutLine *line = pango_layout_get_line_readonly(l, i);
    PangoRectangle logical;
    pango_layout_line_get_extents(line, NULL, &logical);
    *widest = fmax(*widest, (double)logical.width / PANGO_SCALE);
    cairo_move_to(cr, x, y0 + i * lh);
    pango_cairo_show_layout_line(cr, line);
    cairo_new_path(cr);
  }
  return n;
}

int kip_plot_text_lines(cairo_t *cr, double x, double y, double w, double size,
                        int bold, const char *text, double *widest) {
  *widest = 0;
  if (!*text)
    return 0;
  PangoLayout *l = make_layout(cr, text, size, bold);
  pango_layout_set_width(l, (int)(w * PANGO_SCALE));
  pango_layout_set_wrap(l, PANGO_WRAP_WORD_CHAR);
  int n = block_lines(cr, l, x, y + size, 1.3 * size, widest);
  g_object_unref(l);
  return n;
}

/* Only Pango's font map is let go: cairo's static data and fontconfig's
 * caches stay, reachable from their globals (which neither LeakSanitizer
 * nor valgrind's definite-leak check counts).  Resetting them here raced
 * with what Pango still held of its fonts: cairo's assertion
 * "hash_table->live_entries == 0" aborted kip-report summary in 1 of 4
 * runs of tests/cli/study.sh side by side. */
void kip_plot_release(void) {
  pango_cairo_font_map_set_default(NULL);
}
