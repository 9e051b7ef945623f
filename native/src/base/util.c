/* util.c - strings, buffers, numbers and files for the library. */
#define _POSIX_C_SOURCE 200809L
#define _XOPEN_SOURCE 700
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "base/internal.h"

char *sp__strdup(const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s);
    char *r = malloc(n + 1);
    if (r)
        memcpy(r, s, n + 1);
    return r;
}

char *sp__strndup(const char *s, size_t n)
{
    if (!s)
        return NULL;
    char *r = malloc(n + 1);
    if (r) {
        memcpy(r, s, n);
        r[n] = '\0';
    }
    return r;
}

/* --- the C locale ------------------------------------------------------------ */

static locale_t c_locale;
static pthread_once_t c_locale_once = PTHREAD_ONCE_INIT;

static void c_locale_init(void)
{
    c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
}

void *sp__locale_push(void)
{
    pthread_once(&c_locale_once, c_locale_init);
    if (!c_locale)
        return NULL;
    return (void *)uselocale(c_locale);
}

void sp__locale_pop(void *previous)
{
    if (previous)
        uselocale((locale_t)previous);
}

int sp__snprintf(char *buf, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    void *loc = sp__locale_push();
    int r = vsnprintf(buf, n, fmt, ap);
    sp__locale_pop(loc);
    va_end(ap);
    return r;
}

char *sp__vasprintf(const char *fmt, va_list ap)
{
    va_list ap2;
    va_copy(ap2, ap);
    void *loc = sp__locale_push();
    int n = vsnprintf(NULL, 0, fmt, ap2);
    va_end(ap2);
    if (n < 0) {
        sp__locale_pop(loc);
        return NULL;
    }
    char *r = malloc((size_t)n + 1);
    if (r)
        vsnprintf(r, (size_t)n + 1, fmt, ap);
    sp__locale_pop(loc);
    return r;
}

char *sp__asprintf(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *r = sp__vasprintf(fmt, ap);
    va_end(ap);
    return r;
}

int sp__strcmp_ptr(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

sp_status sp__grow(void **items, size_t *capacity, size_t need, size_t size)
{
    if (need <= *capacity)
        return SP_OK;
    size_t cap = *capacity ? *capacity : 8;
    while (cap < need) {
        if (cap > SIZE_MAX / 2)
            return SP_ERROR_OUT_OF_MEMORY;
        cap *= 2;
    }
    if (cap > SIZE_MAX / size)
        return SP_ERROR_OUT_OF_MEMORY;
    void *p = realloc(*items, cap * size);
    if (!p)
        return SP_ERROR_OUT_OF_MEMORY;
    *items = p;
    *capacity = cap;
    return SP_OK;
}

sp_status sp__strlist_push(sp__strlist *list, const char *s)
{
    sp_status st = sp__grow((void **)&list->items, &list->capacity,
                            list->count + 1, sizeof *list->items);
    if (st != SP_OK)
        return st;
    char *c = sp__strdup(s);
    if (!c)
        return SP_ERROR_OUT_OF_MEMORY;
    list->items[list->count++] = c;
    return SP_OK;
}

void sp__strlist_free(sp__strlist *list)
{
    for (size_t i = 0; i < list->count; i++)
        free(list->items[i]);
    free(list->items);
    list->items = NULL;
    list->count = list->capacity = 0;
}

void sp__strlist_sort_unique(sp__strlist *list)
{
    if (list->count < 2)
        return;
    qsort(list->items, list->count, sizeof *list->items, sp__strcmp_ptr);
    size_t w = 1;
    for (size_t r = 1; r < list->count; r++) {
        if (strcmp(list->items[r], list->items[w - 1]) == 0)
            free(list->items[r]);
        else
            list->items[w++] = list->items[r];
    }
    list->count = w;
}

int sp__strlist_contains(const sp__strlist *list, const char *s)
{
    for (size_t i = 0; i < list->count; i++)
        if (strcmp(list->items[i], s) == 0)
            return 1;
    return 0;
}

static int is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

sp_status sp__strlist_split(sp__strlist *list, const char *s)
{
    while (s && *s) {
        while (is_space(*s))
            s++;
        const char *e = s;
        while (*e && !is_space(*e))
            e++;
        if (e > s) {
            char *tok = sp__strndup(s, (size_t)(e - s));
            if (!tok)
                return SP_ERROR_OUT_OF_MEMORY;
            sp_status st = sp__strlist_push(list, tok);
            free(tok);
            if (st != SP_OK)
                return st;
        }
        s = e;
    }
    return SP_OK;
}

int sp__sorted_intersect(const char *const *a, size_t na,
                         const char *const *b, size_t nb)
{
    size_t i = 0, j = 0;
    while (i < na && j < nb) {
        int c = strcmp(a[i], b[j]);
        if (c == 0)
            return 1;
        if (c < 0)
            i++;
        else
            j++;
    }
    return 0;
}

void sp__buf_append(sp__buf *b, const char *s, size_t n)
{
    if (b->failed)
        return;
    if (sp__grow((void **)&b->data, &b->capacity, b->len + n + 1, 1) != SP_OK) {
        b->failed = 1;
        return;
    }
    memcpy(b->data + b->len, s, n);
    b->len += n;
    b->data[b->len] = '\0';
}

void sp__buf_puts(sp__buf *b, const char *s)
{
    sp__buf_append(b, s, strlen(s));
}

void sp__buf_coco_rle(sp__buf *b, uint32_t width, uint32_t height,
                      int (*in)(const void *ctx, uint32_t x, uint32_t y), const void *ctx)
{
    sp__buf_printf(b, "{\"size\": [%u, %u], \"counts\": [", height, width);
    int value = 0, first = 1;
    uint64_t run = 0;
    for (uint32_t x = 0; x < width; x++)
        for (uint32_t y = 0; y < height; y++) {
            int v = in(ctx, x, y) != 0;
            if (v != value) {
                sp__buf_printf(b, "%s%llu", first ? "" : ", ", (unsigned long long)run);
                first = 0;
                run = 0;
                value = v;
            }
            run++;
        }
    sp__buf_printf(b, "%s%llu]}", first ? "" : ", ", (unsigned long long)run);
}

void sp__buf_printf(sp__buf *b, const char *fmt, ...)
{
    char small[256];
    va_list ap;
    va_start(ap, fmt);
    void *loc = sp__locale_push();
    int n = vsnprintf(small, sizeof small, fmt, ap);
    sp__locale_pop(loc);
    va_end(ap);
    if (n < 0) {
        b->failed = 1;
        return;
    }
    if ((size_t)n < sizeof small) {
        sp__buf_append(b, small, (size_t)n);
        return;
    }
    va_start(ap, fmt);
    char *big = sp__vasprintf(fmt, ap);
    va_end(ap);
    if (!big) {
        b->failed = 1;
        return;
    }
    sp__buf_append(b, big, (size_t)n);
    free(big);
}

void sp__buf_xml_escaped(sp__buf *b, const char *s)
{
    const char *run = s;
    for (; *s; s++) {
        const char *rep = NULL;
        switch (*s) {
        case '&': rep = "&amp;"; break;
        case '<': rep = "&lt;"; break;
        case '>': rep = "&gt;"; break;
        case '"': rep = "&quot;"; break;
        case '\'': rep = "&apos;"; break;
        default: break;
        }
        if (rep) {
            sp__buf_append(b, run, (size_t)(s - run));
            sp__buf_puts(b, rep);
            run = s + 1;
        }
    }
    sp__buf_append(b, run, (size_t)(s - run));
}

void sp__buf_free(sp__buf *b)
{
    free(b->data);
    b->data = NULL;
    b->len = b->capacity = 0;
    b->failed = 0;
}

int sp__parse_double(const char *s, double *out)
{
    if (!s)
        return -1;
    while (is_space(*s))
        s++;
    if (!*s)
        return -1;
    char *end;
    errno = 0;
    void *loc = sp__locale_push();
    double v = strtod(s, &end);
    sp__locale_pop(loc);
    while (is_space(*end))
        end++;
    /* ERANGE with a tiny result is an underflow to a subnormal or zero:
     * accept it; with a huge one it is an overflow. */
    if (end == s || *end || !isfinite(v) || (errno == ERANGE && fabs(v) > 1.0))
        return -1;
    *out = v;
    return 0;
}

int sp__parse_int64(const char *s, int64_t *out)
{
    if (!s)
        return -1;
    while (is_space(*s))
        s++;
    if (!*s)
        return -1;
    char *end;
    errno = 0;
    long long v = strtoll(s, &end, 10);
    while (is_space(*end))
        end++;
    if (*end || errno == ERANGE)
        return -1;
    *out = (int64_t)v;
    return 0;
}

int sp__parse_doubles(const char *s, double *out, size_t n)
{
    if (!s)
        return -1;
    void *loc = sp__locale_push();
    int rc = 0;
    for (size_t i = 0; i < n && rc == 0; i++) {
        while (is_space(*s))
            s++;
        if (!*s) {
            rc = -1;
            break;
        }
        char *end;
        errno = 0;
        double v = strtod(s, &end);
        if (end == s || errno == ERANGE || !isfinite(v) || (*end && !is_space(*end))) {
            rc = -1;
            break;
        }
        out[i] = v;
        s = end;
    }
    sp__locale_pop(loc);
    if (rc != 0)
        return -1;
    while (is_space(*s))
        s++;
    return *s ? -1 : 0;
}

void sp__format_double(char *buf, double v)
{
    if (v == 0.0) { /* also folds -0 */
        strcpy(buf, "0");
        return;
    }
    /* Integers print as such. */
    if (fabs(v) < 9007199254740992.0 && v == (double)(int64_t)v) {
        snprintf(buf, 32, "%lld", (long long)(int64_t)v);
        return;
    }
    /* Any decimal of at most 15 significant digits survives a round trip
     * through a double, so when the shortest form has <= 15 digits, %.15g
     * prints exactly it (%g drops the trailing zeros); otherwise 16 or 17
     * digits are needed. */
    void *loc = sp__locale_push();
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, 32, "%.*g", prec, v);
        if (prec == 17 || strtod(buf, NULL) == v)
            break;
    }
    sp__locale_pop(loc);
}

void sp__format_float(char *buf, float v)
{
    if (v == 0.0f) {
        strcpy(buf, "0");
        return;
    }
    void *loc = sp__locale_push();
    for (int prec = 6; prec <= 9; prec++) {
        snprintf(buf, 32, "%.*g", prec, (double)v);
        if (strtof(buf, NULL) == v)
            break;
    }
    sp__locale_pop(loc);
}

double sp__float_decimal(float v)
{
    char t[32];
    sp__format_float(t, v);
    void *loc = sp__locale_push();
    double d = strtod(t, NULL);
    sp__locale_pop(loc);
    return d;
}

sp_status sp__options_read(void *dst, size_t size, const void *defaults, const void *src,
                           const size_t *sizes, size_t nsizes)
{
    if (!dst || !defaults || !sizes || !nsizes || sizes[nsizes - 1] != size ||
        size < sizeof(size_t))
        return SP_ERROR_INVALID_ARGUMENT;
    memcpy(dst, defaults, size);
    if (src) {
        size_t given;
        memcpy(&given, src, sizeof given);
        size_t k = 0;
        while (k < nsizes && sizes[k] != given)
            k++;
        if (k == nsizes)
            return SP_ERROR_INVALID_ARGUMENT;
        memcpy(dst, src, given);
    }
    memcpy(dst, &size, sizeof size);
    return SP_OK;
}

char *sp__path_join(const char *dir, const char *rel)
{
    size_t n = strlen(dir);
    if (n && dir[n - 1] == '/')
        return sp__asprintf("%s%s", dir, rel);
    return sp__asprintf("%s/%s", dir, rel);
}

int sp__path_inside(const char *root, const char *rel, char **out,
                    const char **why)
{
    if (out)
        *out = NULL;
    if (!rel || !*rel) {
        *why = "empty file reference";
        return -1;
    }
    if (rel[0] == '/') {
        *why = "absolute paths are not allowed; give a path relative to the folder";
        return -1;
    }
    if (strchr(rel, '\\')) {
        *why = "backslashes are not allowed in file references; use '/'";
        return -1;
    }
    if (strchr(rel, ':')) {
        *why = "URLs and drive letters are not allowed in file references";
        return -1;
    }
    /* Lexical check: no "..", no empty component. */
    const char *p = rel;
    while (*p) {
        const char *e = strchr(p, '/');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == 0) {
            *why = "empty path component ('//' or trailing '/')";
            return -1;
        }
        if (n == 2 && p[0] == '.' && p[1] == '.') {
            *why = "'..' is not allowed: the reference must stay inside the folder";
            return -1;
        }
        p += n;
        if (*p == '/')
            p++;
    }
    char *full = sp__path_join(root, rel);
    if (!full) {
        *why = "out of memory";
        return -1;
    }
    /* Symlinks: when the target exists, its real path must be inside the
     * real root. */
    char *real_root = realpath(root, NULL);
    char *real_full = realpath(full, NULL);
    if (real_root && real_full) {
        size_t n = strlen(real_root);
        int inside = strncmp(real_full, real_root, n) == 0 &&
                     (real_full[n] == '/' || real_full[n] == '\0');
        if (!inside) {
            free(real_root);
            free(real_full);
            free(full);
            *why = "the reference leads outside the folder (through a symbolic link)";
            return -1;
        }
    }
    free(real_root);
    free(real_full);
    if (out)
        *out = full;
    else
        free(full);
    return 0;
}

int sp__path_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

int sp__dir_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISDIR(st.st_mode);
}

sp_status sp__list_dir(const char *dir, const char *suffix, sp__strlist *out)
{
    DIR *d = opendir(dir);
    if (!d)
        return errno == ENOENT ? SP_OK : SP_ERROR_IO;
    size_t sl = strlen(suffix);
    sp_status st = SP_OK;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        const char *name = e->d_name;
        size_t n = strlen(name);
        if (name[0] == '.' || n < sl || strcmp(name + n - sl, suffix) != 0)
            continue;
        char *full = sp__path_join(dir, name);
        if (!full) {
            st = SP_ERROR_OUT_OF_MEMORY;
            break;
        }
        int reg = sp__path_exists(full);
        free(full);
        if (!reg)
            continue;
        if ((st = sp__strlist_push(out, name)) != SP_OK)
            break;
    }
    closedir(d);
    if (out->count > 1)
        qsort(out->items, out->count, sizeof *out->items, sp__strcmp_ptr);
    return st;
}

sp_status sp__mkdirs(const char *dir)
{
    char *p = sp__strdup(dir);
    if (!p)
        return SP_ERROR_OUT_OF_MEMORY;
    for (char *s = p + 1; *s; s++) {
        if (*s != '/')
            continue;
        *s = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST) {
            free(p);
            return SP_ERROR_IO;
        }
        *s = '/';
    }
    int ok = mkdir(p, 0777) == 0 || (errno == EEXIST && sp__dir_exists(p));
    free(p);
    return ok ? SP_OK : SP_ERROR_IO;
}

uint64_t sp__physical_memory(void)
{
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    if (pages <= 0 || size <= 0)
        return 0;
    return (uint64_t)pages * (uint64_t)size;
}

sp_status sp__write_file_atomic(const char *path, const char *data, size_t len)
{
    return sp__write_file_atomic_stage(path, data, len, NULL);
}

sp_status sp__write_file_atomic_stage(const char *path, const char *data, size_t len,
                                      const char **stage)
{
    if (stage)
        *stage = "cannot write";
    /* Every write and the close are checked, and on any failure the
     * temporary file is removed: nothing is ever left under the final name
     * that was not written whole.  errno is kept for the caller's message. */
    char *tmp = sp__asprintf("%s.tmp-%ld", path, (long)getpid());
    if (!tmp)
        return SP_ERROR_OUT_OF_MEMORY;
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) {
        int e = errno;
        free(tmp);
        errno = e;
        return SP_ERROR_IO;
    }
    int ok = 1;
    size_t done = 0;
    while (ok && done < len) {
        ssize_t w = write(fd, data + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0) {
            if (w == 0)
                errno = ENOSPC;
            ok = 0;
        } else {
            done += (size_t)w;
        }
    }
    int e = ok ? 0 : errno;
    if (close(fd) != 0 && ok) {
        e = errno;
        ok = 0;
    }
    if (ok && rename(tmp, path) != 0) {
        e = errno;
        ok = 0;
        if (stage)
            *stage = "cannot rename the temporary file onto it";
    }
    if (!ok) {
        remove(tmp);
        free(tmp);
        errno = e;
        return SP_ERROR_IO;
    }
    free(tmp);
    return SP_OK;
}

sp_status sp__read_file(const char *path, char **data, size_t *len)
{
    *data = NULL;
    if (len)
        *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return SP_ERROR_IO;
    sp__buf b = {0};
    char chunk[65536];
    size_t n;
    while ((n = fread(chunk, 1, sizeof chunk, f)) > 0)
        sp__buf_append(&b, chunk, n);
    int err = ferror(f);
    fclose(f);
    if (err || b.failed) {
        sp__buf_free(&b);
        return err ? SP_ERROR_IO : SP_ERROR_OUT_OF_MEMORY;
    }
    if (!b.data) {
        b.data = calloc(1, 1);
        if (!b.data)
            return SP_ERROR_OUT_OF_MEMORY;
    }
    *data = b.data;
    if (len)
        *len = b.len;
    return SP_OK;
}
