/*
 * json_syntax.c: the strict JSON syntax check (see json_syntax.h).
 *
 * One pass over the bytes, no allocation, no recursion: a state machine
 * (value, key, after a value) and a bit stack that says for each open
 * container whether it is an object or an array. The reasons are static
 * strings; the position is the first byte that cannot continue a valid
 * text.
 */
#include <stdio.h>
#include <string.h>

#include "json_syntax.h"

enum expect { EXPECT_VALUE, EXPECT_KEY, EXPECT_AFTER };

struct scan {
    const unsigned char *s;
    size_t n, i;
    const char *why;
    int depth;
    unsigned char is_object[JSON_SYNTAX_MAX_DEPTH / 8 + 1];
};

static int fail(struct scan *sc, const char *why)
{
    sc->why = why;
    return -1;
}

static int at(const struct scan *sc, size_t k)
{
    return sc->i + k < sc->n ? sc->s[sc->i + k] : -1;
}

static void skip_ws(struct scan *sc)
{
    while (sc->i < sc->n) {
        unsigned char c = sc->s[sc->i];

        if (c != ' ' && c != '\t' && c != '\n' && c != '\r')
            break;
        sc->i++;
    }
}

static int hex4(const struct scan *sc, size_t k, unsigned *out)
{
    unsigned v = 0;
    int d;

    for (d = 0; d < 4; d++) {
        int c = at(sc, k + (size_t)d);

        v <<= 4;
        if (c >= '0' && c <= '9')
            v |= (unsigned)(c - '0');
        else if (c >= 'a' && c <= 'f')
            v |= (unsigned)(c - 'a' + 10);
        else if (c >= 'A' && c <= 'F')
            v |= (unsigned)(c - 'A' + 10);
        else
            return -1;
    }
    *out = v;
    return 0;
}

/* At a backslash inside a string. */
static int scan_escape(struct scan *sc)
{
    unsigned u, lo;

    switch (at(sc, 1)) {
    case '"':
    case '\\':
    case '/':
    case 'b':
    case 'f':
    case 'n':
    case 'r':
    case 't':
        sc->i += 2;
        return 0;
    case 'u':
        break;
    default:
        return fail(sc, "invalid escape in a string");
    }
    if (hex4(sc, 2, &u))
        return fail(sc, "\\u must be followed by four hexadecimal digits");
    if (u >= 0xDC00 && u <= 0xDFFF)
        return fail(sc, "unpaired low surrogate in a \\u escape");
    if (u >= 0xD800 && u <= 0xDBFF) {
        if (at(sc, 6) != '\\' || at(sc, 7) != 'u' || hex4(sc, 8, &lo) ||
            lo < 0xDC00 || lo > 0xDFFF)
            return fail(sc, "unpaired high surrogate in a \\u escape");
        sc->i += 6;
    }
    sc->i += 6;
    return 0;
}

/* At a byte >= 0x80 inside a string: one well-formed UTF-8 sequence. */
static int scan_utf8(struct scan *sc)
{
    int c = at(sc, 0), len, k;
    int lo = 0x80, hi = 0xBF;

    if (c >= 0xC2 && c <= 0xDF)
        len = 2;
    else if (c >= 0xE0 && c <= 0xEF)
        len = 3;
    else if (c >= 0xF0 && c <= 0xF4)
        len = 4;
    else
        return fail(sc, "invalid UTF-8 in a string");
    if (c == 0xE0)
        lo = 0xA0;
    else if (c == 0xED)
        hi = 0x9F;
    else if (c == 0xF0)
        lo = 0x90;
    else if (c == 0xF4)
        hi = 0x8F;
    for (k = 1; k < len; k++) {
        int b = at(sc, (size_t)k);

        if (b < lo || b > hi)
            return fail(sc, "invalid UTF-8 in a string");
        lo = 0x80;
        hi = 0xBF;
    }
    sc->i += (size_t)len;
    return 0;
}

/* At the opening quote. */
static int scan_string(struct scan *sc)
{
    size_t start = sc->i;

    sc->i++;
    for (;;) {
        int c = at(sc, 0);

        if (c < 0) {
            sc->i = start;
            return fail(sc, "unterminated string");
        }
        if (c == '"') {
            sc->i++;
            return 0;
        }
        if (c < 0x20)
            return fail(sc, "control character in a string (escape it)");
        if (c == '\\') {
            if (scan_escape(sc))
                return -1;
        } else if (c >= 0x80) {
            if (scan_utf8(sc))
                return -1;
        } else {
            sc->i++;
        }
    }
}

static int is_digit(int c)
{
    return c >= '0' && c <= '9';
}

/* At '-' or a digit. */
static int scan_number(struct scan *sc)
{
    if (at(sc, 0) == '-')
        sc->i++;
    if (at(sc, 0) == '0') {
        sc->i++;
        if (is_digit(at(sc, 0)))
            return fail(sc, "a number may not have leading zeros");
    } else if (is_digit(at(sc, 0))) {
        while (is_digit(at(sc, 0)))
            sc->i++;
    } else if (at(sc, 0) == 'I') {
        return fail(sc, "Infinity is not a JSON number");
    } else {
        return fail(sc, "expected a digit");
    }
    if (at(sc, 0) == '.') {
        sc->i++;
        if (!is_digit(at(sc, 0)))
            return fail(sc, "expected a digit after the decimal point");
        while (is_digit(at(sc, 0)))
            sc->i++;
    }
    if (at(sc, 0) == 'e' || at(sc, 0) == 'E') {
        sc->i++;
        if (at(sc, 0) == '+' || at(sc, 0) == '-')
            sc->i++;
        if (!is_digit(at(sc, 0)))
            return fail(sc, "expected a digit in the exponent");
        while (is_digit(at(sc, 0)))
            sc->i++;
    }
    return 0;
}

static int scan_literal(struct scan *sc, const char *word)
{
    size_t len = strlen(word);

    if (sc->n - sc->i < len || memcmp(sc->s + sc->i, word, len) != 0)
        return fail(sc, "unexpected character: expected a value");
    sc->i += len;
    return 0;
}

static int push(struct scan *sc, int object)
{
    unsigned char bit;

    if (sc->depth >= JSON_SYNTAX_MAX_DEPTH)
        return fail(sc, "nested deeper than 1000 objects and arrays");
    bit = (unsigned char)(1u << (sc->depth % 8));
    if (object)
        sc->is_object[sc->depth / 8] |= bit;
    else
        sc->is_object[sc->depth / 8] &= (unsigned char)~bit;
    sc->depth++;
    sc->i++;
    return 0;
}

static int top_is_object(const struct scan *sc)
{
    int d = sc->depth - 1;

    return (sc->is_object[d / 8] >> (d % 8)) & 1;
}

/* One value at sc->i; containers only open here (their contents follow
 * through the state machine). Sets *next to the state after it. */
static int scan_value(struct scan *sc, int after_comma, enum expect *next)
{
    int c = at(sc, 0);

    *next = EXPECT_AFTER;
    switch (c) {
    case -1:
        return fail(sc, "unexpected end of the text: expected a value");
    case '{':
        if (push(sc, 1))
            return -1;
        skip_ws(sc);
        if (at(sc, 0) == '}') {
            sc->depth--;
            sc->i++;
        } else {
            *next = EXPECT_KEY;
        }
        return 0;
    case '[':
        if (push(sc, 0))
            return -1;
        skip_ws(sc);
        if (at(sc, 0) == ']') {
            sc->depth--;
            sc->i++;
        } else {
            *next = EXPECT_VALUE;
        }
        return 0;
    case ']':
        return fail(sc, after_comma ? "trailing comma before ']'"
                                    : "unexpected ']': expected a value");
    case ',':
        return fail(sc, "unexpected ',': expected a value");
    case '"':
        return scan_string(sc);
    case 't':
        return scan_literal(sc, "true");
    case 'f':
        return scan_literal(sc, "false");
    case 'n':
        return scan_literal(sc, "null");
    case 'N':
        return fail(sc, "NaN is not a JSON number");
    case 'I':
        return fail(sc, "Infinity is not a JSON number");
    case '\'':
        return fail(sc, "strings must be in double quotes");
    default:
        if (c == '-' || is_digit(c))
            return scan_number(sc);
        return fail(sc, "unexpected character: expected a value");
    }
}

/* After a complete value inside a container, or at the end. */
static int scan_after(struct scan *sc, enum expect *next, int *after_comma)
{
    int c = at(sc, 0);

    *after_comma = 0;
    if (sc->depth == 0) {
        if (c < 0)
            return 1;
        return fail(sc, "unexpected content after the JSON value");
    }
    if (top_is_object(sc)) {
        if (c == ',') {
            *next = EXPECT_KEY;
            *after_comma = 1;
        } else if (c == '}') {
            sc->depth--;
        } else {
            return fail(sc, c < 0 ? "unexpected end of the text: "
                                    "expected ',' or '}'"
                                  : "expected ',' or '}' after a member");
        }
    } else {
        if (c == ',') {
            *next = EXPECT_VALUE;
            *after_comma = 1;
        } else if (c == ']') {
            sc->depth--;
        } else {
            return fail(sc, c < 0 ? "unexpected end of the text: "
                                    "expected ',' or ']'"
                                  : "expected ',' or ']' after an element");
        }
    }
    sc->i++;
    return 0;
}

static int scan_key(struct scan *sc, int after_comma)
{
    int c = at(sc, 0);

    if (c == '}' && after_comma)
        return fail(sc, "trailing comma before '}'");
    if (c != '"')
        return fail(sc, c < 0 ? "unexpected end of the text: expected a key"
                              : "expected a key in double quotes");
    if (scan_string(sc))
        return -1;
    skip_ws(sc);
    if (at(sc, 0) != ':')
        return fail(sc, "expected ':' after the key");
    sc->i++;
    return 0;
}

static int scan_text(struct scan *sc)
{
    enum expect state = EXPECT_VALUE;
    int after_comma = 0, r;

    if (sc->n >= 3 && memcmp(sc->s, "\xEF\xBB\xBF", 3) == 0)
        sc->i = 3;
    skip_ws(sc);
    if (sc->i >= sc->n)
        return fail(sc, "the text is empty");
    for (;;) {
        skip_ws(sc);
        switch (state) {
        case EXPECT_VALUE:
            r = scan_value(sc, after_comma, &state);
            after_comma = 0;
            break;
        case EXPECT_KEY:
            r = scan_key(sc, after_comma);
            state = EXPECT_VALUE;
            after_comma = 0;
            break;
        default:
            r = scan_after(sc, &state, &after_comma);
            if (r > 0)
                return 0;
            break;
        }
        if (r)
            return -1;
    }
}

int json_syntax_check(const char *text, size_t len, struct json_syntax_error *e)
{
    struct scan sc;
    size_t k;

    memset(&sc, 0, sizeof(sc));
    sc.s = (const unsigned char *)text;
    sc.n = text ? len : 0;
    if (scan_text(&sc) == 0)
        return 0;
    e->offset = sc.i;
    e->reason = sc.why;
    e->line = 1;
    e->column = 1;
    for (k = 0; k < sc.i && k < sc.n; k++) {
        if (sc.s[k] == '\n') {
            e->line++;
            e->column = 1;
        } else if ((sc.s[k] & 0xC0) != 0x80) {
            e->column++;
        }
    }
    return -1;
}

/* ---- strings that hold U+0000 ---------------------------------------------
 *
 * A second walk, over text known to be valid: no state machine is needed,
 * only which container is open (for the pointer), and whether the next
 * string of an object is a member name. Each open container keeps the
 * length of its own pointer; a member or an element appends its token.
 */

struct nul_frame {
    unsigned short base; /* length of the container's pointer */
    unsigned char is_object, bad_key;
    int index; /* arrays: of the current element */
};

struct nul_walk {
    const unsigned char *s;
    size_t n, i;
    char ptr[JSON_SYNTAX_POINTER_MAX];
    size_t len;
    struct nul_frame frame[JSON_SYNTAX_MAX_DEPTH];
    int depth, want_key, found;
    json_syntax_nul_fn fn;
    void *ctx;
};

/* Appends bytes to the pointer, cut at its cap. */
static void ptr_add(struct nul_walk *w, const char *b, size_t n)
{
    if (w->len + n >= sizeof(w->ptr))
        n = w->len < sizeof(w->ptr) - 1 ? sizeof(w->ptr) - 1 - w->len : 0;
    memcpy(w->ptr + w->len, b, n);
    w->len += n;
    w->ptr[w->len] = '\0';
}

/* One decoded byte of a member name, escaped for a pointer token. */
static void ptr_add_key_byte(struct nul_walk *w, unsigned char c)
{
    if (c == '~')
        ptr_add(w, "~0", 2);
    else if (c == '/')
        ptr_add(w, "~1", 2);
    else
        ptr_add(w, (const char *)&c, 1);
}

static void utf8_put(unsigned cp, unsigned char out[4], size_t *n)
{
    if (cp < 0x80) {
        out[0] = (unsigned char)cp;
        *n = 1;
    } else if (cp < 0x800) {
        out[0] = (unsigned char)(0xC0 | (cp >> 6));
        out[1] = (unsigned char)(0x80 | (cp & 0x3F));
        *n = 2;
    } else if (cp < 0x10000) {
        out[0] = (unsigned char)(0xE0 | (cp >> 12));
        out[1] = (unsigned char)(0x80 | ((cp >> 6) & 0x3F));
        out[2] = (unsigned char)(0x80 | (cp & 0x3F));
        *n = 3;
    } else {
        out[0] = (unsigned char)(0xF0 | (cp >> 18));
        out[1] = (unsigned char)(0x80 | ((cp >> 12) & 0x3F));
        out[2] = (unsigned char)(0x80 | ((cp >> 6) & 0x3F));
        out[3] = (unsigned char)(0x80 | (cp & 0x3F));
        *n = 4;
    }
}

/* Decodes the escape at the backslash w->s[w->i] into *cp; returns its
 * length in the text. The text is valid, so every escape is complete. */
static size_t decode_escape(const struct nul_walk *w, unsigned *cp)
{
    static const char from[] = "\"\\/bfnrt", to[] = "\"\\/\b\f\n\r\t";
    const char *p;
    struct scan sc;
    unsigned hi, lo;

    if (w->s[w->i + 1] != 'u') {
        p = strchr(from, w->s[w->i + 1]);
        *cp = (unsigned char)to[p - from];
        return 2;
    }
    memset(&sc, 0, sizeof(sc));
    sc.s = w->s;
    sc.n = w->n;
    sc.i = w->i;
    (void)hex4(&sc, 2, &hi);
    if (hi < 0xD800 || hi > 0xDBFF) {
        *cp = hi;
        return 6;
    }
    (void)hex4(&sc, 8, &lo);
    *cp = 0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00);
    return 12;
}

/* At the opening quote of a string: skips it and says whether it holds
 * U+0000. A member name (key_out not NULL) is appended to the pointer as
 * a token and copied into key_out (key_size bytes, cut there), U+0000 as
 * "\\u0000". */
static int nul_string(struct nul_walk *w, char *key_out, size_t key_size)
{
    size_t k = 0, used, j;
    int nul = 0;

    w->i++;
    while (w->i < w->n && w->s[w->i] != '"') {
        unsigned char b[4] = {w->s[w->i]};
        size_t nb = 1;
        unsigned cp;

        used = 1;
        if (b[0] == '\\') {
            used = decode_escape(w, &cp);
            nul |= cp == 0;
            utf8_put(cp, b, &nb);
        }
        w->i += used;
        if (!key_out)
            continue;
        if (nb == 1 && b[0] == 0) {
            if (k + 7 < key_size) {
                memcpy(key_out + k, "\\u0000", 6);
                k += 6;
            }
        } else if (k + nb < key_size) {
            memcpy(key_out + k, b, nb);
            k += nb;
        }
        for (j = 0; j < nb; j++)
            ptr_add_key_byte(w, b[j]);
    }
    w->i++;
    if (key_out)
        key_out[k] = '\0';
    return nul;
}

static int under_bad_key(const struct nul_walk *w)
{
    int d;

    for (d = 0; d < w->depth; d++)
        if (w->frame[d].bad_key)
            return 1;
    return 0;
}

static void nul_report(struct nul_walk *w, int in_key, const char *key)
{
    w->found++;
    if (w->fn)
        w->fn(w->ctx, w->ptr, in_key, key);
}

/* Sets the pointer to the current element of the array on top. */
static void nul_element(struct nul_walk *w)
{
    struct nul_frame *f;
    char tok[16];
    int n;

    if (w->depth == 0 || w->frame[w->depth - 1].is_object)
        return;
    f = &w->frame[w->depth - 1];
    w->len = f->base;
    n = snprintf(tok, sizeof(tok), "/%d", f->index);
    ptr_add(w, tok, (size_t)n);
}

/* At a member name of the object on top. */
static void nul_member(struct nul_walk *w)
{
    struct nul_frame *f = &w->frame[w->depth - 1];
    char key[JSON_SYNTAX_POINTER_MAX];

    w->len = f->base;
    w->ptr[w->len] = '\0';
    f->bad_key = 0;
    w->want_key = 0;
    ptr_add(w, "/", 1);
    if (!nul_string(w, key, sizeof(key)) || under_bad_key(w))
        return;
    /* the report names the object, not the member */
    w->len = f->base;
    w->ptr[w->len] = '\0';
    nul_report(w, 1, key);
    f->bad_key = 1;
}

/* Whether text[0..len) holds the six bytes \u0000 anywhere. */
static int has_nul_escape(const char *text, size_t len)
{
    const char *p = text, *end;

    if (len < 6)
        return 0;
    end = text + len - 5;
    while (p < end) {
        p = memchr(p, '\\', (size_t)(end - p));
        if (!p)
            return 0;
        if (!memcmp(p, "\\u0000", 6))
            return 1;
        p++;
    }
    return 0;
}

static void nul_walk_text(struct nul_walk *w)
{
    while (w->i < w->n) {
        unsigned char c = w->s[w->i];
        struct nul_frame *top = w->depth ? &w->frame[w->depth - 1] : NULL;

        if (c == '"' && top && top->is_object && w->want_key) {
            nul_member(w);
        } else if (c == '"') {
            nul_element(w);
            if (nul_string(w, NULL, 0) && !under_bad_key(w))
                nul_report(w, 0, NULL);
        } else if (c == '{' || c == '[') {
            nul_element(w);
            w->frame[w->depth].base = (unsigned short)w->len;
            w->frame[w->depth].is_object = c == '{';
            w->frame[w->depth].bad_key = 0;
            w->frame[w->depth].index = 0;
            w->depth++;
            w->want_key = c == '{';
            w->i++;
        } else if (c == '}' || c == ']') {
            w->depth--;
            w->len = w->frame[w->depth].base;
            w->ptr[w->len] = '\0';
            w->i++;
        } else {
            if (c == ',' && top && top->is_object) {
                w->want_key = 1;
                top->bad_key = 0;
            } else if (c == ',' && top) {
                top->index++;
            }
            w->i++;
        }
    }
}

int json_syntax_find_nul(const char *text, size_t len, json_syntax_nul_fn found,
                         void *ctx)
{
    struct nul_walk w;

    if (!text || !has_nul_escape(text, len))
        return 0;
    memset(&w, 0, sizeof(w));
    w.s = (const unsigned char *)text;
    w.n = len;
    w.fn = found;
    w.ctx = ctx;
    nul_walk_text(&w);
    return w.found;
}
