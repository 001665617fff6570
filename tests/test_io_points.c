/*
 * test_io_points.c - points files: binary and text round trips, the binary
 * layout, malformed input with file/line/offset in the message, and
 * allocation failure during a text parse.
 */
#define _POSIX_C_SOURCE 200809L
#include "io_common.h"

#include <polyhit/polyhit.h>

#include <math.h>
#include <sys/stat.h>
#include <unistd.h>

static char tmpdir[256];

static const char *tmp(const char *name)
{
    static char buf[512];
    snprintf(buf, sizeof buf, "%s/%s", tmpdir, name);
    return buf;
}

/* Both forms give back every bit of every point (text uses 9 digits). */
static void test_round_trip(void)
{
    ph_vec3 pts[40];
    for (int i = 0; i < 40; i++)
        pts[i] = (ph_vec3){ (float)i / 3.0f, -1.0f / (float)(i + 1), 3.25e-7f * (float)i };
    const char *names[2] = { "p.pts", "p.txt" };
    for (int k = 0; k < 2; k++) {
        ph_error err = { 0 };
        CHECK_EQ_INT(ph_points_write_file(tmp(names[k]), pts, 40, &err), PH_OK);
        ph_vec3 *back = NULL;
        size_t n = 0;
        CHECK_EQ_INT(ph_points_read_file(tmp(names[k]), NULL, &back, &n, &err), PH_OK);
        CHECK_EQ_INT(n, 40);
        CHECK(back && !memcmp(back, pts, sizeof pts));
        ph_array_free(NULL, back, n * sizeof *back);
    }
    struct stat st;
    CHECK(stat(tmp("p.pts"), &st) == 0 && st.st_size == 40 * 12);
}

/* The binary form is three little-endian float32 a point, nothing else. */
static void test_binary_layout(void)
{
    const unsigned char raw[24] = { 0, 0, 0x80, 0x3f, 0, 0, 0, 0x40, 0, 0, 0x40, 0xc0,
                                    0, 0, 0, 0, 0, 0, 0x80, 0x7f, 0, 0, 0, 0 };
    ph_vec3 *p = NULL;
    size_t n = 0;
    CHECK_EQ_INT(ph_points_parse(raw, sizeof raw, PH_FORM_BINARY, "x", NULL, &p, &n, NULL), PH_OK);
    CHECK_EQ_INT(n, 2);
    CHECK(p && p[0].x == 1.0f && p[0].y == 2.0f && p[0].z == -3.0f);
    CHECK(p && p[1].x == 0.0f && isinf(p[1].y) && p[1].z == 0.0f);
    ph_array_free(NULL, p, n * sizeof *p);
    /* Empty input: no points, no allocation. */
    CHECK_EQ_INT(ph_points_parse(raw, 0, PH_FORM_BINARY, "x", NULL, &p, &n, NULL), PH_OK);
    CHECK(p == NULL && n == 0);
}

/* Malformed input is a parse error naming the file and the line or byte. */
static void test_errors(void)
{
    ph_vec3 *p = (ph_vec3 *)1;
    size_t n = 9;
    ph_error err = { 0 };
    char msg[512];
    const unsigned char raw[30] = { 0 };
    CHECK_EQ_INT(ph_points_parse(raw, 30, PH_FORM_BINARY, "t.pts", NULL, &p, &n, &err), PH_ERROR_PARSE);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "t.pts: byte 24");
    CHECK_STR_CONTAINS(msg, "not a multiple of 12");
    CHECK(p == NULL && n == 0);
    const char *two = "1 2 3\n# comment\n\n4 5\n";
    CHECK_EQ_INT(ph_points_parse(two, strlen(two), PH_FORM_TEXT, "a.txt", NULL, &p, &n, &err),
                 PH_ERROR_PARSE);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "a.txt:4:");
    CHECK_STR_CONTAINS(msg, "found 2");
    const char *four = "1 2 3 4\n";
    CHECK_EQ_INT(ph_points_parse(four, strlen(four), PH_FORM_TEXT, "b.txt", NULL, &p, &n, &err),
                 PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "more than 3");
    const char *word = "1 2 3\n1 x 3\n";
    CHECK_EQ_INT(ph_points_parse(word, strlen(word), PH_FORM_TEXT, "c.txt", NULL, &p, &n, &err),
                 PH_ERROR_PARSE);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "c.txt:2: 'x' is not a number");
    CHECK(p == NULL && n == 0);
    CHECK_EQ_INT(ph_points_read_file(tmp("missing.pts"), NULL, &p, &n, &err), PH_ERROR_IO);
    CHECK_STR_CONTAINS(err.message, "cannot open");
    CHECK_EQ_INT(ph_points_parse(NULL, 3, PH_FORM_TEXT, NULL, NULL, &p, &n, &err),
                 PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_points_write_file(tmp("x.pts"), NULL, 2, &err), PH_ERROR_INVALID_ARGUMENT);
}


/* Allocation failure at every allocation of a parse: a clean
 * PH_ERROR_OUT_OF_MEMORY, nothing left allocated, success once memory is back. */
static void test_alloc_failure(void)
{
    char txt[20000] = { 0 };
    size_t len = 0;
    for (int i = 0; i < 700; i++)
        len += (size_t)snprintf(txt + len, sizeof txt - len, "%d 0.5 -1\n", i);
    int ok_after = 0, bad = 0;
    for (long k = 1; k <= 40; k++) { /* fail the k-th allocation */
        for (int form = 0; form < 2; form++) {
            counting_alloc c = { 0, k, 0, 0, 0 };
            ph_allocator a = ca_hooks(&c, 1);
            ph_vec3 *p = NULL;
            size_t n = 0;
            ph_error err = { 0 };
            ph_status st = form ? ph_points_parse(txt, len, PH_FORM_TEXT, "m.txt", &a, &p, &n, &err)
                                : ph_points_parse(txt, 12 * 700, PH_FORM_BINARY, "m", &a, &p, &n, &err);
            if (st == PH_OK) {
                ok_after++;
                bad += n != 700;
                ph_array_free(&a, p, n * sizeof *p);
            } else {
                bad += st != PH_ERROR_OUT_OF_MEMORY || p != NULL;
            }
            bad += c.live != 0 || c.bad_sizes != 0;
        }
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(ok_after > 0);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/ph_test_points_XXXXXX");
    if (!mkdtemp(tmpdir)) return 1;
    RUN(test_round_trip);
    RUN(test_binary_layout);
    RUN(test_errors);
    RUN(test_alloc_failure);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0) return 1;
    return test_report();
}
