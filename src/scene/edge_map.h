/*
 * scene/edge_map.h - a hash table keyed by undirected mesh edges (open
 * addressing with linear probing; Knuth, TAOCP vol. 3, 6.4), used for edge
 * topology and for sharing edge midpoints during subdivision.
 */
#ifndef PH_SCENE_EDGE_MAP_H
#define PH_SCENE_EDGE_MAP_H

#include "polyhit/core.h"

typedef struct ph_edge_slot {
    uint64_t key;      /* (min << 32 | max) + 1; 0 marks an empty slot */
    uint32_t forward;  /* uses as min -> max */
    uint32_t backward; /* uses as max -> min */
    uint32_t value;    /* free for the user (e.g. a midpoint's vertex index) */
} ph_edge_slot;

typedef struct ph_edge_map {
    ph_edge_slot *slots;
    size_t        mask;  /* slot count - 1 (a power of two) */
    size_t        count; /* distinct edges inserted */
    const ph_allocator *alloc;
} ph_edge_map;

/* Room for at least `edges` edges at a load factor of at most 1/2. */
ph_status ph__edge_map_init(ph_edge_map *map, size_t edges, const ph_allocator *alloc, ph_error *err);
void ph__edge_map_free(ph_edge_map *map);

/* Finds or inserts edge {a, b} and counts one use in the direction a -> b.
 * *inserted (may be NULL) tells whether the edge is new (value is then 0). */
ph_edge_slot *ph__edge_map_use(ph_edge_map *map, uint32_t a, uint32_t b, bool *inserted);

#endif /* PH_SCENE_EDGE_MAP_H */
