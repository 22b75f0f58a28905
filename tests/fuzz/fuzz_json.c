/* Fuzz target: the strict JSON reader (lib/kip_json.c: jansson under
 * kipup's flags and guards), from memory.  An accepted document is a
 * well-formed tree (finite real numbers, strings without NUL bytes, objects
 * without duplicate keys, nesting within jansson's limit), came from text
 * without a NUL byte, and reads back equal from its own dump at full
 * precision. */
#include "fuzz.h"

#include "kip_json.h"

#include <math.h>

/* depth: of the containers around v. */
static void json_check(const json_t *v, int depth) {
  if (json_is_object(v) || json_is_array(v))
    kip_fuzz_require(depth < JSON_PARSER_MAX_DEPTH, "nesting limit");
  const char *key;
  json_t *m;
  size_t k;
  switch (json_typeof(v)) {
  case JSON_INTEGER: kip_fuzz_require(0, "numbers are reals"); break;
  case JSON_REAL:
    kip_fuzz_require(isfinite(json_real_value(v)), "finite");
    break;
  case JSON_STRING:
    kip_fuzz_require(strlen(json_string_value(v)) == json_string_length(v),
                     "no NUL in a string");
    break;
  case JSON_OBJECT:
    json_object_foreach((json_t *)v, key, m) {
      kip_fuzz_require(json_object_get(v, key) == m, "unique member names");
      json_check(m, depth + 1);
    }
    break;
  case JSON_ARRAY: json_array_foreach(v, k, m) json_check(m, depth + 1); break;
  default: break;
  }
}

KIP_FUZZ_TARGET(json) {
  const char *name = "fuzz.json";
  json_t *root;
  int st = kip_json_parse((const char *)data, size, name, &root);
  if (st) {
    kip_fuzz_refusal(st, name);
    kip_fuzz_require(root == NULL, "refusal frees all");
    return 0;
  }
  kip_fuzz_require(!memchr(data, '\0', size), "no NUL byte in the text");
  json_check(root, 0);
  char *dump = json_dumps(root, JSON_ENCODE_ANY | JSON_REAL_PRECISION(17));
  kip_fuzz_require(dump != NULL, "dump");
  json_t *again;
  kip_fuzz_require(kip_json_parse(dump, strlen(dump), name, &again) == KIP_OK,
                   "its dump reads back");
  kip_fuzz_require(json_equal(root, again), "and equal");
  json_decref(again);
  free(dump);
  json_decref(root);
  return 0;
}
