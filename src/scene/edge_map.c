/*
 * edge_map.c - the undirected-edge hash table of scene/edge_map.h.
 */
#include "scene/edge_map.h"

#include "core/internal.h"

#define PH_EDGE_MAP_LOAD 2 /* slots per edge: load factor <= 1/2 keeps probes short */

static uint64_t mix64(uint64_t z)
{
    /* splitmix64's finaliser (Steele, Lea & Flood, OOPSLA 2014): cheap and well mixed. */
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

ph_status ph__edge_map_init(ph_edge_map *map, size_t edges, const ph_allocator *alloc, ph_error *err)
{
    size_t slots = 16;
    while (slots / PH_EDGE_MAP_LOAD < edges) {
        if (slots > SIZE_MAX / 4)
            return ph__error_set(err, PH_ERROR_LIMIT, "too many edges (%zu)", edges);
        slots *= 2;
    }
    map->slots = ph__calloc_array(alloc, slots, sizeof *map->slots);
    map->mask = slots - 1;
    map->count = 0;
    map->alloc = alloc;
    if (!map->slots)
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory for an edge table of %zu edges",
                             edges);
    return PH_OK;
}

void ph__edge_map_free(ph_edge_map *map)
{
    if (map->slots)
        ph__free(map->alloc, map->slots, (map->mask + 1) * sizeof *map->slots);
    map->slots = NULL;
}

ph_edge_slot *ph__edge_map_use(ph_edge_map *map, uint32_t a, uint32_t b, bool *inserted)
{
    const uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
    const uint64_t key = (((uint64_t)lo << 32) | hi) + 1;
    size_t i = (size_t)mix64(key) & map->mask;
    while (map->slots[i].key && map->slots[i].key != key)
        i = (i + 1) & map->mask;
    ph_edge_slot *s = &map->slots[i];
    const bool fresh = s->key == 0;
    if (fresh) {
        s->key = key;
        map->count++;
    }
    if (a < b)
        s->forward++;
    else
        s->backward++;
    if (inserted)
        *inserted = fresh;
    return s;
}
