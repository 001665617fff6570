/*
 * test_io_ply.c - the PLY loader: the three encodings (the same cube from
 * tests/data in each must load identically), every property type as position,
 * count and index, the attribute names, skipping of unknown elements and
 * lists, header-count checks before allocation, messages with lines (header,
 * ascii) and byte offsets (binary), and clean failure at every allocation.
 */
#include "io_common.h"

/* A little writer for binary bodies built in the tests. */
typedef struct wbuf {
    unsigned char d[4096];
    size_t n;
    int big;
} wbuf;

static void put_str(wbuf *b, const char *s)
{
    memcpy(b->d + b->n, s, strlen(s));
    b->n += strlen(s);
}

static void put_bytes(wbuf *b, const void *p, size_t n)
{
    const unsigned char *s = p;
    for (size_t i = 0; i < n; i++) /* the host is little-endian in CI; swap for big */
        b->d[b->n + i] = b->big ? s[n - 1 - i] : s[i];
    b->n += n;
}

static void put_u8(wbuf *b, unsigned v) { unsigned char c = (unsigned char)v; put_bytes(b, &c, 1); }
static void put_i8(wbuf *b, int v) { signed char c = (signed char)v; put_bytes(b, &c, 1); }
static void put_i16(wbuf *b, int v) { short s = (short)v; put_bytes(b, &s, 2); }
static void put_u16(wbuf *b, unsigned v)
{
    unsigned short s = (unsigned short)v;
    put_bytes(b, &s, 2);
}
static void put_i32(wbuf *b, int v) { put_bytes(b, &v, 4); }
static void put_u32(wbuf *b, unsigned v) { put_bytes(b, &v, 4); }
static void put_f32(wbuf *b, float v) { put_bytes(b, &v, 4); }
static void put_f64(wbuf *b, double v) { put_bytes(b, &v, 8); }

static int host_is_little(void)
{
    const unsigned one = 1;
    unsigned char c;
    memcpy(&c, &one, 1);
    return c == 1;
}

static ph_status load_buf(const wbuf *b, ph_mesh *m, ph_error *err)
{
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.file_name = "t.ply";
    memset(err, 0, sizeof *err);
    return ph_mesh_load_ply_memory(b->d, b->n, &opt, m, err);
}

static void check_cube(const ph_mesh *m)
{
    CHECK_EQ_INT(m->vertex_count, 8);
    CHECK_EQ_INT(m->face_count, 6);
    CHECK_EQ_INT(m->corner_count, 24);
    CHECK_EQ_INT(FACE_DEGREE(*m, 5), 4);
    CHECK_EQ_INT(m->corner_vertex[1], 3);
    CHECK_EQ_INT(m->corner_vertex[23], 7);
    CHECK_NEAR(m->positions[3 * 6 + 0], 1.0, 0);
    CHECK_NEAR(m->positions[3 * 6 + 2], 1.0, 0);
    CHECK(m->vertex_colors != NULL);
    if (m->vertex_colors) {
        CHECK_NEAR(m->vertex_colors[3 * 2 + 1], 1.0, 0);
        CHECK_NEAR(m->vertex_colors[3 * 7 + 2], 70.0 / 255.0, 1e-7);
    }
    CHECK(!m->normals && !m->uvs && !m->face_colors);
}

/* The cube in ascii, little- and big-endian binary loads to the same mesh,
 * with the leading 'material' element, the unknown vertex and face
 * properties and the trailing 'edge' element skipped. */
static void test_files(void)
{
    const char *names[3] = { "/cube_ascii.ply", "/cube_le.ply", "/cube_be.ply" };
    for (int i = 0; i < 3; i++) {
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
        check_cube(&m);
        CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
        ph_mesh_destroy(&m);
    }
}

/* ascii: double positions, normals, s/t, float colours on vertices, a short
 * list count, and uchar colours on faces. */
static void test_ascii_attributes(void)
{
    const char *src = "ply\r\nformat ascii 1.0\r\n"
                      "element vertex 3\r\n"
                      "property double x\r\nproperty double y\r\nproperty double z\r\n"
                      "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
                      "property float s\r\nproperty float t\r\n"
                      "property float red\r\nproperty float green\r\nproperty float blue\r\n"
                      "element face 1\r\n"
                      "property list short uint vertex_indices\r\n"
                      "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
                      "end_header\r\n"
                      "0 0 0  0 0 1  0 0  1 0 0\r\n"
                      "1 0 0  0 0 1  1 0  0 1 0\r\n"
                      "0 1 0  0 0 1  0 1  0 0 0.5\r\n"
                      "3 0 1 2  255 0 51\r\n";
    ph_mesh m;
    ph_error err;
    CHECK_EQ_INT(load_text(ph_mesh_load_ply_memory, src, "t.ply", &m, &err), PH_OK);
    CHECK_EQ_INT(m.vertex_count, 3);
    CHECK_EQ_INT(m.normal_count, 3);
    CHECK(!m.corner_normal);
    CHECK_EQ_INT(m.uv_count, 3);
    CHECK_NEAR(m.uvs[5], 1.0, 0);
    CHECK_NEAR(m.vertex_colors[8], 0.5, 0);
    CHECK_NEAR(m.face_colors[0], 1.0, 0);
    CHECK_NEAR(m.face_colors[2], 0.2, 1e-7);
    CHECK_EQ_INT(ph_mesh_validate(&m, &err), PH_OK);
    ph_mesh_destroy(&m);

    /* u v and texture_u texture_v name uvs too; vertex_index the face list */
    const char *uv = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                     "property float y\nproperty float z\nproperty float texture_u\n"
                     "property float texture_v\nelement face 1\n"
                     "property list uchar int vertex_index\nend_header\n"
                     "0 0 0 0.25 0.75\n1 0 0 0 0\n0 1 0 0 0\n3 0 1 2\n";
    CHECK_EQ_INT(load_text(ph_mesh_load_ply_memory, uv, "t.ply", &m, &err), PH_OK);
    CHECK_EQ_INT(m.uv_count, 3);
    CHECK_NEAR(m.uvs[1], 0.75, 0);
    ph_mesh_destroy(&m);
    const char *uv2 = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nproperty float u\n"
                      "property float v\nelement face 0\n"
                      "property list uchar int vertex_index\nend_header\n"
                      "0 0 0 0.25 0.75\n1 0 0 0 0\n0 1 0 0 0\n";
    CHECK_EQ_INT(load_text(ph_mesh_load_ply_memory, uv2, "t.ply", &m, &err), PH_OK);
    CHECK_NEAR(m.uvs[0], 0.25, 0);
    CHECK_EQ_INT(m.face_count, 0);
    ph_mesh_destroy(&m);
}

/* Binary with every numeric type somewhere: int8/uint16/int32 positions,
 * a char count with signed byte indices, a ushort count with uint indices,
 * an unknown element with lists before the vertices, in both byte orders. */
static void build_typed(wbuf *b, int big)
{
    memset(b, 0, sizeof *b);
    put_str(b, "ply\n");
    put_str(b, big ? "format binary_big_endian 1.0\n" : "format binary_little_endian 1.0\n");
    put_str(b, "element junk 2\nproperty list uint8 double samples\nproperty int16 k\n"
               "property list int32 uint16 more\n"
               "element vertex 4\nproperty int8 x\nproperty uint16 y\nproperty int32 z\n"
               "property uint32 skip\nproperty double w\n"
               "element face 2\nproperty list char int8 vertex_indices\n"
               "property list uint8 float weights\n"
               "element extra 3\nproperty uint8 a\nproperty float b\n"
               "end_header\n");
    /* swap when the file's order differs from the host's */
    b->big = big ? host_is_little() : !host_is_little();
    put_u8(b, 2); put_f64(b, 1.5); put_f64(b, 2.5); put_i16(b, -3); put_i32(b, 1); put_u16(b, 9);
    put_u8(b, 0); put_i16(b, 4); put_i32(b, 0);
    const int v[4][3] = { { -1, 0, 0 }, { 1, 0, 0 }, { 1, 65535, 0 }, { -128, 2, -100000 } };
    for (int i = 0; i < 4; i++) {
        put_i8(b, v[i][0]); put_u16(b, (unsigned)v[i][1]); put_i32(b, v[i][2]);
        put_u32(b, 0xdeadbeefu); put_f64(b, 1.0);
    }
    put_i8(b, 3); put_i8(b, 0); put_i8(b, 1); put_i8(b, 2); put_u8(b, 1); put_f32(b, 0.5f);
    put_i8(b, 4); put_i8(b, 0); put_i8(b, 1); put_i8(b, 2); put_i8(b, 3); put_u8(b, 0);
    for (int i = 0; i < 3; i++) { put_u8(b, 1); put_f32(b, 2.0f); }
}

static void test_binary_types(void)
{
    for (int big = 0; big < 2; big++) {
        wbuf b;
        build_typed(&b, big);
        ph_mesh m;
        ph_error err;
        char buf[600];
        ph_status st = load_buf(&b, &m, &err);
        CHECK_EQ_INT(st, PH_OK);
        if (st != PH_OK) {
            fprintf(stderr, "%s\n", ph_error_format(&err, buf, sizeof buf));
            continue;
        }
        CHECK_EQ_INT(m.vertex_count, 4);
        CHECK_EQ_INT(m.face_count, 2);
        CHECK_EQ_INT(FACE_DEGREE(m, 1), 4);
        CHECK_EQ_INT(m.corner_vertex[6], 3);
        CHECK_NEAR(m.positions[0], -1.0, 0);
        CHECK_NEAR(m.positions[7], 65535.0, 0);
        CHECK_NEAR(m.positions[9], -128.0, 0);
        CHECK_NEAR(m.positions[11], -100000.0, 0);
        ph_mesh_destroy(&m);
    }
}

/* Binary errors name the byte offset of the bad item. */
static void test_binary_errors(void)
{
    const char *hdr = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                      "property float x\nproperty float y\nproperty float z\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const size_t h = strlen(hdr);
    wbuf b;
    ph_mesh m;
    ph_error err;
    char buf[600], want[100];

    /* an index out of range: offset of the bad index */
    memset(&b, 0, sizeof b);
    b.big = !host_is_little();
    put_str(&b, hdr);
    for (int i = 0; i < 9; i++) put_f32(&b, (float)i);
    put_u8(&b, 3); put_i32(&b, 0); put_i32(&b, 7); put_i32(&b, 1);
    CHECK_EQ_INT(load_buf(&b, &m, &err), PH_ERROR_PARSE);
    snprintf(want, sizeof want, "t.ply: byte %zu: face index 7 out of range (3 vertices)",
             h + 36 + 1 + 4);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), want);
    CHECK(mesh_is_zero(&m));

    /* a negative index in a signed type */
    b.n = h + 36 + 1 + 4;
    put_i32(&b, -2); put_i32(&b, 1);
    CHECK_EQ_INT(load_buf(&b, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "face index -2 out of range");

    /* a face of two vertices: offset of its count */
    b.n = h + 36;
    put_u8(&b, 2); put_i32(&b, 0); put_i32(&b, 1);
    CHECK_EQ_INT(load_buf(&b, &m, &err), PH_ERROR_PARSE);
    snprintf(want, sizeof want, "byte %zu: face 0 has 2 vertices (at least 3 needed)", h + 36);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), want);

    /* truncated inside the face: claimed 3 indices, 2 present (the size check
     * passes because a face may be as short as its count byte) */
    b.n = h + 36;
    put_u8(&b, 3); put_i32(&b, 0); put_i32(&b, 1);
    CHECK_EQ_INT(load_buf(&b, &m, &err), PH_ERROR_PARSE);
    snprintf(want, sizeof want, "byte %zu: a face runs past the end of the file", h + 37);
    CHECK_STR_CONTAINS(ph_error_format(&err, buf, sizeof buf), want);

    /* truncated among the vertices: the header count check catches it first */
    b.n = h + 20;
    CHECK_EQ_INT(load_buf(&b, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "claims 3 'vertex' elements");
    CHECK_EQ_INT(err.line, 3);
}

/* A header claiming 2^40 faces fails at once, allocating nothing for them. */
static void test_claimed_counts(void)
{
    const char *src = "ply\nformat ascii 1.0\nelement vertex 3\n"
                      "property float x\nproperty float y\nproperty float z\n"
                      "element face 1099511627776\nproperty list uchar int vertex_indices\n"
                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    counting_alloc c = { 0, 0, 0, 0, 0 };
    ph_mesh_load_options opt;
    memset(&opt, 0, sizeof opt);
    opt.allocator = ca_hooks(&c, 1);
    ph_mesh m;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_load_ply_memory(src, strlen(src), &opt, &m, &err), PH_ERROR_LIMIT);
    CHECK_STR_CONTAINS(err.message, "1099511627776 faces");
    const char *src2 = "ply\nformat ascii 1.0\nelement vertex 3000000000\n"
                       "property float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
    CHECK_EQ_INT(ph_mesh_load_ply_memory(src2, strlen(src2), &opt, &m, &err), PH_ERROR_PARSE);
    CHECK_STR_CONTAINS(err.message, "claims 3000000000 'vertex' elements");
    const char *src3 = "ply\nformat binary_little_endian 1.0\nelement blob 4000000000000\n"
                       "property double a\nend_header\n";
    CHECK_EQ_INT(ph_mesh_load_ply_memory(src3, strlen(src3), &opt, &m, &err), PH_ERROR_PARSE);
    CHECK(c.live_bytes < 4096); /* header bookkeeping only */
    CHECK_EQ_INT(c.live, 0);
}

static void test_errors(void)
{
    loader_fn f = ph_mesh_load_ply_memory;
    const char *vtx = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    char src[1024];
    snprintf(src, sizeof src, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", vtx);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:13: face index 3 out of range (3 vertices)");
    snprintf(src, sizeof src, "%s0 0 0\n1 0 0\n0 1 0\n2 0 1\n", vtx);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:13: face 0 has 2 vertices");
    snprintf(src, sizeof src, "%s0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", vtx);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:11: malformed number 'x' in a vertex");
    snprintf(src, sizeof src, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", vtx);
    expect_error(f, src, PH_ERROR_PARSE, "t.in:13: malformed integer '1.5' in a face");
    snprintf(src, sizeof src, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1\n", vtx);
    expect_error(f, src, PH_ERROR_PARSE, "the file ends inside a face");
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", PH_ERROR_PARSE,
                 "the header has no 'end_header'");
    expect_error(f, "PLY\n", PH_ERROR_PARSE, "t.in:1: not a PLY file");
    expect_error(f, "ply\nformat ebcdic 1.0\nend_header\n", PH_ERROR_PARSE,
                 "t.in:2: unknown format 'ebcdic'");
    expect_error(f, "ply\nformat ascii 2.0\nend_header\n", PH_ERROR_UNSUPPORTED, "version 1.0");
    expect_error(f, "ply\nend_header\n", PH_ERROR_PARSE, "t.in:2: the header has no 'format'");
    expect_error(f, "ply\nformat ascii 1.0\nproperty float x\nend_header\n", PH_ERROR_PARSE,
                 "t.in:3: 'property' before any 'element'");
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
                 PH_ERROR_PARSE, "t.in:4: unknown property type 'quad'");
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", PH_ERROR_PARSE,
                 "t.in:3: malformed element count '-1'");
    expect_error(f, "ply\nformat ascii 1.0\nbogus line\nend_header\n", PH_ERROR_PARSE,
                 "t.in:3: unknown header line 'bogus'");
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                    "property float y\nend_header\n0 0\n", PH_ERROR_PARSE,
                 "lacks one of the properties x, y, z");
    /* Vertices without any property, then faces that index them: an error,
     * not a mesh whose indices point past its vertices. */
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex 3\nelement face 1\nproperty list uchar int "
                    "vertex_indices\nend_header\n3 2 1 0\n", PH_ERROR_PARSE,
                 "lacks one of the properties x, y, z");
    expect_error(f, "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar float "
                    "vertex_indices\nend_header\n3 0 1 2\n", PH_ERROR_PARSE,
                 "t.in:4: face indices must have an integer type");
    expect_error(f, "ply\nformat ascii 1.0\nelement face 1\nproperty list float int "
                    "vertex_indices\nend_header\n3 0 1 2\n", PH_ERROR_PARSE,
                 "list count type must be an integer type");
    expect_error(f, "ply\nformat ascii 1.0\nelement face 1\nproperty int flags\n"
                    "end_header\n3\n", PH_ERROR_PARSE, "has no list 'vertex_indices'");
    expect_error(f, "ply\nformat ascii 1.0\nelement vertex 0\nelement vertex 0\nend_header\n",
                 PH_ERROR_PARSE, "two 'vertex' elements");
}

/* The whole typed binary input under failing allocations. */
static void test_alloc_sweep(void)
{
    wbuf b;
    build_typed(&b, 0);
    CHECK(alloc_sweep(ph_mesh_load_ply_memory, b.d, b.n, NULL) > 5);
    const char *src = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nproperty uchar red\n"
                      "property uchar green\nproperty uchar blue\n"
                      "element face 1\nproperty list uchar int vertex_indices\n"
                      "property float red\nproperty float green\nproperty float blue\n"
                      "end_header\n0 0 0 1 2 3\n1 0 0 1 2 3\n0 1 0 1 2 3\n3 0 1 2 1 1 1\n";
    CHECK(alloc_sweep(ph_mesh_load_ply_memory, src, strlen(src), NULL) > 5);
}

int main(void)
{
    RUN(test_files);
    RUN(test_ascii_attributes);
    RUN(test_binary_types);
    RUN(test_binary_errors);
    RUN(test_claimed_counts);
    RUN(test_errors);
    RUN(test_alloc_sweep);
    return test_report();
}
