/*
 * fuzz_ply.c - libFuzzer target for ph_mesh_load_ply_memory: any input must load
 * or fail cleanly; a loaded mesh goes through validation, analysis,
 * subdivision and a scene (fuzz_common.h).
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_load(ph_mesh_load_ply_memory, data, size, "fuzz.ply");
    return 0;
}
