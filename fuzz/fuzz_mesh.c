/*
 * fuzz_mesh.c - libFuzzer target for ph_mesh_load_memory with format detection:
 * the first byte picks the name hint (none, .obj, .off, .ply, .stl), the rest
 * is the file, so detection by content and by name both get exercised.
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const names[] = { NULL, "fuzz.obj", "fuzz.off", "fuzz.ply", "fuzz.stl" };
    if (size == 0)
        return 0;
    const char *name = names[data[0] % 5];
    (void)ph_mesh_detect_format(data + 1, size - 1, name);
    fuzz_load(ph_mesh_load_memory, data + 1, size - 1, name);
    return 0;
}
