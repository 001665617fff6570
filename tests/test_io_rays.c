/*
 * test_io_rays.c - ray, hit, occlusion and count files: binary and text round
 * trips, malformed input with file/line/offset in the message, I/O errors, no
 * partial files, and allocation failure.
 */
#define _POSIX_C_SOURCE 200809L
#include "io_common.h"

#include <polyhit/polyhit.h>

#include <sys/stat.h>
#include <unistd.h>

static char tmpdir[256];

static const char *tmp(const char *name)
{
    static char buf[512];
    snprintf(buf, sizeof buf, "%s/%s", tmpdir, name);
    return buf;
}

static ph_ray make_ray(int i)
{
    ph_ray r = { { (float)i * 0.1f, -1.5f, 3.25e-7f }, 0.0f, { 1.0f / 3.0f, (float)i, -2.0f }, INFINITY };
    if (i % 3 == 0) r.tmax = 1e30f;
    if (i % 5 == 0) r.dir.x = NAN; /* data, not an error */
    return r;
}

static bool same_ray(const ph_ray *a, const ph_ray *b)
{
    return !memcmp(a, b, sizeof *a);
}

/* Binary and text forms round-trip every bit of every ray, NaN included. */
static void test_rays_round_trip(void)
{
    ph_ray rays[50];
    for (int i = 0; i < 50; i++) rays[i] = make_ray(i);
    const char *names[2] = { "r.rays", "r.txt" };
    for (int k = 0; k < 2; k++) {
        ph_error err = { 0 };
        CHECK_EQ_INT(ph_rays_write_file(tmp(names[k]), rays, 50, &err), PH_OK);
        ph_ray *back = NULL;
        size_t n = 0;
        CHECK_EQ_INT(ph_rays_read_file(tmp(names[k]), NULL, &back, &n, &err), PH_OK);
        CHECK_EQ_INT(n, 50);
        int diff = 0;
        for (size_t i = 0; i < n && i < 50; i++) {
            if (k == 1 && isnan(rays[i].dir.x)) { /* text keeps NaN-ness, not the payload */
                diff += !isnan(back[i].dir.x);
                continue;
            }
            diff += !same_ray(&rays[i], &back[i]);
        }
        CHECK_EQ_INT(diff, 0);
        ph_array_free(NULL, back, n * sizeof *back);
    }
    struct stat st;
    CHECK(stat(tmp("r.rays"), &st) == 0 && st.st_size == 50 * 32);
}

/* The binary file is exactly the little-endian records of DESIGN.md. */
static void test_rays_binary_layout(void)
{
    unsigned char rec[32];
    float f[8] = { 1, 2, 3, 0.5f, 0, 0, -1, 100 };
    memcpy(rec, f, 32);
    ph_ray *r = NULL;
    size_t n = 0;
    CHECK_EQ_INT(ph_rays_parse(rec, 32, PH_FORM_BINARY, "x.rays", NULL, &r, &n, NULL), PH_OK);
    CHECK_EQ_INT(n, 1);
    CHECK(r && r->org.x == 1 && r->org.z == 3 && r->tmin == 0.5f && r->dir.z == -1 && r->tmax == 100);
    ph_array_free(NULL, r, n * sizeof *r);
}

/* Text rays: 6 or 8 numbers, comments and blank lines; errors name the line. */
static void test_rays_text(void)
{
    const char *txt = "# header\n\n0 0 1  0 0 -1\r\n0 0 1 0.5 0 0 -1 9 # comment\n";
    ph_ray *r = NULL;
    size_t n = 0;
    CHECK_EQ_INT(ph_rays_parse(txt, strlen(txt), PH_FORM_TEXT, "a.txt", NULL, &r, &n, NULL), PH_OK);
    CHECK_EQ_INT(n, 2);
    CHECK(r[0].tmin == 0.0f && isinf(r[0].tmax) && r[1].tmin == 0.5f && r[1].tmax == 9.0f);
    ph_array_free(NULL, r, n * sizeof *r);

    ph_error err = { 0 };
    char msg[512];
    const char *bad1 = "0 0 1 0 0 -1\n0 0 1 0 0\n";
    CHECK_EQ_INT(ph_rays_parse(bad1, strlen(bad1), PH_FORM_TEXT, "a.txt", NULL, &r, &n, &err), PH_ERROR_PARSE);
    CHECK(r == NULL && n == 0);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "a.txt:2:");
    CHECK_STR_CONTAINS(msg, "found 5");
    memset(&err, 0, sizeof err);
    const char *bad2 = "0 0 1 0 0 -1\n\n0 0 x 0 0 -1\n";
    CHECK_EQ_INT(ph_rays_parse(bad2, strlen(bad2), PH_FORM_TEXT, "b.txt", NULL, &r, &n, &err), PH_ERROR_PARSE);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "b.txt:3: 'x' is not a number");
    memset(&err, 0, sizeof err);
    const char *bad3 = "1 2 3 4 5 6 7 8 9\n";
    CHECK_EQ_INT(ph_rays_parse(bad3, strlen(bad3), PH_FORM_TEXT, "c.txt", NULL, &r, &n, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "more than 8");
}

/* A binary ray file whose size is not a multiple of 32 names the offset. */
static void test_rays_truncated(void)
{
    unsigned char buf[70] = { 0 };
    ph_ray *r = NULL;
    size_t n = 0;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_rays_parse(buf, 70, PH_FORM_BINARY, "t.rays", NULL, &r, &n, &err), PH_ERROR_PARSE);
    CHECK(err.offset == 64);
    char msg[512];
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "t.rays: byte 64");
    CHECK(r == NULL);
    CHECK_EQ_INT(ph_rays_parse(buf, 0, PH_FORM_BINARY, "e.rays", NULL, &r, &n, NULL), PH_OK);
    CHECK(n == 0 && r == NULL);
}

/* Hits: binary and text round trip, misses as the word "miss". */
static void test_hits_round_trip(void)
{
    ph_hit_record h[4] = { { 1.5f, 7, 0.25f, 0.5f }, { INFINITY, PH_FACE_NONE, 0, 0 },
                           { 1e-8f, 4294967294u, 1, 0 }, { 3, 0, 0, 0 } };
    const char *names[2] = { "h.hits", "h.TXT" };
    for (int k = 0; k < 2; k++) {
        CHECK_EQ_INT(ph_hits_write_file(tmp(names[k]), h, 4, NULL), PH_OK);
        ph_hit_record *back = NULL;
        size_t n = 0;
        CHECK_EQ_INT(ph_hits_read_file(tmp(names[k]), NULL, &back, &n, NULL), PH_OK);
        CHECK_EQ_INT(n, 4);
        CHECK(back && !memcmp(back, h, sizeof h));
        ph_array_free(NULL, back, n * sizeof *back);
    }
    const char *bad = "1 2 0 0\nmiss 3\n";
    ph_error err = { 0 };
    ph_hit_record *x = NULL;
    size_t n = 0;
    CHECK_EQ_INT(ph_hits_parse(bad, strlen(bad), PH_FORM_TEXT, "h.txt", NULL, &x, &n, &err), PH_ERROR_PARSE);
    CHECK_EQ_INT(err.line, 2);
    const char *badface = "1 -2 0 0\n";
    CHECK_EQ_INT(ph_hits_parse(badface, strlen(badface), PH_FORM_TEXT, "h.txt", NULL, &x, &n, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "not a face index");
}

/* Occlusion bytes and counts have the documented sizes. */
static void test_bytes_and_counts(void)
{
    uint8_t occ[3] = { 1, 0, 1 };
    uint32_t cnt[3] = { 3, 0, 1 };
    CHECK_EQ_INT(ph_bytes_write_file(tmp("o.occ"), occ, 3, NULL), PH_OK);
    CHECK_EQ_INT(ph_counts_write_file(tmp("c.counts"), cnt, 3, NULL), PH_OK);
    struct stat st;
    CHECK(stat(tmp("o.occ"), &st) == 0 && st.st_size == 3);
    CHECK(stat(tmp("c.counts"), &st) == 0 && st.st_size == 12);
    CHECK_EQ_INT(ph_counts_write_file(tmp("c.txt"), cnt, 3, NULL), PH_OK);
    FILE *f = fopen(tmp("c.txt"), "r");
    char line[64] = { 0 };
    CHECK(f && fgets(line, sizeof line, f) && !strcmp(line, "3\n"));
    if (f) fclose(f);
}

/* Missing files, directories and unwritable paths fail clearly, and a failed
 * write leaves neither the target nor a temporary file behind. */
static void test_io_errors(void)
{
    ph_error err = { 0 };
    ph_ray *r = NULL;
    size_t n = 0;
    char msg[512];
    CHECK_EQ_INT(ph_rays_read_file(tmp("nonexistent.rays"), NULL, &r, &n, &err), PH_ERROR_IO);
    ph_error_format(&err, msg, sizeof msg);
    CHECK_STR_CONTAINS(msg, "nonexistent.rays: cannot open");
    memset(&err, 0, sizeof err);
    CHECK_EQ_INT(ph_rays_read_file(tmpdir, NULL, &r, &n, &err), PH_ERROR_IO);
    CHECK_STR_CONTAINS(err.message, "directory");
    ph_ray one = make_ray(1);
    memset(&err, 0, sizeof err);
    CHECK_EQ_INT(ph_rays_write_file(tmpdir, &one, 1, &err), PH_ERROR_IO);
    memset(&err, 0, sizeof err);
    CHECK_EQ_INT(ph_rays_write_file(tmp("no/such/dir/x.rays"), &one, 1, &err), PH_ERROR_IO);
    CHECK_STR_CONTAINS(err.message, "cannot create");
    /* Nothing but the files the other tests made is left in the directory. */
    char cmd[600];
    snprintf(cmd, sizeof cmd, "ls %s | grep -c tmp > /dev/null", tmpdir);
    CHECK(system(cmd) != 0);
}

/* Allocation failure at every allocation of a text parse: a clean
 * PH_ERROR_OUT_OF_MEMORY, every block freed, and success once memory is back. */

static void test_alloc_failure(void)
{
    char txt[20000];
    size_t len = 0;
    for (int i = 0; i < 600; i++)
        len += (size_t)snprintf(txt + len, sizeof txt - len, "%d 0 1 0 0 -1\n", i);
    int ok_after = 0, bad = 0;
    for (long k = 1; k <= 40; k++) { /* fail the k-th allocation */
        counting_alloc c = { 0, k, 0, 0, 0 };
        ph_allocator a = ca_hooks(&c, 1);
        ph_ray *r = NULL;
        size_t n = 0;
        ph_error err = { 0 };
        ph_status st = ph_rays_parse(txt, len, PH_FORM_TEXT, "m.txt", &a, &r, &n, &err);
        if (st == PH_OK) {
            ok_after++;
            bad += n != 600;
            ph_array_free(&a, r, n * sizeof *r);
        } else {
            bad += st != PH_ERROR_OUT_OF_MEMORY || r != NULL;
        }
        bad += c.live != 0 || c.bad_sizes != 0;
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(ok_after > 0);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/ph_test_rays_XXXXXX");
    if (!mkdtemp(tmpdir)) return 1;
    RUN(test_rays_round_trip);
    RUN(test_rays_binary_layout);
    RUN(test_rays_text);
    RUN(test_rays_truncated);
    RUN(test_hits_round_trip);
    RUN(test_bytes_and_counts);
    RUN(test_io_errors);
    RUN(test_alloc_failure);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    if (system(cmd) != 0) return 1;
    return test_report();
}
