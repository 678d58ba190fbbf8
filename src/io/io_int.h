/*
 * io_int.h - helpers shared by the files of io/ (not public).
 */
#ifndef GROTTO_IO_INT_H
#define GROTTO_IO_INT_H

#include "grotto/io.h"

/* Allocation through an optional allocator (NULL = the C library). */
void *gr__alloc(const gr_allocator *a, size_t n);
void *gr__realloc(const gr_allocator *a, void *p, size_t old_n, size_t new_n);
void gr__free(const gr_allocator *a, void *p, size_t n);

#endif /* GROTTO_IO_INT_H */
