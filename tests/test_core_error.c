/*
 * test_core_error.c - the error record: a reused record never shows a stale
 * location, binary errors at byte 0 show their offset, and ph_error_format's
 * forms.
 */
#include "test.h"

#include <polyhit/polyhit.h>

#include "core/internal.h"

/* A record reused after a located error carries no file, line or offset. */
static void test_set_clears_location(void)
{
    ph_error err;
    memset(&err, 0, sizeof err);
    ph__error_at(&err, PH_ERROR_PARSE, "a.obj", 12, 3, PH__NO_OFFSET, "bad");
    CHECK_EQ_INT(err.line, 12);
    ph__error_set(&err, PH_ERROR_INVALID_ARGUMENT, "later");
    CHECK(err.file[0] == '\0');
    CHECK_EQ_INT(err.line, 0);
    CHECK_EQ_INT(err.column, 0);
    CHECK(!err.has_offset);
    char buf[256];
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "later") == 0);
}

/* The same through public calls: a parse error with a line, then a NULL-argument error. */
static void test_public_reuse(void)
{
    ph_error err;
    memset(&err, 0, sizeof err);
    ph_mesh m;
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = "x.obj";
    CHECK(ph_mesh_load_obj_memory("v 1 2\n", 6, &opt, &m, &err) == PH_ERROR_PARSE);
    CHECK_EQ_INT(err.line, 1);
    CHECK(ph_mesh_load_obj_memory("v 1 2 3\n", 8, &opt, NULL, &err) == PH_ERROR_INVALID_ARGUMENT);
    CHECK(err.file[0] == '\0');
    CHECK_EQ_INT(err.line, 0);
    char buf[256];
    ph_error_format(&err, buf, sizeof buf);
    CHECK(strstr(buf, "x.obj") == NULL);
}

/* A binary error at byte 0 names byte 0, with and without a file. */
static void test_offset_zero(void)
{
    ph_error err;
    memset(&err, 0, sizeof err);
    char buf[256];
    ph__error_at(&err, PH_ERROR_PARSE, "m.stl", 0, 0, 0, "bad header");
    CHECK(err.has_offset);
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "m.stl: byte 0: bad header") == 0);
    ph__error_at(&err, PH_ERROR_PARSE, NULL, 0, 0, 0, "bad header");
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "byte 0: bad header") == 0);
    ph__error_at(&err, PH_ERROR_PARSE, "m.stl", 0, 0, PH__NO_OFFSET, "bad");
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "m.stl: bad") == 0);
    /* A short hit file: its incomplete record starts at byte 0. */
    ph_hit_record *hits = NULL;
    size_t n = 0;
    CHECK(ph_hits_parse("abc", 3, PH_FORM_BINARY, "h.bin", NULL, &hits, &n, &err) == PH_ERROR_PARSE);
    CHECK(err.has_offset);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), "h.bin: byte 0:");
}

/* A text error names the line; file and line override the offset. */
static void test_format_forms(void)
{
    ph_error err;
    memset(&err, 0, sizeof err);
    char buf[256];
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "no error") == 0);
    ph__error_at(&err, PH_ERROR_PARSE, "a.off", 7, 0, PH__NO_OFFSET, "oops");
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "a.off:7: oops") == 0);
    ph__error_at(&err, PH_ERROR_PARSE, "", 7, 0, PH__NO_OFFSET, "oops");
    CHECK(strcmp(ph_error_format(&err, buf, sizeof buf), "line 7: oops") == 0);
    /* A long path keeps its tail. */
    char path[600];
    memset(path, 'd', sizeof path);
    memcpy(path + sizeof path - 8, "/m.obj", 7);
    ph__error_at(&err, PH_ERROR_IO, path, 0, 0, PH__NO_OFFSET, "x");
    CHECK_STR_CONTAINS(err.file, "/m.obj");
    CHECK(strlen(err.file) == PH_ERROR_FILE_SIZE - 1);
}

int main(void)
{
    RUN(test_set_clears_location);
    RUN(test_public_reuse);
    RUN(test_offset_zero);
    RUN(test_format_forms);
    return test_report();
}
