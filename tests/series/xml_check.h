/* xml_check.h — a tiny XML well-formedness checker and element walker for the tests of
 * the XDMF sidecar (so the tests do not need libxml2; xmllint is used as well when it
 * is installed).
 *
 * xml_walk() parses a whole document held in memory: prolog (<?…?>, <!DOCTYPE …>),
 * comments, start/end/empty tags with quoted attributes, character data. It checks
 * that tags nest and match, that attributes are quoted and not repeated and that there
 * is exactly one root element; for every element it calls cb(name, attrs, text) with
 * the text directly after the start tag (up to the next '<'). Returns 0 when
 * well-formed, else -1 with a message in why. Entities other than the five predefined
 * ones and numeric references are reported as errors. */
#ifndef DL_TEST_XML_CHECK_H
#define DL_TEST_XML_CHECK_H
#include <ctype.h>
#include <stdio.h>
#include <string.h>

#define XML_MAX_DEPTH 64
#define XML_MAX_ATTRS 16
#define XML_NAME_MAX 64
#define XML_VALUE_MAX 512

struct xml_attr {
  char name[XML_NAME_MAX];
  char value[XML_VALUE_MAX];
};

typedef void (*xml_element_cb)(const char *name, const struct xml_attr *attrs, int nattrs,
                               const char *text, void *user);

static int xml__name(const char **p, char *out) {
  const char *s = *p;
  size_t n = 0;
  if (!(isalpha((unsigned char)*s) || *s == '_' || *s == ':')) return -1;
  while (isalnum((unsigned char)*s) || *s == '_' || *s == ':' || *s == '-' || *s == '.') {
    if (n + 1 >= XML_NAME_MAX) return -1;
    out[n++] = *s++;
  }
  out[n] = '\0';
  *p = s;
  return 0;
}

static int xml__check_refs(const char *s, const char *end) {
  for (; s < end; s++) {
    if (*s == '<') return -1;
    if (*s != '&') continue;
    const char *semi = memchr(s, ';', (size_t)(end - s));
    if (!semi) return -1;
    size_t len = (size_t)(semi - s) - 1;
    const char *ent = s + 1;
    int ok = (len == 3 && !strncmp(ent, "amp", 3)) || (len == 2 && !strncmp(ent, "lt", 2)) ||
             (len == 2 && !strncmp(ent, "gt", 2)) || (len == 4 && !strncmp(ent, "quot", 4)) ||
             (len == 4 && !strncmp(ent, "apos", 4)) || (len >= 2 && ent[0] == '#');
    if (!ok) return -1;
    s = semi;
  }
  return 0;
}

static int xml_walk(const char *doc, xml_element_cb cb, void *user, char *why, size_t whycap) {
  char stack[XML_MAX_DEPTH][XML_NAME_MAX];
  int depth = 0, roots = 0;
  const char *p = doc;
#define XML_FAIL(...)                                                          \
  do {                                                                         \
    snprintf(why, whycap, "offset %ld: ", (long)(p - doc));                    \
    snprintf(why + strlen(why), whycap - strlen(why), __VA_ARGS__);            \
    return -1;                                                                 \
  } while (0)
  while (*p) {
    if (*p != '<') {
      const char *lt = strchr(p, '<');
      const char *end = lt ? lt : p + strlen(p);
      if (depth == 0) {
        for (const char *s = p; s < end; s++)
          if (!isspace((unsigned char)*s)) XML_FAIL("text outside the root element");
      } else if (xml__check_refs(p, end) != 0) {
        XML_FAIL("bad character data or entity");
      }
      p = end;
      continue;
    }
    if (!strncmp(p, "<?", 2)) {
      const char *e = strstr(p, "?>");
      if (!e) XML_FAIL("unterminated processing instruction");
      p = e + 2;
    } else if (!strncmp(p, "<!--", 4)) {
      const char *e = strstr(p + 4, "-->");
      if (!e) XML_FAIL("unterminated comment");
      p = e + 3;
    } else if (!strncmp(p, "<!DOCTYPE", 9)) {
      if (roots || depth) XML_FAIL("DOCTYPE after the root element");
      int br = 0;
      const char *s = p + 9;
      for (; *s && !(*s == '>' && br == 0); s++) {
        if (*s == '[') br++;
        if (*s == ']') br--;
      }
      if (!*s) XML_FAIL("unterminated DOCTYPE");
      p = s + 1;
    } else if (p[1] == '/') {
      char name[XML_NAME_MAX];
      p += 2;
      if (xml__name(&p, name) != 0) XML_FAIL("bad end-tag name");
      while (isspace((unsigned char)*p)) p++;
      if (*p != '>') XML_FAIL("end tag </%.63s> not closed by '>'", name);
      p++;
      if (depth == 0 || strcmp(stack[depth - 1], name) != 0)
        XML_FAIL("end tag </%.63s> does not match <%.63s>", name, depth ? stack[depth - 1] : "(none)");
      depth--;
    } else {
      char name[XML_NAME_MAX];
      struct xml_attr attrs[XML_MAX_ATTRS];
      int na = 0, empty = 0;
      p++;
      if (xml__name(&p, name) != 0) XML_FAIL("bad start-tag name");
      for (;;) {
        int sp = 0;
        while (isspace((unsigned char)*p)) p++, sp = 1;
        if (*p == '>') { p++; break; }
        if (p[0] == '/' && p[1] == '>') { p += 2; empty = 1; break; }
        if (!sp) XML_FAIL("<%.63s>: attributes must be separated by white space", name);
        if (na == XML_MAX_ATTRS) XML_FAIL("<%.63s>: too many attributes", name);
        if (xml__name(&p, attrs[na].name) != 0) XML_FAIL("<%.63s>: bad attribute name", name);
        for (int k = 0; k < na; k++)
          if (!strcmp(attrs[k].name, attrs[na].name))
            XML_FAIL("<%.63s>: attribute %.63s repeated", name, attrs[na].name);
        while (isspace((unsigned char)*p)) p++;
        if (*p != '=') XML_FAIL("<%.63s %.63s>: '=' expected", name, attrs[na].name);
        p++;
        while (isspace((unsigned char)*p)) p++;
        char q = *p;
        if (q != '"' && q != '\'') XML_FAIL("<%.63s %.63s>: unquoted value", name, attrs[na].name);
        const char *v = ++p, *ve = strchr(v, q);
        if (!ve || (size_t)(ve - v) >= XML_VALUE_MAX) XML_FAIL("<%.63s>: bad attribute value", name);
        if (xml__check_refs(v, ve) != 0) XML_FAIL("<%.63s>: '<' or bad entity in a value", name);
        memcpy(attrs[na].value, v, (size_t)(ve - v));
        attrs[na].value[ve - v] = '\0';
        p = ve + 1;
        na++;
      }
      if (depth == 0) {
        if (roots++) XML_FAIL("second root element <%.63s>", name);
      }
      char text[XML_VALUE_MAX] = "";
      if (!empty) {
        const char *lt = strchr(p, '<');
        size_t len = lt ? (size_t)(lt - p) : strlen(p);
        if (len >= sizeof text) len = sizeof text - 1;
        memcpy(text, p, len);
        text[len] = '\0';
        if (depth == XML_MAX_DEPTH) XML_FAIL("nesting too deep");
        snprintf(stack[depth++], XML_NAME_MAX, "%s", name);
      }
      if (cb) cb(name, attrs, na, text, user);
    }
  }
  if (depth) XML_FAIL("end of document inside <%.63s>", stack[depth - 1]);
  if (roots != 1) XML_FAIL("no root element");
  return 0;
#undef XML_FAIL
}

static const char *xml_attr_get(const struct xml_attr *a, int n, const char *name) {
  for (int k = 0; k < n; k++)
    if (!strcmp(a[k].name, name)) return a[k].value;
  return NULL;
}

#endif
