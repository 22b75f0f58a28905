/* kip_json: the strict JSON of take.json, read by jansson.
 *
 * jansson (Debian's libjansson) parses into its own tree (json_t), which
 * the readers use as it is: json_object_get, json_array_get,
 * json_number_value, json_string_value.  This layer reads the file, asks
 * jansson for what take.json must be (duplicate keys refused; every number
 * a finite real, so no integer overflows json_int_t; any value at the top,
 * the reader saying what it wants there), refuses the NUL bytes jansson
 * would skip after a number, and words jansson's errors as kipup does: one
 * line, "FILE:LINE:COLUMN: what" (KIP_EINPUT).  jansson itself refuses
 * trailing commas, NaN and Infinity, numbers beyond a double, text that is
 * not UTF-8, "\u0000", garbage after the value and nesting over 2048.
 *
 * jansson keeps no position per value, so a reader names a value by its
 * key and index ("FILE: \"frame_times\"[12]: ..."): kip-ingest writes
 * take.json one member per key, so they find it as well as a line would.
 *
 * The writers are kipup's own: take.json has its own layout (eight frame
 * times to a line, integers without ".0"), which jansson's dump is not. */
#ifndef KIP_JSON_H
#define KIP_JSON_H

#include <jansson.h>
#include <stddef.h>
#include <stdio.h>

/* Parse a whole file into *root (a new reference: json_decref it; NULL on
 * a refusal).  Errors: "path:line:column: what". */
int kip_json_read(const char *path, json_t **root);
/* Parse len bytes of text (name is used in messages). */
int kip_json_parse(const char *text, size_t len, const char *name,
                   json_t **root);

/* ---- writing: tiny helpers that keep the output valid ------------------ */
/* Whether s can be written as a JSON string: UTF-8 text (jansson refuses
 * anything else on reading). */
int kip_json_is_text(const char *s);
void kip_json_write_string(FILE *fp, const char *s);
/* A finite number in full precision ("null" for NaN/inf, never "nan"). */
void kip_json_write_number(FILE *fp, double x);

#endif
