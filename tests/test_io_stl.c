/*
 * test_io_stl.c - the STL loader: ascii and binary (also binary files whose
 * header starts with "solid"), welding of equal positions into shared
 * vertices, the messages of malformed input, and clean failure at every
 * allocation.
 */
#include "io_common.h"

static void put_f32le(unsigned char *p, float f)
{
    unsigned u;
    memcpy(&u, &f, 4);
    for (int i = 0; i < 4; i++)
        p[i] = (unsigned char)(u >> (8 * i));
}

/* A binary STL of an n x n grid of unit squares, two triangles each. The
 * caller frees the buffer. */
static unsigned char *grid_stl(int n, size_t *size, const char *header)
{
    const size_t tris = 2u * (size_t)n * (size_t)n;
    *size = 84 + 50 * tris;
    unsigned char *b = calloc(1, *size);
    memcpy(b, header, strlen(header));
    for (int i = 0; i < 4; i++)
        b[80 + i] = (unsigned char)(tris >> (8 * i));
    unsigned char *t = b + 84;
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            const float q[4][2] = { { (float)x, (float)y }, { (float)x + 1, (float)y },
                                    { (float)x + 1, (float)y + 1 }, { (float)x, (float)y + 1 } };
            const int tri[2][3] = { { 0, 1, 2 }, { 0, 2, 3 } };
            for (int k = 0; k < 2; k++, t += 50) {
                put_f32le(t + 8, 1.0f); /* normal 0 0 1 */
                for (int c = 0; c < 3; c++) {
                    put_f32le(t + 12 + 12 * c, q[tri[k][c]][0]);
                    put_f32le(t + 16 + 12 * c, q[tri[k][c]][1]);
                    /* z = -0 on odd corners: must weld with +0 */
                    put_f32le(t + 20 + 12 * c, (x + c) % 2 ? -0.0f : 0.0f);
                }
                t[48] = 0xAB; /* attribute bytes are ignored */
            }
        }
    return b;
}

/* The tetrahedron in ascii and in binary-with-"solid"-header gives the same
 * indexed mesh: 4 vertices, each triangle's corners shared. */
static void test_files(void)
{
    const char *names[2] = { "/tetra_ascii.stl", "/tetra_binary.stl" };
    for (int i = 0; i < 2; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s%s", PH_TEST_DATA_DIR, names[i]);
        ph_mesh m;
        ph_error err = { 0 };
        char buf[600];
        ph_status st = ph_mesh_load_file(path, NULL, &m, &err);
        CHECK_EQ_INT(st, PH_OK);
        if (st != PH_OK) {
            fprintf(stderr, "%s\n", ph_error_format(&err, buf, sizeof buf));
            continue;
        }
        CHECK_EQ_INT(m.vertex_count, 4);
        CHECK_EQ_INT(m.face_count, 4);
        CHECK_EQ_INT(m.corner_count, 12);
        /* the corners in order of first appearance: (0,2,1) (0,1,3) (0,3,2) (1,2,3) */
        const unsigned want[12] = { 0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3 };
        int same = 1;
        for (int c = 0; c < 12; c++)
            same &= m.corner_vertex[c] == want[c];
        CHECK(same);
        CHECK_NEAR(m.positions[3 * 3 + 2], 1.0, 0);
        CHECK(!m.normals && !m.face_colors);
        CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
        ph_mesh_destroy(&m);
    }
}

/* Welding: an n x n grid has (n+1)^2 vertices however its 2n^2 triangles
 * repeat them, -0 welds with +0, and each interior edge's two triangles use
 * the same two vertex indices. */
static void test_weld(void)
{
    size_t size;
    unsigned char *b = grid_stl(40, &size, "binary grid");
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_stl_memory(b, size, NULL, &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 41 * 41);
    CHECK_EQ_INT(m.face_count, 2 * 40 * 40);
    /* the diagonal of the first square: corners 0 and 2 of triangle 0 are
     * corners 0 and 1 of triangle 1 */
    CHECK_EQ_INT(m.corner_vertex[0], m.corner_vertex[3]);
    CHECK_EQ_INT(m.corner_vertex[2], m.corner_vertex[4]);
    int negzero = 0;
    for (size_t i = 0; i < m.vertex_count; i++)
        negzero += signbit(m.positions[3 * i + 2]) != 0;
    CHECK_EQ_INT(negzero, 0);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);
    free(b);
}

/* A binary file whose header begins with "solid" is still binary when its
 * size matches the count; one whose size does not match is an error at byte
 * 80 (it has NUL bytes, so it is not ascii). */
static void test_binary_solid_header(void)
{
    size_t size;
    unsigned char *b = grid_stl(2, &size, "solid but binary");
    ph_mesh m;
    ph_error err = { 0 };
    char buf[600];
    CHECK_EQ_INT(ph_mesh_load_stl_memory(b, size, NULL, &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 8);
    ph_mesh_destroy(&m);
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = "cut.stl";
    CHECK_EQ_INT(ph_mesh_load_stl_memory(b, size - 7, &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf),
                       "cut.stl: byte 80: binary STL: the header claims 8 triangles (484 bytes), "
                       "but the file has 477 bytes");
    CHECK(mesh_is_zero(&m));
    free(b);
    /* a claim of 2^32 - 1 triangles in a small file fails without allocating */
    unsigned char big[200] = { 0 };
    memset(big + 80, 0xff, 4);
    counting_alloc c = { 0, 0, 0, 0, 0 };
    opt.allocator = ca_hooks(&c, 1);
    CHECK_EQ_INT(ph_mesh_load_stl_memory(big, sizeof big, &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "4294967295 triangles");
    CHECK(c.calls <= 1);
    CHECK_EQ_INT(c.live, 0);
}

/* ascii: keywords in any case, several solids, a loop of four vertices (one
 * quad face), a solid name with spaces, CRLF. */
static void test_ascii_variants(void)
{
    const char *src = "SOLID my part\r\n"
                      " FACET NORMAL 0 0 1\r\n  OUTER LOOP\r\n"
                      "   VERTEX 0 0 0\r\n   VERTEX 1 0 0\r\n   VERTEX 1 1 0\r\n   VERTEX 0 1 0\r\n"
                      "  ENDLOOP\r\n ENDFACET\r\n"
                      "ENDSOLID my part\r\n"
                      "solid second\nfacet normal 0 0 0 outer loop vertex 1 0 0 vertex 2 0 0 "
                      "vertex 1 1 0 endloop endfacet\nendsolid\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_text(ph_mesh_load_stl_memory, src, "t.stl", &m, &err), PH_OK);
    CHECK_EQ_INT(m.face_count, 2);
    CHECK_EQ_INT(FACE_DEGREE(m, 0), 4);
    CHECK_EQ_INT(m.vertex_count, 5); /* (1 0 0) and (1 1 0) shared across the solids */
    CHECK_EQ_INT(m.corner_vertex[4], 1);
    CHECK_EQ_INT(m.corner_vertex[6], 2);
    ph_mesh_destroy(&m);
    /* an empty solid */
    CHECK_EQ_INT(load_text(ph_mesh_load_stl_memory, "solid x\nendsolid x\n", "t.stl", &m, &err),
                 PH_OK);
    CHECK_EQ_INT(m.face_count, 0);
    ph_mesh_destroy(&m);
}

static void test_errors(void)
{
    loader_fn f = ph_mesh_load_stl_memory;
    const char *head = "solid s\nfacet normal 0 0 1\nouter loop\n";
    char src[1024];
    snprintf(src, sizeof src, "%svertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n", head);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:3: face with 2 vertices (at least 3 needed)");
    snprintf(src, sizeof src, "%svertex 0 0 0\nvertex 1 0 0\nvertex 1 1\nendloop\n", head);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:7: malformed number 'endloop' in 'vertex'");
    snprintf(src, sizeof src, "%svertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n", head);
    expect_error(f, src, PH_ERROR_PARSE, "the file ends inside a loop");
    snprintf(src, sizeof src, "%svertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n",
             head);
    expect_error(f, src, PH_ERROR_PARSE, "the file ends inside a solid (expected 'endsolid')");
    snprintf(src, sizeof src, "%svertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n"
             "endsolid\ngarbage\n", head);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:10: expected 'solid' or the end after 'endsolid'");
    expect_error(f, "solid s\nfacet normal 0 0 1\nouter lop\n", PH_ERROR_PARSE,
                 "t.in:3: expected 'loop', found 'lop'");
    expect_error(f, "solid s\nfacet normal 0 0\nouter loop\n", PH_ERROR_PARSE,
                 "t.in:3: malformed number 'outer' in 'facet normal'");
    expect_error(f, "solid s\nfacet 0 0 1\n", PH_ERROR_PARSE, "t.in:2: expected 'normal'");
    expect_error(f, "solid s\nvertex 0 0 0\n", PH_ERROR_PARSE,
                 "t.in:2: expected 'facet' or 'endsolid', found 'vertex'");
    expect_error(f, "hello", PH_ERROR_PARSE, "not an STL file");
    expect_error(f, "", PH_ERROR_PARSE, "not an STL file");
}

static void test_alloc_sweep(void)
{
    size_t size;
    unsigned char *b = grid_stl(6, &size, "grid");
    CHECK(alloc_sweep(ph_mesh_load_stl_memory, b, size, NULL) > 5);
    free(b);
    const char *src = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                      "vertex 1 1 0\nendloop\nendfacet\nfacet normal 0 0 1\nouter loop\n"
                      "vertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
    CHECK(alloc_sweep(ph_mesh_load_stl_memory, src, strlen(src), NULL) > 3);
}

int main(void)
{
    RUN(test_files);
    RUN(test_weld);
    RUN(test_binary_solid_header);
    RUN(test_ascii_variants);
    RUN(test_errors);
    RUN(test_alloc_sweep);
    return test_report();
}
