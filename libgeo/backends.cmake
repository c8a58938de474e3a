# External libraries the C modules and shim files use. Each module adds its
# own block here; keep C++ heavy headers (CGAL) inside shim files only.
