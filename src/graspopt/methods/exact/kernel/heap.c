/* The nearest live facet, in a radix heap (see Heap in kernel.h). */
#include "kernel.h"

static ALWAYS_INLINE uint64_t distance_bits(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof(bits));
    return bits;
}

static ALWAYS_INLINE int bit_length(uint64_t x) {
#if defined(__GNUC__) || defined(__clang__)
    return x ? 64 - __builtin_clzll(x) : 0;
#else
    int n = 0;
    for (; x; x >>= 1) n++;
    return n;
#endif
}

static ALWAYS_INLINE int bucket_of(double last, double distance) {
    return distance > last ? bit_length(distance_bits(distance) ^ distance_bits(last)) : 0;
}

static ALWAYS_INLINE int bucket_append(Bucket *b, Entry e) {
    if (b->size == b->room) {
        Py_ssize_t room = b->room ? 2 * b->room : 64;
        Entry *items = realloc(b->items, sizeof(Entry) * room);
        if (!items) return 0;
        b->items = items, b->room = room;
    }
    b->items[b->size++] = e;
    return 1;
}

static ALWAYS_INLINE int entry_less(Entry a, Entry b) {
    return a.distance < b.distance || (a.distance == b.distance && a.row < b.row);
}

static ALWAYS_INLINE int entry_live(Entry e, const Poly *P) {
    return isfinite(P->offsets[e.row]) && P->distances[e.row] == e.distance;
}

KERNEL_HIDDEN void heap_clear(Heap *H) {
    for (int b = 0; b < HEAP_BUCKETS; b++) H->buckets[b].size = 0;
    H->last = 0.0;
}

KERNEL_HIDDEN void heap_free(Heap *H) {
    for (int b = 0; b < HEAP_BUCKETS; b++) free(H->buckets[b].items);
    memset(H, 0, sizeof(*H));
}

static int heap_push(Heap *H, double distance, int64_t row) {
    Entry e = {distance, row};
    return bucket_append(&H->buckets[bucket_of(H->last, distance)], e);
}

/* Drop the dead entries of a bucket; returns the index of its least live entry (-1 if none). */
static Py_ssize_t bucket_least(Bucket *b, const Poly *P) {
    Py_ssize_t kept = 0, best = -1;
    for (Py_ssize_t i = 0; i < b->size; i++) {
        Entry e = b->items[i];
        if (!entry_live(e, P)) continue;
        if (best < 0 || entry_less(e, b->items[best])) best = kept;
        b->items[kept++] = e;
    }
    b->size = kept;
    return best;
}

/* The nearest live row (-1 if none, -2 out of memory). It stays in the heap. */
KERNEL_HIDDEN Py_ssize_t heap_nearest(Heap *H, const Poly *P) {
    for (;;) {
        Py_ssize_t best = bucket_least(&H->buckets[0], P);
        if (best >= 0) return H->buckets[0].items[best].row;
        int b = 1;
        while (b < HEAP_BUCKETS && H->buckets[b].size == 0) b++;
        if (b == HEAP_BUCKETS) return -1;
        Bucket *from = &H->buckets[b];
        best = bucket_least(from, P);
        if (best < 0) continue;
        H->last = from->items[best].distance;
        for (Py_ssize_t i = 0; i < from->size; i++) /* (each to a lower bucket: b's entries >= last) */
            if (!bucket_append(&H->buckets[bucket_of(H->last, from->items[i].distance)], from->items[i]))
                return -2;
        from->size = 0;
    }
}

/* Push the live rows from `from` on whose distance is at most `limit`. The loop's limit is upper
 * (the least support value asked, with a margin for rounding): the nearest facet is never farther
 * than Q <= upper, so a row beyond upper is never the nearest while the loop runs (upper only
 * falls), and most rows a step makes are (at 4 x 8 L-infinity the heap gets 40 % of them). */
KERNEL_HIDDEN int heap_fill(Heap *H, const Poly *P, Py_ssize_t from, double limit) {
    for (Py_ssize_t f = from; f < P->n_slots; f++)
        if (isfinite(P->offsets[f]) && P->distances[f] <= limit && !heap_push(H, P->distances[f], f))
            return 0;
    return 1;
}

/* The nearest live row, from the heap, which holds every live row within `limit` (filled with all
 * of them when rounding put the nearest beyond the limit, or none is left); -1 if there is none,
 * -2 out of memory. */
KERNEL_HIDDEN Py_ssize_t nearest_row(Heap *H, const Poly *P, double limit) {
    Py_ssize_t row = heap_nearest(H, P);
    if (row == -2 || (row >= 0 && P->distances[row] <= limit)) return row;
    heap_clear(H);
    if (!heap_fill(H, P, 0, INFINITY)) return -2;
    return heap_nearest(H, P);
}

/* The heap's limit: upper and a margin for the rounding of the distances. */
KERNEL_HIDDEN double heap_limit(double upper) { return upper + 1e-9 * fabs(upper); }
