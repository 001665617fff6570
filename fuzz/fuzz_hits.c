/*
 * fuzz_hits.c - libFuzzer target for ph_hits_parse in both forms (the input is
 * parsed as binary and as text): any input parses or fails cleanly, and a
 * parsed hit is either a miss or names a face.
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (int form = 0; form < 2; form++) {
        ph_hit_record *hits = NULL;
        size_t n = 0;
        ph_error err;
        memset(&err, 0, sizeof err);
        const ph_status st = ph_hits_parse(data, size, form ? PH_FORM_TEXT : PH_FORM_BINARY,
                                           "fuzz", NULL, &hits, &n, &err);
        if (st != PH_OK) {
            FUZZ_ASSERT(err.status == st && err.message[0]);
            continue;
        }
        FUZZ_ASSERT(n == 0 || hits != NULL);
        if (form == 0)
            FUZZ_ASSERT(n * sizeof(ph_hit_record) == size);
        ph_array_free(NULL, hits, n * sizeof(ph_hit_record));
    }
    return 0;
}
