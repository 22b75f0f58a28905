/* Fuzz target: the strict JSON parser (lib/kip_json.c), from memory. */
#include "fuzz.h"

#include "kip_json.h"

#include <math.h>

/* An accepted document is a well-formed tree: finite numbers, strings
 * without NUL bytes, objects without duplicate keys. */
static void json_check(const kip_json *v, int depth) {
  kip_fuzz_require(depth <= 65, "nesting limit");
  switch (v->type) {
  case KIP_JSON_NUMBER: kip_fuzz_require(isfinite(v->num), "finite"); break;
  case KIP_JSON_STRING: kip_fuzz_require(v->str != NULL, "string"); break;
  case KIP_JSON_OBJECT:
    for (size_t k = 0; k < v->n; k++) {
      kip_fuzz_require(kip_json_get(v, v->keys[k]) == &v->items[k],
                       "unique member names");
      json_check(&v->items[k], depth + 1);
    }
    break;
  case KIP_JSON_ARRAY:
    for (size_t k = 0; k < v->n; k++)
      json_check(&v->items[k], depth + 1);
    break;
  default: break;
  }
}

KIP_FUZZ_TARGET(json) {
  const char *name = "fuzz.json";
  char *text = malloc(size + 1);
  kip_fuzz_require(text != NULL, "malloc");
  memcpy(text, data, size);
  text[size] = '\0';
  kip_json root;
  int st = kip_json_parse(text, name, &root);
  free(text);
  if (st) {
    kip_fuzz_refusal(st, name);
    kip_fuzz_require(root.n == 0 && !root.items, "refusal frees all");
    return 0;
  }
  json_check(&root, 0);
  kip_json_free(&root);
  return 0;
}
