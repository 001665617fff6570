/*
 * test_io_off.c - the OFF loader: the header variants and what each adds per
 * vertex, face colours in both scales, comments, the header-count checks that
 * run before any allocation, the messages of malformed input, and clean
 * failure at every allocation.
 */
#include "io_common.h"

static ph_status load_off(const char *text, ph_mesh *m, ph_error *err)
{
    return load_text(ph_mesh_load_off_memory, text, "t.off", m, err);
}

/* Plain OFF with comments anywhere and faces of several degrees. */
static void test_plain(void)
{
    const char *src = "# leading comment\n"
                      "OFF\n"
                      "# counts next\n"
                      "6 3 0   # vertices faces edges\n"
                      "0 0 0\n1 0 0\n1 1 0 # a comment after a vertex\n0 1 0\n\n2 0 0\n2 1 0\n"
                      "3 0 1 2\n"
                      "4 0 1 2 3\n"
                      "5 0 1 4 5 2\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_off(src, &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 6);
    CHECK_EQ_INT(m.face_count, 3);
    CHECK_EQ_INT(m.corner_count, 12);
    CHECK_EQ_INT(FACE_DEGREE(m, 2), 5);
    CHECK_EQ_INT(m.corner_vertex[3 + 4 + 3], 5);
    CHECK_NEAR(m.positions[3 * 4], 2.0, 0);
    CHECK(!m.vertex_colors && !m.face_colors && !m.normals && !m.uvs);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);
}

/* Face colours: integers mean 0..255, floats 0..1, an alpha is dropped, a
 * colour-map index is ignored, uncoloured faces get the default. */
static void test_face_colors(void)
{
    const char *src = "OFF\n3 4 0\n0 0 0\n1 0 0\n0 1 0\n"
                      "3 0 1 2 255 0 51\n"
                      "3 0 1 2 0.5 0.25 1.0 0.75\n"
                      "3 0 1 2\n"
                      "3 0 1 2 7\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_off(src, &m, &err), PH_OK);
    CHECK(m.face_colors != NULL);
    CHECK_NEAR(m.face_colors[0], 1.0, 1e-7);
    CHECK_NEAR(m.face_colors[2], 0.2, 1e-7);
    CHECK_NEAR(m.face_colors[3], 0.5, 0);
    CHECK_NEAR(m.face_colors[4], 0.25, 0);
    CHECK_NEAR(m.face_colors[6], PH_MESH_DEFAULT_COLOR, 0);
    CHECK_NEAR(m.face_colors[9], PH_MESH_DEFAULT_COLOR, 0);
    ph_mesh_destroy(&m);
}

/* COFF: per-vertex colours, RGB or RGBA, either scale. */
static void test_coff(void)
{
    const char *src = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 1.0 0\n0 1 0 0 0 0.5 1\n"
                      "3 0 1 2\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_off(src, &m, &err), PH_OK);
    CHECK(m.vertex_colors != NULL);
    CHECK_NEAR(m.vertex_colors[0], 1.0, 0);
    CHECK_NEAR(m.vertex_colors[4], 1.0, 0);
    CHECK_NEAR(m.vertex_colors[8], 0.5, 0);
    CHECK_NEAR(m.positions[3], 1.0, 0);
    ph_mesh_destroy(&m);
}

/* NOFF, STOFF and the combination STCNOFF put normals, colours and texture
 * coordinates in that order after x y z; normals and uvs are per vertex. */
static void test_noff_stoff(void)
{
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_off("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0.6 0.8\n3 0 1 2\n",
                          &m, &err), PH_OK);
    CHECK_EQ_INT(m.normal_count, 3);
    CHECK(m.normals && !m.corner_normal);
    CHECK_NEAR(m.normals[7], 0.6, 1e-7);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);

    CHECK_EQ_INT(load_off("STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1 2\n", &m, &err),
                 PH_OK);
    CHECK_EQ_INT(m.uv_count, 3);
    CHECK(m.uvs && !m.corner_uv);
    CHECK_NEAR(m.uvs[5], 1.0, 0);
    ph_mesh_destroy(&m);

    CHECK_EQ_INT(load_off("STCNOFF\n3 1\n"
                          "0 0 0  0 0 1  255 0 0  0.25 0.5\n"
                          "1 0 0  0 0 1  0 255 0 255  1 0\n"
                          "0 1 0  0 0 1  0 0 255  0 1\n"
                          "3 0 1 2\n", &m, &err), PH_OK);
    CHECK_EQ_INT(m.normal_count, 3);
    CHECK_EQ_INT(m.uv_count, 3);
    CHECK(m.vertex_colors != NULL);
    CHECK_NEAR(m.uvs[1], 0.5, 0);
    CHECK_NEAR(m.uvs[2], 1.0, 0);
    CHECK_NEAR(m.vertex_colors[4], 1.0, 0);
    CHECK_NEAR(m.normals[2], 1.0, 0);
    ph_mesh_destroy(&m);

    /* CNOFF, the counts on the header line, no edge count */
    CHECK_EQ_INT(load_off("CNOFF 3 1\n0 0 0 0 0 1 1 1 1\n1 0 0 0 0 1 1 1 1\n"
                          "0 1 0 0 0 1 1 1 1\n3 2 1 0\n", &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 1);
    CHECK_EQ_INT(m.corner_vertex[0], 2);
    ph_mesh_destroy(&m);
}

/* A file from tests/data: the quad-and-hexagon mesh, read by path. */
static void test_file(void)
{
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_file(PH_TEST_DATA_DIR "/hexquad.off", NULL, &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 10);
    CHECK_EQ_INT(m.face_count, 3);
    CHECK_EQ_INT(FACE_DEGREE(m, 0), 6);
    CHECK_EQ_INT(FACE_DEGREE(m, 1), 4);
    CHECK_EQ_INT(FACE_DEGREE(m, 2), 4);
    CHECK(m.face_colors != NULL);
    CHECK_NEAR(m.face_colors[3 * 1 + 1], 1.0, 0);
    ph_mesh_destroy(&m);
}

/* Counts the input cannot hold fail before anything is allocated for them. */
static void test_claimed_counts(void)
{
    counting_alloc c = { 0, 0, 0, 0, 0 };
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator = ca_hooks(&c, 1);
    opt.file_name = "huge.off";
    const char *src = "OFF\n1000 1099511627 0\n0 0 0\n";
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_off_memory(src, strlen(src), &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "claims 1000 vertices and 1099511627 faces");
    CHECK(c.calls <= 1); /* only the builder's first offset */
    CHECK_EQ_INT(c.live, 0);
    /* 2^40 faces: beyond the documented limit */
    const char *big = "OFF\n3 1099511627776 0\n";
    CHECK_EQ_INT(ph_mesh_load_off_memory(big, strlen(big), &opt, &m, &err), PH_ERROR_LIMIT);
    CHECK_STR_CONTAINS(err.message, "1099511627776 face");
    CHECK_EQ_INT(c.live, 0);
}

static void test_errors(void)
{
    loader_fn f = ph_mesh_load_off_memory;
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", PH_ERROR_PARSE,
                 "t.in:6: face index 3 out of range (3 vertices)");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", PH_ERROR_PARSE,
                 "t.in:6: face index -1 out of range");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", PH_ERROR_PARSE,
                 "t.in:6: face 0 has 2 vertices (at least 3 needed)");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n70000 0 1 2\n", PH_ERROR_LIMIT,
                 "t.in:6: face 0 has 70000 vertices (at most 65535)");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:6: face 0: the line ends after 3 of its 4 vertex indices");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:4: vertex 1 has 2 numbers, expected 3");
    expect_error(f, "COFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:3: vertex 0 has 3 numbers, expected 3 + 3 or 4 colour components");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 zz\n0 1 0\n3 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:4: malformed number 'zz' in vertex 1");
    expect_error(f, "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n                 \n", PH_ERROR_PARSE,
                 "expected 2 faces, the file ends after 1");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1\n", PH_ERROR_PARSE,
                 "t.in:6: face 0: a colour needs 3 or 4 components, got 2");
    expect_error(f, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1 1 1 1\n", PH_ERROR_PARSE,
                 "unexpected '1' after the vertex indices");
    expect_error(f, "OFF\n3 x 0\n", PH_ERROR_PARSE, "t.in:2: malformed face count 'x'");
    expect_error(f, "OFF\n3\n", PH_ERROR_PARSE, "t.in:2: missing face count");
    expect_error(f, "OFF\n3 1 0 9\n", PH_ERROR_PARSE, "t.in:2: unexpected '9' after the counts");
    expect_error(f, "PLY\n", PH_ERROR_PARSE, "t.in:1: not an OFF file");
    expect_error(f, "", PH_ERROR_PARSE, "empty file");
    expect_error(f, "4OFF\n1 0 0\n0 0 0 1\n", PH_ERROR_UNSUPPORTED, "t.in:1: '4OFF': only 3D");
    expect_error(f, "nOFF\n3\n1 0 0\n0 0 0\n", PH_ERROR_UNSUPPORTED, "'nOFF'");
    expect_error(f, "OFF BINARY\n", PH_ERROR_UNSUPPORTED, "binary OFF");
}

/* A file without the optional header keyword starts with its counts. */
static void test_headerless(void)
{
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_off("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 1);
    ph_mesh_destroy(&m);
}

static void test_alloc_sweep(void)
{
    const char *src = "COFF\n5 3 0\n0 0 0 1 0 0\n1 0 0 1 0 0\n1 1 0 1 0 0\n0 1 0 1 0 0\n"
                      "2 2 2 1 0 0\n3 0 1 2 255 0 0\n4 0 1 2 3\n5 0 1 2 3 4 0.5 0.5 0.5\n";
    CHECK(alloc_sweep(ph_mesh_load_off_memory, src, strlen(src), NULL) > 5);
}

int main(void)
{
    RUN(test_plain);
    RUN(test_face_colors);
    RUN(test_coff);
    RUN(test_noff_stoff);
    RUN(test_file);
    RUN(test_claimed_counts);
    RUN(test_errors);
    RUN(test_headerless);
    RUN(test_alloc_sweep);
    return test_report();
}
