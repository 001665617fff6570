/*
 * test_io_mesh.c - what the loaders share: format detection and dispatch,
 * reading files (I/O errors name the path, a directory is an error), the
 * validation of hand-filled meshes, destroy, and the number parser (exact
 * where Clinger's fast path applies, close elsewhere, locale-independent).
 */
#include "io_common.h"

#include "io/internal.h"

#include <locale.h>

static const char *tri_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
static const char *tri_off = "# c\nOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
static const char *tri_ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                             "property float y\nproperty float z\nelement face 1\n"
                             "property list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
static const char *tri_stl = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
                             "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

/* Content decides first, then the name; unknown content and name: AUTO. */
static void test_detect(void)
{
    CHECK_EQ_INT(ph_mesh_detect_format(tri_obj, strlen(tri_obj), NULL), PH_MESH_FORMAT_OBJ);
    CHECK_EQ_INT(ph_mesh_detect_format(tri_off, strlen(tri_off), NULL), PH_MESH_FORMAT_OFF);
    CHECK_EQ_INT(ph_mesh_detect_format("CNOFF\n", 6, NULL), PH_MESH_FORMAT_OFF);
    CHECK_EQ_INT(ph_mesh_detect_format(tri_ply, strlen(tri_ply), "x.stl"), PH_MESH_FORMAT_PLY);
    CHECK_EQ_INT(ph_mesh_detect_format(tri_stl, strlen(tri_stl), NULL), PH_MESH_FORMAT_STL);
    CHECK_EQ_INT(ph_mesh_detect_format("# only a comment\n", 17, "a.Obj"), PH_MESH_FORMAT_OBJ);
    CHECK_EQ_INT(ph_mesh_detect_format("3 1 0\n", 6, "a.OFF"), PH_MESH_FORMAT_OFF);
    CHECK_EQ_INT(ph_mesh_detect_format("hello", 5, "a.txt"), PH_MESH_FORMAT_AUTO);
    CHECK_EQ_INT(ph_mesh_detect_format(NULL, 0, NULL), PH_MESH_FORMAT_AUTO);
    unsigned char bin[84 + 50] = { 0 };
    bin[80] = 1;
    CHECK_EQ_INT(ph_mesh_detect_format(bin, sizeof bin, NULL), PH_MESH_FORMAT_STL);
}

/* ph_mesh_load_memory loads each format, honours a forced format, and
 * refuses what it cannot tell. */
static void test_load_memory(void)
{
    const char *srcs[4] = { tri_obj, tri_off, tri_ply, tri_stl };
    for (int i = 0; i < 4; i++) {
        ph_mesh m;
        ph_error err = { 0 };
        CHECK_EQ_INT(ph_mesh_load_memory(srcs[i], strlen(srcs[i]), NULL, &m, &err), PH_OK);
        CHECK_EQ_INT(m.vertex_count, 3);
        CHECK_EQ_INT(m.face_count, 1);
        ph_mesh_destroy(&m);
    }
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.format = PH_MESH_FORMAT_OFF;
    opt.file_name = "forced";
    ph_mesh m;
    ph_error err = { 0 };
    char buf[600];
    CHECK_EQ_INT(ph_mesh_load_memory(tri_obj, strlen(tri_obj), &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), "forced:1: not an OFF file");
    opt.format = PH_MESH_FORMAT_AUTO;
    opt.file_name = "mystery.bin";
    CHECK_EQ_INT(ph_mesh_load_memory("hello", 5, &opt, &m, &err), PH_ERROR_UNSUPPORTED);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf),
                       "mystery.bin: cannot tell the mesh format");
    CHECK(mesh_is_zero(&m));
}

/* I/O errors name the path and the reason; a directory is an error. */
static void test_file_errors(void)
{
    ph_mesh m;
    ph_error err = { 0 };
    char buf[600];
    CHECK_EQ_INT(ph_mesh_load_file(PH_TEST_DATA_DIR "/no_such_file.obj", NULL, &m, &err),
                 PH_ERROR_IO);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), "no_such_file.obj");
    CHECK_STR_CONTAINS(err.message, "cannot open");
    CHECK(mesh_is_zero(&m));
    CHECK_EQ_INT(ph_mesh_load_file(PH_TEST_DATA_DIR, NULL, &m, &err), PH_ERROR_IO);
    CHECK_STR_CONTAINS(err.message, "is a directory");
    CHECK_EQ_INT(ph_mesh_load_file(NULL, NULL, &m, &err), PH_ERROR_INVALID_ARGUMENT);
    /* a parse error in a file names the file's path */
    CHECK_EQ_INT(ph_mesh_load_file(PH_SOURCE_DIR "/CMakeLists.txt", NULL, &m, &err),
                 PH_ERROR_UNSUPPORTED);
}

/* A file with an unknown extension is recognised by content. */
static void test_file_content_fallback(void)
{
    /* in the working directory, which CTest sets to the build tree */
    const char *path = "test_io_mesh_content.dat";
    FILE *f;
    f = fopen(path, "wb");
    CHECK(f != NULL);
    if (!f)
        return;
    fwrite(tri_ply, 1, strlen(tri_ply), f);
    fclose(f);
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_file(path, NULL, &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 1);
    ph_mesh_destroy(&m);
    remove(path);
}

/* Hand-filled meshes: each kind of inconsistency is named. */
static void test_validate(void)
{
    float pos[12] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0 };
    uint32_t off[3] = { 0, 3, 7 };
    uint32_t cv[7] = { 0, 1, 2, 0, 2, 3, 1 };
    ph_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = 4;
    m.positions = pos;
    m.face_count = 2;
    m.face_offsets = off;
    m.corner_count = 7;
    m.corner_vertex = cv;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    cv[5] = 57;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "corner 5 (face 1): vertex index 57 out of range (4 vertices)");
    cv[5] = 3;
    off[1] = 2;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face 0: offsets 0 to 2");
    off[1] = 8;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face 1: offsets 8 to 7");
    off[1] = 3;
    off[2] = 6;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face_offsets[2] is 6, but corner_count is 7");
    off[2] = 7;
    off[0] = 1;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face_offsets[0] is 1");
    off[0] = 0;
    float nrm[6] = { 0 };
    m.normals = nrm;
    m.normal_count = 2;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "per-vertex normals: 2 normals for 4 vertices");
    uint32_t cn[7] = { 0, 1, PH_INDEX_NONE, 0, 0, 0, 2 };
    m.corner_normal = cn;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "corner_normal 6: index 2 out of range (2)");
    cn[6] = 1;
    uint32_t fg[2] = { 0, 1 };
    char *names[1] = { "a" };
    m.group_names = names;
    m.group_count = 1;
    m.face_group = fg;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "face_group 1: index 1 out of range (1)");
    fg[1] = PH_INDEX_NONE;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    m.positions = NULL;
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "positions is NULL");
    CHECK_EQ_INT(ph_mesh_validate(NULL, &err), PH_ERROR_INVALID_ARGUMENT);
}

static int parses_to(const char *s, double want)
{
    double v;
    bool integer;
    return ph__parse_number(s, strlen(s), &v, &integer) && v == want;
}

/* The fast path is exact; long mantissas and far exponents are within a
 * few ulps; junk is refused; the token need not be NUL-terminated. */
static void test_numbers(void)
{
    CHECK(parses_to("0.1", 0.1));
    CHECK(parses_to("-2.5e-3", -2.5e-3));
    CHECK(parses_to("123456789", 123456789.0));
    CHECK(parses_to("1e22", 1e22));
    CHECK(parses_to(".5", 0.5));
    CHECK(parses_to("5.", 5.0));
    CHECK(parses_to("+0", 0.0));
    double v;
    bool integer;
    CHECK(ph__parse_number("0.000000000000000000000000000001", 32, &v, &integer));
    CHECK_NEAR(v / 1e-30, 1.0, 1e-15);
    CHECK(ph__parse_number("123456789012345678901234567890", 30, &v, &integer) && integer);
    CHECK_NEAR(v / 1.2345678901234568e29, 1.0, 1e-15);
    CHECK(ph__parse_number("1.7976931348623157e308", 22, &v, &integer));
    CHECK_NEAR(v / 1.7976931348623157e308, 1.0, 1e-15);
    CHECK(ph__parse_number("4.9e-324", 8, &v, &integer) && v > 0 && v < 1e-323);
    CHECK(ph__parse_number("2.2250738585072014e-308", 23, &v, &integer));
    CHECK_NEAR(v / 2.2250738585072014e-308, 1.0, 1e-15);
    CHECK(ph__parse_number("1e400", 5, &v, &integer) && isinf(v));
    CHECK(ph__parse_number("1e-400", 6, &v, &integer) && v == 0.0);
    CHECK(ph__parse_number("1e99999999999", 13, &v, &integer) && isinf(v));
    CHECK(ph__parse_number("-NaN", 4, &v, &integer) && isnan(v) && !integer);
    CHECK(ph__parse_number("42", 2, &v, &integer) && integer);
    CHECK(ph__parse_number("42.0", 4, &v, &integer) && !integer);
    /* a prefix of a longer buffer: only the first 3 bytes count */
    CHECK(ph__parse_number("1.59", 3, &v, &integer) && v == 1.5);
    const char *bad[] = { "", "-", ".", "e5", "1e", "1e+", "1.2.3", "0x10", "1,5", "nanx", "--1",
                          "1 ", "in" };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(!ph__parse_number(bad[i], strlen(bad[i]), &v, &integer));
    int64_t k;
    CHECK(ph__parse_int("-9223372036854775808", 20, &k) && k == INT64_MIN);
    CHECK(!ph__parse_int("9223372036854775808", 19, &k));
    CHECK(ph__parse_int("+17", 3, &k) && k == 17);
    CHECK(!ph__parse_int("1.0", 3, &k));
}

/* With a locale whose decimal point is a comma, files still read '.' (the
 * test skips itself where no such locale is installed). */
static void test_locale(void)
{
    const char *names[] = { "de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "de_DE" };
    const char *set = NULL;
    for (size_t i = 0; i < 4 && !set; i++)
        set = setlocale(LC_NUMERIC, names[i]);
    if (!set) {
        printf("test_locale: no comma-decimal locale installed; skipped\n");
        return;
    }
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_text(ph_mesh_load_obj_memory, "v 0.5 1.25 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
                           "t.obj", &m, &err), PH_OK);
    CHECK_NEAR(m.positions[1], 1.25, 0);
    ph_mesh_destroy(&m);
    setlocale(LC_NUMERIC, "C");
}

/* Destroy is NULL-safe, zeroes the struct, and can run twice. */
static void test_destroy(void)
{
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_text(ph_mesh_load_obj_memory, tri_obj, "t.obj", &m, &err), PH_OK);
    ph_mesh_destroy(&m);
    CHECK(mesh_is_zero(&m));
    ph_mesh_destroy(&m);
    ph_mesh_destroy(NULL);
}

int main(void)
{
    RUN(test_detect);
    RUN(test_load_memory);
    RUN(test_file_errors);
    RUN(test_file_content_fallback);
    RUN(test_validate);
    RUN(test_numbers);
    RUN(test_locale);
    RUN(test_destroy);
    return test_report();
}
