/*
 * kitti.c - KITTI calibration and label files (synthpipe/kitti.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "synthpipe/kitti.h"

/* The next line of text[*pos..] in place (NUL-terminated, '\r' removed);
 * NULL at the end. */
static char *next_line(char *text, size_t len, size_t *pos)
{
    if (*pos >= len)
        return NULL;
    char *s = text + *pos;
    char *nl = memchr(s, '\n', len - *pos);
    if (nl) {
        *nl = '\0';
        *pos = (size_t)(nl - text) + 1;
    } else {
        *pos = len;
    }
    size_t n = strlen(s);
    if (n && s[n - 1] == '\r')
        s[n - 1] = '\0';
    return s;
}

/* Split s in place at blanks into at most max tokens; the count, max + 1
 * when there are more. */
static size_t tokens(char *s, char **tok, size_t max)
{
    size_t n = 0;
    for (;;) {
        s += strspn(s, " \t");
        if (!*s)
            return n;
        if (n == max)
            return max + 1;
        tok[n++] = s;
        s += strcspn(s, " \t");
        if (*s)
            *s++ = '\0';
    }
}

static int read_all(const char *path, sp_diagnostics *diag, char **text, size_t *len)
{
    if (sp__read_file(path, text, len) != SP_OK) {
        sp__diag_addf(diag, path, 0, "cannot read the file");
        return -1;
    }
    if (memchr(*text, '\0', *len)) {
        sp__diag_addf(diag, path, 0, "not a text file (a NUL byte)");
        free(*text);
        return -2;
    }
    return 0;
}

sp_status sp_kitti_calib_read(const char *path, sp_diagnostics *diag, sp_kitti_calib *out)
{
    if (!path || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    char *text;
    size_t len, pos = 0;
    int rc = read_all(path, diag, &text, &len);
    if (rc)
        return rc == -1 ? SP_ERROR_IO : SP_ERROR_INVALID_INPUT;
    sp_kitti_calib c;
    memset(&c, 0, sizeof c);
    int seen[4] = {0, 0, 0, 0}, errors = 0, line = 0;
    char *s;
    while ((s = next_line(text, len, &pos))) {
        line++;
        char *colon = strchr(s, ':');
        if (!colon) {
            if (strspn(s, " \t") != strlen(s)) {
                sp__diag_addf(diag, path, line, "expected \"KEY: numbers\"");
                errors++;
            }
            continue;
        }
        *colon = '\0';
        const char *key = s;
        double *dst = NULL;
        size_t want = 0;
        int *flag = NULL;
        static const char *const pk[4][2] = {
            {"P0", "P_rect_00"}, {"P1", "P_rect_01"}, {"P2", "P_rect_02"}, {"P3", "P_rect_03"}};
        for (int i = 0; i < 4; i++)
            if (!strcmp(key, pk[i][0]) || !strcmp(key, pk[i][1])) {
                dst = c.P[i];
                want = 12;
                flag = &seen[i];
            }
        if (!strcmp(key, "R0_rect") || !strcmp(key, "R_rect_00")) {
            dst = c.R0_rect;
            want = 9;
            flag = &c.has_R0_rect;
        } else if (!strcmp(key, "Tr_velo_to_cam")) {
            dst = c.Tr_velo_to_cam;
            want = 12;
            flag = &c.has_velo;
        }
        if (!dst)
            continue;
        if (*flag) {
            sp__diag_addf(diag, path, line, "%s is given twice", key);
            errors++;
            continue;
        }
        char *tok[13];
        size_t n = tokens(colon + 1, tok, 12);
        int bad = n != want;
        for (size_t i = 0; i < n && !bad; i++)
            bad = sp__parse_double(tok[i], &dst[i]) != 0;
        if (bad) {
            sp__diag_addf(diag, path, line, "%s: expected %zu numbers", key, want);
            errors++;
            continue;
        }
        *flag = 1;
    }
    free(text);
    for (int i = 0; i < 4; i++)
        if (!seen[i]) {
            sp__diag_addf(diag, path, 0, "no P%d: a KITTI calibration gives P0 to P3", i);
            errors++;
        }
    for (int i = 0; i < 4 && !errors; i++) {
        sp_intrinsics k;
        double t[3];
        if (sp_kitti_camera(c.P[i], &k, t) != SP_OK) {
            sp__diag_addf(diag, path, 0,
                          "P%d is not a rectified projection K [I | t] with positive focal "
                          "lengths",
                          i);
            errors++;
        }
    }
    if (errors)
        return SP_ERROR_INVALID_INPUT;
    if (!c.has_R0_rect)
        for (int i = 0; i < 9; i++)
            c.R0_rect[i] = i % 4 == 0;
    *out = c;
    return SP_OK;
}

sp_status sp_kitti_camera(const double P[12], sp_intrinsics *k, double t[3])
{
    if (!P || !k || !t)
        return SP_ERROR_INVALID_ARGUMENT;
    for (int i = 0; i < 12; i++)
        if (!isfinite(P[i]))
            return SP_ERROR_INVALID_INPUT;
    if (P[4] != 0 || P[8] != 0 || P[9] != 0 || P[10] != 1 || !(P[0] > 0) || !(P[5] > 0))
        return SP_ERROR_INVALID_INPUT;
    double fx = P[0], s = P[1], cx = P[2], fy = P[5], cy = P[6];
    /* K t = (P03, P13, P23) with K upper triangular */
    double tz = P[11];
    double ty = (P[7] - cy * tz) / fy;
    double tx = (P[3] - s * ty - cx * tz) / fx;
    *k = (sp_intrinsics){fx, fy, cx + 0.5, cy + 0.5, s};
    t[0] = tx;
    t[1] = ty;
    t[2] = tz;
    return SP_OK;
}

sp_status sp_kitti_labels_read(const char *path, sp_diagnostics *diag, sp_kitti_label **out,
                               size_t *count)
{
    if (!path || !diag || !out || !count)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    *count = 0;
    char *text;
    size_t len, pos = 0;
    int rc = read_all(path, diag, &text, &len);
    if (rc)
        return rc == -1 ? SP_ERROR_IO : SP_ERROR_INVALID_INPUT;
    sp_kitti_label *labels = NULL;
    size_t n = 0, cap = 0;
    int errors = 0, line = 0;
    char *s;
    while ((s = next_line(text, len, &pos))) {
        line++;
        char *tok[17];
        size_t nt = tokens(s, tok, 16);
        if (nt == 0)
            continue;
        if (nt != 15 && nt != 16) {
            sp__diag_addf(diag, path, line,
                          "expected 15 fields (type truncated occluded alpha left top right "
                          "bottom height width length x y z rotation_y) or 16 with a score, "
                          "found %zu",
                          nt > 16 ? (size_t)17 : nt);
            errors++;
            continue;
        }
        sp_kitti_label l;
        memset(&l, 0, sizeof l);
        l.line = line;
        if (strlen(tok[0]) >= sizeof l.type) {
            sp__diag_addf(diag, path, line, "type '%.40s...' is longer than %zu characters",
                          tok[0], sizeof l.type - 1);
            errors++;
            continue;
        }
        strcpy(l.type, tok[0]);
        double v[15];
        int bad = 0;
        for (size_t i = 1; i < nt && !bad; i++)
            if (sp__parse_double(tok[i], &v[i - 1]) != 0) {
                sp__diag_addf(diag, path, line, "field %zu ('%.40s') is not a number", i + 1,
                              tok[i]);
                bad = 1;
            }
        if (!bad && !((v[0] >= 0 && v[0] <= 1) || v[0] == -1)) {
            sp__diag_addf(diag, path, line, "truncated must be in [0, 1] (-1: unknown)");
            bad = 1;
        }
        if (!bad && !(v[1] == -1 || v[1] == 0 || v[1] == 1 || v[1] == 2 || v[1] == 3)) {
            sp__diag_addf(diag, path, line, "occluded must be 0, 1, 2 or 3 (-1: unknown)");
            bad = 1;
        }
        if (!bad && !(v[3] <= v[5] && v[4] <= v[6])) {
            sp__diag_addf(diag, path, line, "the box needs left <= right and top <= bottom");
            bad = 1;
        }
        if (bad) {
            errors++;
            continue;
        }
        l.truncated = v[0];
        l.occluded = (int)v[1];
        l.alpha = v[2];
        memcpy(l.box, v + 3, sizeof l.box);
        memcpy(l.dimensions, v + 7, sizeof l.dimensions);
        memcpy(l.location, v + 10, sizeof l.location);
        l.rotation_y = v[13];
        if (nt == 16) {
            l.score = v[14];
            l.has_score = 1;
        }
        if (sp__grow((void **)&labels, &cap, n + 1, sizeof *labels) != SP_OK) {
            free(text);
            free(labels);
            return SP_ERROR_OUT_OF_MEMORY;
        }
        labels[n++] = l;
    }
    free(text);
    if (errors) {
        free(labels);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = labels;
    *count = n;
    return SP_OK;
}

void sp_kitti_labels_free(sp_kitti_label *labels) { free(labels); }
