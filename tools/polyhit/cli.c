/*
 * cli.c - shared parsing and error reporting of the polyhit subcommands.
 */
#define _POSIX_C_SOURCE 200809L

#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void cli_error(const char *cmd, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "polyhit %s: ", cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

void cli_error_record(const char *cmd, const ph_error *err)
{
    char buf[PH_ERROR_MESSAGE_SIZE + PH_ERROR_FILE_SIZE + 64];
    fprintf(stderr, "polyhit %s: %s\n", cmd, ph_error_format(err, buf, sizeof buf));
}

bool cli_opt(int argc, char **argv, int *i, const char *name, const char **value, bool *bad,
             const char *cmd)
{
    const char *a = argv[*i];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return false;
    if (a[n] == '=') {
        *value = a + n + 1;
        return true;
    }
    if (a[n] != '\0')
        return false;
    if (*i + 1 >= argc) {
        cli_error(cmd, "option %s needs a value", name);
        *bad = true;
        *value = NULL;
        return true;
    }
    *value = argv[++*i];
    return true;
}

bool cli_parse_u64(const char *cmd, const char *what, const char *s, uint64_t lo, uint64_t hi,
                   uint64_t *out)
{
    char *end = NULL;
    errno = 0;
    if (!s || !*s || *s == '-' || *s == '+') {
        cli_error(cmd, "%s: '%s' is not a whole number", what, s ? s : "");
        return false;
    }
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end != '\0') {
        cli_error(cmd, "%s: '%s' is not a whole number", what, s);
        return false;
    }
    if (v < lo || v > hi) {
        cli_error(cmd, "%s: %llu is out of range (%llu to %llu)", what, v, (unsigned long long)lo,
                  (unsigned long long)hi);
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_int(const char *cmd, const char *what, const char *s, int lo, int hi, int *out)
{
    char *end = NULL;
    errno = 0;
    long v = s && *s ? strtol(s, &end, 10) : 0;
    if (!s || !*s || errno || *end != '\0') {
        cli_error(cmd, "%s: '%s' is not a whole number", what, s ? s : "");
        return false;
    }
    if (v < lo || v > hi) {
        cli_error(cmd, "%s: %ld is out of range (%d to %d)", what, v, lo, hi);
        return false;
    }
    *out = (int)v;
    return true;
}

bool cli_parse_float(const char *cmd, const char *what, const char *s, float *out)
{
    char *end = NULL;
    errno = 0;
    float v = s && *s ? strtof(s, &end) : 0.0f;
    if (!s || !*s || *end != '\0' || errno == ERANGE || !isfinite(v)) {
        cli_error(cmd, "%s: '%s' is not a finite number", what, s ? s : "");
        return false;
    }
    *out = v;
    return true;
}

bool cli_parse_floats(const char *cmd, const char *what, const char *s, float *out, int n)
{
    const char *p = s;
    for (int k = 0; k < n; k++) {
        while (*p == ' ' || *p == ',' || *p == '\t') p++;
        char *end = NULL;
        errno = 0;
        float v = strtof(p, &end);
        if (end == p || errno == ERANGE || !isfinite(v) ||
            (*end && *end != ' ' && *end != ',' && *end != '\t')) {
            cli_error(cmd, "%s: expected %d finite numbers in '%s'", what, n, s);
            return false;
        }
        out[k] = v;
        p = end;
    }
    while (*p == ' ' || *p == ',' || *p == '\t') p++;
    if (*p) {
        cli_error(cmd, "%s: expected %d numbers, found more in '%s'", what, n, s);
        return false;
    }
    return true;
}

bool cli_parse_rule(const char *cmd, const char *s, ph_fill_rule *rule)
{
    if (!strcmp(s, "evenodd") || !strcmp(s, "even-odd")) {
        *rule = PH_RULE_EVEN_ODD;
        return true;
    }
    if (!strcmp(s, "nonzero")) {
        *rule = PH_RULE_NONZERO;
        return true;
    }
    cli_error(cmd, "--rule: '%s' is not evenodd or nonzero", s);
    return false;
}

bool cli_load_mesh(const char *cmd, const char *path, ph_mesh *mesh)
{
    ph_error err = { 0 };
    if (ph_mesh_load_file(path, NULL, mesh, &err) != PH_OK) {
        if (!err.file[0])
            snprintf(err.file, sizeof err.file, "%s", path);
        cli_error_record(cmd, &err);
        return false;
    }
    /* A file without faces (an empty file is a valid empty OBJ) is almost
     * always a mistake, and every command would only print or write nothing. */
    if (mesh->face_count == 0) {
        cli_error(cmd, "%s: the mesh has no faces", path);
        ph_mesh_destroy(mesh);
        return false;
    }
    return true;
}

double cli_now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

bool cli_parse_quality(const char *cmd, const char *s, ph_build_quality *quality)
{
    static const char *const names[3] = { "default", "fast", "high" };
    static const ph_build_quality values[3] = { PH_BUILD_QUALITY_DEFAULT, PH_BUILD_QUALITY_FAST,
                                                PH_BUILD_QUALITY_HIGH };
    for (int i = 0; i < 3; i++)
        if (!strcmp(s, names[i])) {
            *quality = values[i];
            return true;
        }
    cli_error(cmd, "--quality: '%s' is not fast, default or high", s);
    return false;
}

bool cli_make_scene(const char *cmd, const ph_mesh *mesh, ph_fill_rule rule, ph_build_quality quality,
                    int threads, ph_scene **scene, double *build_ms)
{
    ph_error err = { 0 };
    ph_scene_options opt;
    memset(&opt, 0, sizeof opt);
    opt.rule = rule;
    opt.quality = quality;
    opt.thread_count = threads;
    *scene = NULL;
    if (ph_scene_create(&opt, scene, &err) != PH_OK ||
        ph_scene_add_mesh_shared(*scene, mesh, NULL, &err) != PH_OK) { /* the mesh outlives the commit */
        cli_error_record(cmd, &err);
        ph_scene_destroy(*scene);
        *scene = NULL;
        return false;
    }
    double t0 = cli_now_ms();
    if (ph_scene_commit(*scene, &err) != PH_OK) {
        cli_error_record(cmd, &err);
        ph_scene_destroy(*scene);
        *scene = NULL;
        return false;
    }
    if (build_ms)
        *build_ms = cli_now_ms() - t0;
    return true;
}

ph_aabb cli_mesh_bounds(const ph_mesh *mesh)
{
    ph_aabb b = { { INFINITY, INFINITY, INFINITY }, { -INFINITY, -INFINITY, -INFINITY } };
    for (size_t c = 0; c < mesh->corner_count; c++) {
        const float *p = mesh->positions + 3 * (size_t)mesh->corner_vertex[c];
        if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
            continue;
        b.lo.x = fminf(b.lo.x, p[0]); b.lo.y = fminf(b.lo.y, p[1]); b.lo.z = fminf(b.lo.z, p[2]);
        b.hi.x = fmaxf(b.hi.x, p[0]); b.hi.y = fmaxf(b.hi.y, p[1]); b.hi.z = fmaxf(b.hi.z, p[2]);
    }
    if (!(b.lo.x <= b.hi.x)) {
        ph_aabb unit = { { -1, -1, -1 }, { 1, 1, 1 } };
        return unit;
    }
    return b;
}
