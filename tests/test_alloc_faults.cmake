# test_alloc_faults interposes the C library allocator (for this executable only) to catch calls that bypass
# the geo_allocator; libgeo is linked statically into it, so its references are wrapped too.
target_link_options(test_alloc_faults PRIVATE
  -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=free -Wl,--wrap=strdup)
