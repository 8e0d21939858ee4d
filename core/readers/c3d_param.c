/* c3d_param.c: the C3D parameter section: walk its group and parameter
 * records into a table (pointers into the file, nothing copied), and look
 * parameters up by GROUP:NAME with typed accessors.
 *
 * The walk follows each record's next-record offset and trusts nothing
 * else about lengths: that is what makes mocap36.c3d (a record whose
 * description-length byte is missing, so the offset points at the end of
 * its data) and parameterOverflow.c3d (records running past the declared
 * number of parameter blocks) readable. Every length is checked against the
 * file size before use, offsets must move forward, so the walk ends in at
 * most n/5 steps. */
#include "c3d_internal.h"

#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

int sl_c3d_fail(const c3d_file *f, sl_error *err, int code, size_t pos, const char *fmt, ...) {
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char field[48];
    snprintf(field, sizeof field, "byte %zu", pos);
    return sl_error_set(err, code, field, "%s: byte %zu: %s", f->name, pos, msg);
}

static int grow(void **arr, int *cap, int need, size_t elem) {
    if (need <= *cap)
        return 0;
    int nc = *cap ? *cap * 2 : 64;
    while (nc < need)
        nc *= 2;
    void *p = realloc(*arr, (size_t)nc * elem);
    if (!p)
        return -1;
    *arr = p;
    *cap = nc;
    return 0;
}

void sl_c3d_params_free(c3d_file *f) {
    free(f->groups);
    free(f->params);
    free(f->htab);
    f->groups = NULL;
    f->params = NULL;
    f->htab = NULL;
    f->hcap = 0;
    f->ngroups = f->nparams = 0;
}

static size_t name_hash(int group, const char *name, size_t len) {
    uint64_t h = 1469598103934665603ull ^ (uint64_t)group;
    for (size_t i = 0; i < len; i++) {
        h ^= (uint64_t)toupper((unsigned char)name[i]);
        h *= 1099511628211ull;
    }
    return (size_t)(h ^ (h >> 29));
}

static int name_eq_n(const char *a, size_t alen, const char *b, size_t blen) {
    if (alen != blen)
        return 0;
    for (size_t i = 0; i < alen; i++)
        if (toupper((unsigned char)a[i]) != toupper((unsigned char)b[i]))
            return 0;
    return 1;
}

/* the index that makes every lookup O(1): bounded time on files with
 * hundreds of thousands of (hostile) records */
static int build_index(c3d_file *f) {
    for (int i = 0; i < 128; i++)
        f->gfirst[i] = -1;
    for (int g = 0; g < f->ngroups; g++)
        if (f->groups[g].id < 128 && f->gfirst[f->groups[g].id] < 0)
            f->gfirst[f->groups[g].id] = g;
    size_t cap = 16;
    while (cap < 2 * (size_t)f->nparams)
        cap *= 2;
    f->htab = malloc(cap * sizeof *f->htab);
    if (!f->htab)
        return -1;
    f->hcap = cap;
    for (size_t i = 0; i < cap; i++)
        f->htab[i] = -1;
    for (int i = 0; i < f->nparams; i++) {
        const c3d_param *p = &f->params[i];
        size_t h = name_hash(p->group, p->name, (size_t)p->namelen) & (cap - 1);
        for (;;) {
            int j = f->htab[h];
            if (j < 0) {
                f->htab[h] = i;
                break;
            }
            const c3d_param *q = &f->params[j];
            if (q->group == p->group && name_eq_n(q->name, (size_t)q->namelen, p->name, (size_t)p->namelen))
                break; /* a duplicate: the first one stays */
            h = (h + 1) & (cap - 1);
        }
    }
    return 0;
}

static int params_parse(c3d_file *f, size_t pos, size_t soft_end, sl_error *err) {
    /* a malformed record past the declared parameter blocks ends the walk
     * (padding, 0xFF filler as in TESTDPI.c3d); before them it is an error */
#define BAD(at, ...)                                                       \
    do {                                                                   \
        if (pos >= soft_end)                                               \
            return SL_OK;                                                  \
        return sl_c3d_fail(f, err, SL_EFORMAT, (at), __VA_ARGS__);         \
    } while (0)
    const uint8_t *d = f->d;
    const size_t n = f->n;
    int gcap = 0, pcap = 0;
    f->groups = NULL;
    f->params = NULL;
    f->htab = NULL;
    f->hcap = 0;
    f->ngroups = f->nparams = 0;
    for (;;) {
        if (pos >= n)
            break; /* the chain ran to the end of the file */
        if (pos + 2 > n)
            BAD(pos, "parameter record cut by the end of the file");
        int nl = (int8_t)d[pos];
        int gid = (int8_t)d[pos + 1];
        if (nl == 0)
            break; /* end of the parameter section */
        size_t len = (size_t)(nl < 0 ? -nl : nl);
        size_t q = pos + 2 + len; /* the next-record offset word */
        if (q + 2 > n)
            BAD(pos, "parameter record cut by the end of the file");
        int next = c3d_s16(c3d_u16(f, d + q));
        for (size_t k = 0; k < len; k++)
            if (!isprint(d[pos + 2 + k]))
                BAD(pos + 2 + k,
                                   "parameter name holds byte 0x%02x (not a printable character)",
                                   d[pos + 2 + k]);
        size_t rec_end = q + 2; /* the least the next offset may point at */
        if (gid < 0) {
            if (grow((void **)&f->groups, &gcap, f->ngroups + 1, sizeof *f->groups))
                return sl_error_set(err, SL_ENOMEM, NULL, "%s: out of memory", f->name);
            c3d_group *g = &f->groups[f->ngroups++];
            g->name = (const char *)d + pos + 2;
            g->namelen = (int)len;
            g->id = -gid;
        } else if (gid > 0) {
            if (q + 4 > n)
                BAD(q, "parameter record cut by the end of the file");
            int type = (int8_t)d[q + 2];
            int ndims = d[q + 3];
            if (type != -1 && type != 1 && type != 2 && type != 4)
                BAD(q + 2, "parameter %.*s has type %d (expected -1, 1, 2 or 4)",
                                   (int)len, (const char *)d + pos + 2, type);
            if (ndims > 7)
                BAD(q + 3, "parameter %.*s has %d dimensions (at most 7)",
                                   (int)len, (const char *)d + pos + 2, ndims);
            if (q + 4 + (size_t)ndims > n)
                BAD(q + 4, "parameter record cut by the end of the file");
            size_t count = 1;
            int dims[7] = {0};
            for (int k = 0; k < ndims; k++) {
                dims[k] = d[q + 4 + k];
                count *= (size_t)dims[k]; /* at most 255^7 < 2^56: no overflow */
            }
            size_t bytes = count * (size_t)(type < 0 ? -type : type);
            size_t data = q + 4 + (size_t)ndims;
            if (bytes > n - data)
                BAD(data,
                                   "parameter %.*s holds %zu bytes but the file ends %zu bytes later", (int)len,
                                   (const char *)d + pos + 2, bytes, n - data);
            if (grow((void **)&f->params, &pcap, f->nparams + 1, sizeof *f->params))
                return sl_error_set(err, SL_ENOMEM, NULL, "%s: out of memory", f->name);
            c3d_param *p = &f->params[f->nparams++];
            p->name = (const char *)d + pos + 2;
            p->namelen = (int)len;
            p->group = gid;
            p->type = type;
            p->ndims = ndims;
            memcpy(p->dims, dims, sizeof dims);
            p->count = count;
            p->data = d + data;
            p->offset = data;
            /* the description (length byte + text) may be missing: mocap36 */
            rec_end = data + bytes;
        }
        if (next == 0)
            break; /* the last record */
        if (next < 0)
            BAD(q, "next-record offset %d points backwards", next);
        size_t np = q + (size_t)next;
        if (np < rec_end)
            BAD(q,
                               "next-record offset %d points inside the record (which needs at least %zu bytes)",
                               next, rec_end - q);
        pos = np;
    }
    return SL_OK;
#undef BAD
}

int sl_c3d_params_parse(c3d_file *f, size_t pos, size_t soft_end, sl_error *err) {
    int rc = params_parse(f, pos, soft_end, err);
    if (rc)
        return rc;
    if (build_index(f))
        return sl_error_set(err, SL_ENOMEM, NULL, "%s: out of memory", f->name);
    return SL_OK;
}

const c3d_param *sl_c3d_param(const c3d_file *f, const char *group, const char *name) {
    if (!f->htab)
        return NULL;
    const size_t gl = strlen(group), nl = strlen(name);
    /* ids 1..127: the first group record of each id names it */
    for (int id = 1; id < 128; id++) {
        int g = f->gfirst[id];
        if (g < 0 || !name_eq_n(f->groups[g].name, (size_t)f->groups[g].namelen, group, gl))
            continue;
        size_t h = name_hash(id, name, nl) & (f->hcap - 1);
        for (;;) {
            int j = f->htab[h];
            if (j < 0)
                break;
            const c3d_param *q = &f->params[j];
            if (q->group == id && name_eq_n(q->name, (size_t)q->namelen, name, nl))
                return q;
            h = (h + 1) & (f->hcap - 1);
        }
        /* a group name given to two ids: look in the next one too */
    }
    return NULL;
}

double sl_c3d_num(const c3d_file *f, const c3d_param *p, size_t i) {
    if (!p || i >= p->count)
        return NAN;
    switch (p->type) {
    case 1: return (double)p->data[i];
    case 2: return (double)c3d_s16(c3d_u16(f, p->data + 2 * i));
    case 4: return c3d_f32(f, p->data + 4 * i);
    default: return NAN;
    }
}

static size_t str_width(const c3d_param *p) {
    return p->ndims == 0 ? 1 : (size_t)p->dims[0];
}

size_t sl_c3d_items(const c3d_param *p) {
    if (!p)
        return 0;
    if (p->type != -1)
        return p->count;
    size_t w = str_width(p);
    return w ? p->count / w : 0;
}

int sl_c3d_str(const c3d_param *p, size_t i, char *buf, size_t len) {
    if (len)
        buf[0] = '\0';
    if (!p || p->type != -1 || i >= sl_c3d_items(p) || len == 0)
        return -1;
    size_t w = str_width(p);
    const char *s = (const char *)p->data + i * w;
    size_t k = 0;
    while (k < w && s[k] != '\0')
        k++;
    while (k > 0 && (s[k - 1] == ' ' || s[k - 1] == '\t'))
        k--;
    size_t b = 0;
    while (b < k && s[b] == ' ')
        b++;
    size_t m = k - b;
    if (m > len - 1)
        m = len - 1;
    for (size_t j = 0; j < m; j++) {
        unsigned char c = (unsigned char)s[b + j];
        buf[j] = (c < 32 || c == 127) ? '?' : (char)c;
    }
    buf[m] = '\0';
    return 0;
}

void sl_c3d_series_get(const c3d_file *f, const char *group, const char *name, c3d_series *s) {
    memset(s, 0, sizeof *s);
    for (int k = 1; k <= C3D_SERIES_MAX; k++) {
        char nm[160];
        if (k == 1)
            snprintf(nm, sizeof nm, "%s", name);
        else
            snprintf(nm, sizeof nm, "%s%d", name, k);
        const c3d_param *p = sl_c3d_param(f, group, nm);
        if (!p)
            break;
        s->part[s->nparts] = p;
        s->items[s->nparts] = sl_c3d_items(p);
        s->nitems += s->items[s->nparts];
        s->nparts++;
    }
}

static const c3d_param *series_at(const c3d_series *s, size_t *i) {
    for (int k = 0; k < s->nparts; k++) {
        if (*i < s->items[k])
            return s->part[k];
        *i -= s->items[k];
    }
    return NULL;
}

int sl_c3d_series_str(const c3d_series *s, size_t i, char *buf, size_t len) {
    const c3d_param *p = series_at(s, &i);
    if (!p) {
        if (len)
            buf[0] = '\0';
        return -1;
    }
    return sl_c3d_str(p, i, buf, len);
}

double sl_c3d_series_num(const c3d_file *f, const c3d_series *s, size_t i, double dflt) {
    const c3d_param *p = series_at(s, &i);
    if (!p || p->type == -1)
        return dflt;
    double v = sl_c3d_num(f, p, i);
    return isfinite(v) ? v : dflt;
}

double sl_c3d_length_unit(const char *u) {
    char b[16];
    size_t k = 0;
    for (size_t i = 0; u[i] && k + 1 < sizeof b; i++)
        if (!isspace((unsigned char)u[i]))
            b[k++] = (char)tolower((unsigned char)u[i]);
    b[k] = '\0';
    if (!strcmp(b, "mm"))
        return 0.001;
    if (!strcmp(b, "cm"))
        return 0.01;
    if (!strcmp(b, "dm"))
        return 0.1;
    if (!strcmp(b, "m"))
        return 1.0;
    if (!strcmp(b, "in"))
        return 0.0254;
    return 0.0;
}
