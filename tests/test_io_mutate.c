/*
 * test_io_mutate.c - seeded random mutations (byte flips, truncations,
 * inserted digits and separators) of one valid input per format: whatever the
 * bytes, a loader either returns a mesh that passes ph_mesh_validate or an
 * error with a message and a zeroed mesh, and frees everything it allocated
 * (the sanitizer build also checks there is no out-of-bounds read).
 */
#include "io_common.h"

#ifndef MUTATIONS_PER_INPUT
#define MUTATIONS_PER_INPUT 4000 /* enough to reach most error paths; fast under ASan */
#endif

static const char *inputs[] = {
    "mtllib m.mtl\nv 0 0 0\nv 1 0 0 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
    "g a\nusemtl x\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\nf 1 2 \\\n 3\n",
    "COFF\n# c\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 1.0 0\n1 1 0 1 1 1\n0 1 0 2 2 2\n"
    "4 0 1 2 3 255 0 0\n3 0 2 3 0.5 0.5 0.5\n",
    "ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
    "element face 2\nproperty list uchar int vertex_indices\nelement e 1\n"
    "property list uchar float w\nend_header\n0 0 0 1 2 3\n1 0 0 1 2 3\n1 1 0 1 2 3\n"
    "0 1 0 1 2 3\n4 0 1 2 3\n3 0 2 3\n2 0.5 0.5\n",
    "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
    "endloop\nendfacet\nendsolid s\n",
};

static const char *mtl = "newmtl x\nKd 1 0.5 0\n";

static const void *resolve(void *user, const char *name, size_t *size)
{
    (void)user;
    (void)name;
    *size = strlen(mtl);
    return mtl;
}

/* A little-endian binary PLY and a binary STL, the byte-offset paths. */
static size_t binary_ply(unsigned char *b)
{
    const char *h = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                    "property float y\nproperty float z\nelement face 1\n"
                    "property list uchar uint vertex_indices\nend_header\n";
    size_t n = strlen(h);
    memcpy(b, h, n);
    const float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    memcpy(b + n, p, sizeof p);
    n += sizeof p;
    b[n++] = 3;
    const unsigned idx[3] = { 0, 1, 2 };
    memcpy(b + n, idx, sizeof idx);
    return n + sizeof idx;
}

static size_t binary_stl(unsigned char *b)
{
    memset(b, 0, 84 + 100);
    b[80] = 2;
    const float t[2][12] = { { 0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0 },
                             { 0, 0, 1, 0, 0, 0, 1, 1, 0, 0, 1, 0 } };
    memcpy(b + 84, t[0], 48);
    memcpy(b + 134, t[1], 48);
    return 84 + 100;
}

static void mutate(unsigned char *buf, size_t *n, size_t cap, unsigned long long *s)
{
    static const char junk[] = "0123456789-+.eE/\\# \n\r\tnaif\x00\xff";
    const int kind = (int)(test_rng_next(s) % 5);
    const size_t at = *n ? (size_t)(test_rng_next(s) % *n) : 0;
    switch (kind) {
    case 0: /* flip a byte */
        if (*n)
            buf[at] ^= (unsigned char)(1u << (test_rng_next(s) % 8));
        break;
    case 1: /* truncate */
        *n = at;
        break;
    case 2: /* insert a plausible byte */
        if (*n < cap) {
            memmove(buf + at + 1, buf + at, *n - at);
            buf[at] = (unsigned char)junk[test_rng_next(s) % (sizeof junk - 1)];
            (*n)++;
        }
        break;
    case 3: /* replace with a plausible byte */
        if (*n)
            buf[at] = (unsigned char)junk[test_rng_next(s) % (sizeof junk - 1)];
        break;
    default: /* delete a byte */
        if (*n) {
            memmove(buf + at, buf + at + 1, *n - at - 1);
            (*n)--;
        }
        break;
    }
}

static void run_input(const unsigned char *orig, size_t len, unsigned long long seed)
{
    unsigned char buf[2048];
    unsigned long long s = seed;
    long ok = 0, failed = 0, bad = 0;
    for (int i = 0; i < MUTATIONS_PER_INPUT; i++) {
        size_t n = len;
        memcpy(buf, orig, len);
        const int rounds = 1 + (int)(test_rng_next(&s) % 4);
        for (int r = 0; r < rounds; r++)
            mutate(buf, &n, sizeof buf, &s);
        counting_alloc c = { 0, 0, 0, 0, 0 };
        ph_mesh_load_options opt;
        memset(&opt, 0, sizeof opt);
        opt.allocator = ca_hooks(&c, 1);
        opt.file_name = "m";
        opt.mtl_resolve = resolve;
        ph_mesh m;
        ph_error err = { 0 };
        ph_status st = ph_mesh_load_memory(buf, n, &opt, &m, &err);
        if (st == PH_OK) {
            ok++;
            if (ph_mesh_validate(&m, NULL) != PH_OK)
                bad++;
            ph_mesh_destroy(&m);
        } else {
            failed++;
            if (!mesh_is_zero(&m) || err.status != st || err.message[0] == '\0')
                bad++;
        }
        if (c.live != 0 || c.bad_sizes != 0)
            bad++;
    }
    CHECK_EQ_INT(bad, 0);
    CHECK(ok > 0 && failed > 0); /* both outcomes were exercised */
}

int main(void)
{
    for (size_t i = 0; i < sizeof inputs / sizeof inputs[0]; i++)
        run_input((const unsigned char *)inputs[i], strlen(inputs[i]), 1000 + i);
    unsigned char b[512];
    run_input(b, binary_ply(b), 77);
    run_input(b, binary_stl(b), 78);
    return test_report();
}
